//! The SI decomposition of every unit name a declaration may use (UnitDefinitions).
use hydroarm_model_description as md;

/// SI decomposition (kg, m, s, rad exponents) of the unit names the models use.
pub fn si_unit(name: &str) -> Option<md::BaseUnit> {
    let u = |kg, m, s, rad| md::BaseUnit { kg, m, s, rad, ..Default::default() };
    Some(match name {
        "1" => u(0, 0, 0, 0),
        "m" => u(0, 1, 0, 0),
        "s" => u(0, 0, 1, 0),
        "kg" => u(1, 0, 0, 0),
        "rad" => u(0, 0, 0, 1),
        "1/s" => u(0, 0, -1, 0),
        "1/s2" => u(0, 0, -2, 0),
        "m/s" => u(0, 1, -1, 0),
        "m/s2" => u(0, 1, -2, 0),
        "rad/s" => u(0, 0, -1, 1),
        "rad/s2" => u(0, 0, -2, 1),
        "rad/s3" => u(0, 0, -3, 1),
        "N" => u(1, 1, -2, 0),
        "N.m" => u(1, 2, -2, 0),
        "N/m" => u(1, 0, -2, 0),
        "N.s/m" => u(1, 0, -1, 0),
        "N.m/rad" => u(1, 2, -2, -1),
        "N.m.s/rad" => u(1, 2, -1, -1),
        "s/rad" => u(0, 0, 1, -1),
        "rad/(N.m)" => u(-1, -2, 2, 1),
        "kg.m2" => u(1, 2, 0, 0),
        "Pa" => u(1, -1, -2, 0),
        "m2" => u(0, 2, 0, 0),
        "m3" => u(0, 3, 0, 0),
        "m3/s" => u(0, 3, -1, 0),
        "J" => u(1, 2, -2, 0),
        "W" => u(1, 2, -3, 0),
        _ => return None,
    })
}
