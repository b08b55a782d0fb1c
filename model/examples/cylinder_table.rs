//! Print the table of the default cylinder pins (model/src/cylinders.rs module docs) from the
//! code: design parameters, pin coordinates, and the ranges of length, moment arm and included
//! angle over each joint's Table 2 range.
//!
//! `cargo run --release -p hydroarm-model --example cylinder_table`
use hydroarm_model::cylinders;
use hydroarm_model::kinematics::dh_transform;
use hydroarm_model::Model;

fn main() {
    let m = Model::paper();
    println!("| joint | a (m) | b (m) | gamma (deg) | A in {{i-1}} (m) | B in {{i}} (m) | L range (m) | dL/dq range (m) | included angle (deg) |");
    println!("|---|---|---|---|---|---|---|---|---|");
    for (k, p) in m.cylinders.iter().enumerate() {
        let r = cylinders::ranges(&m, k, 2000).expect("the paper's cylinders drive joints 2..6");
        // The base pin in frame {i} at q_i = 0: (a cos gamma, a sin gamma, 0).
        let a_local = dh_transform(&m.dh[p.joint - 1], 0.0).inverse_transform_point(&p.base.into());
        let (a, b) = (a_local.x.hypot(a_local.y), p.rod.norm());
        // Exact zeros print as 0 (a coordinate of -5.6e-17 is a rounding of zero).
        let c = |x: f64, d: usize| if x.abs() < 1e-12 { "0".to_string() } else { format!("{x:.d$}") };
        let (l, arm, phi) = (r.length, r.arm, r.included_angle);
        println!(
            "| {} | {a:.2} | {b:.2} | {:.2} | ({}, {}, {}) | ({}, {}, {}) | {:.3} .. {:.3} | {:.3} .. {:.3} | {:.1} .. {:.1} |",
            p.joint,
            a_local.y.atan2(a_local.x).to_degrees(),
            c(p.base.x, 4),
            c(p.base.y, 4),
            c(p.base.z, 4),
            c(p.rod.x, 2),
            c(p.rod.y, 2),
            c(p.rod.z, 2),
            l.0,
            l.1,
            arm.0,
            arm.1,
            phi.0.to_degrees(),
            phi.1.to_degrees(),
        );
    }
}
