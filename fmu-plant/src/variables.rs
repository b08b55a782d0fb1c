//! The plant's variable table: value references and the FMI variables built from them.
//!
//! Value references come in blocks of ten (`base + index`, index 0-based), so a block's name
//! and its element follow from `vr - vr % 10` and `vr % 10`. Start values are the defaults of
//! the library (`Model::paper()`, `PlantConfig::default()`, waypoint 1 at rest); the test
//! `starts_match_the_model` checks that the table and `Plant::new()` agree.
use hydroarm_fmi_export::{joint_reals, Variable};
use hydroarm_model::params::{paper_friction, paper_limits, paper_waypoints};
use hydroarm_model::plant::PlantConfig;
use hydroarm_model::{cylinders, N};

/// Number of hydraulic cylinders (joints 2..6).
pub const NCYL: usize = 5;

/// Value references.
pub mod vr {
    pub const TIME: u32 = 0;
    // Inputs.
    /// `tau[1..7]`.
    pub const TAU: u32 = 10;
    /// `cyl2.F .. cyl6.F`.
    pub const CYL_F: u32 = 20;
    /// `tau_ext[1..7]`.
    pub const TAU_EXT: u32 = 30;
    // Outputs.
    pub const Q: u32 = 100;
    pub const DQ: u32 = 110;
    pub const DDQ: u32 = 120;
    pub const TAU_F: u32 = 130;
    pub const CYL_L: u32 = 140;
    pub const CYL_V: u32 = 150;
    pub const CYL_ARM: u32 = 160;
    /// Tool pose block: x, y, z, roll, pitch, yaw, qw, qx, qy, qz.
    pub const EE: u32 = 170;
    pub const EE_X: u32 = 170;
    pub const EE_Y: u32 = 171;
    pub const EE_Z: u32 = 172;
    pub const EE_ROLL: u32 = 173;
    pub const EE_PITCH: u32 = 174;
    pub const EE_YAW: u32 = 175;
    pub const EE_QW: u32 = 176;
    pub const EE_QX: u32 = 177;
    pub const EE_QY: u32 = 178;
    pub const EE_QZ: u32 = 179;
    pub const ENERGY: u32 = 180;
    /// Boolean `stop_active[1..7]`.
    pub const STOP_ACTIVE: u32 = 190;
    // Parameters.
    pub const Q0: u32 = 200;
    pub const DQ0: u32 = 210;
    /// Scalar block: g, payload_mass, mass_scale, h_max, h_contact.
    pub const SCALARS: u32 = 220;
    pub const G: u32 = 220;
    pub const PAYLOAD_MASS: u32 = 221;
    pub const MASS_SCALE: u32 = 222;
    pub const H_MAX: u32 = 223;
    pub const H_CONTACT: u32 = 224;
    /// Booleans.
    pub const FRICTION_ON: u32 = 230;
    pub const END_STOPS_ON: u32 = 231;
    /// `friction.a1[i]` at FRICTION_A, `a2` at FRICTION_A + 10, `a3` at FRICTION_A + 20.
    pub const FRICTION_A: u32 = 300;
    /// `friction.b1[i]` at FRICTION_B, `b2` at + 10, `b3` at + 20.
    pub const FRICTION_B: u32 = 330;
    pub const STOP_K: u32 = 400;
    pub const STOP_C: u32 = 410;
    pub const STOP_Q_MIN: u32 = 420;
    pub const STOP_Q_MAX: u32 = 430;
    /// Cylinder k (0 = joint 2) at PIN + 10 k: base.x, base.y, base.z, rod.x, rod.y, rod.z.
    pub const PIN: u32 = 500;
}

/// Value references of every input (the direct dependencies of `ddq`).
pub fn input_vrs() -> Vec<u32> {
    let idx = |base: u32, n: usize| (0..n as u32).map(move |i| base + i);
    idx(vr::TAU, N)
        .chain(idx(vr::CYL_F, NCYL))
        .chain(idx(vr::TAU_EXT, N))
        .collect()
}

/// Name of cylinder k (0-based): `cyl2` .. `cyl6`.
pub fn cyl_name(k: usize) -> String {
    format!("cyl{}", k + 2)
}

const AXES: [&str; 3] = ["x", "y", "z"];

/// The complete table, in the order of the modelDescription.
pub fn variables() -> Vec<Variable> {
    use vr::*;
    let q0 = paper_waypoints()[0];
    let cfg = PlantConfig::default();
    let lim = paper_limits();
    let fr = paper_friction();
    let pins = cylinders::default_pins();
    let none: &[u32] = &[];
    // Element i (0-based) of a 7-vector block, named base[i+1].
    let joints = |base: u32, name: &str, desc: &str, f: &dyn Fn(Variable, usize) -> Variable| {
        joint_reals(base, name, desc, N, f)
    };
    let cyls = |base: u32, field: &str, desc: &str, f: &dyn Fn(Variable, usize) -> Variable| -> Vec<Variable> {
        (0..NCYL)
            .map(|k| {
                f(
                    Variable::real(
                        base + k as u32,
                        &format!("{}.{field}", cyl_name(k)),
                        &format!("{desc} (joint {})", k + 2),
                    ),
                    k,
                )
            })
            .collect()
    };
    let pin_deps = |k: usize| -> Vec<u32> {
        let mut d: Vec<u32> = (0..6).map(|c| PIN + 10 * k as u32 + c).collect();
        d.push(Q0 + k as u32 + 1);
        d
    };

    let mut v = vec![Variable::time(TIME)];
    // Inputs.
    v.extend(joints(TAU, "tau", "joint torque or hydraulic motor torque", &|v, _| {
        v.input(0.0).unit("N.m")
    }));
    v.extend(cyls(
        CYL_F,
        "F",
        "cylinder force, > 0 pushes the pins apart; acts on the joint as F dL/dq",
        &|v, _| v.input(0.0).unit("N"),
    ));
    v.extend(joints(TAU_EXT, "tau_ext", "external disturbance torque", &|v, _| {
        v.input(0.0).unit("N.m")
    }));

    // Outputs.
    v.extend(joints(Q, "q", "joint angle", &|v, i| {
        v.output()
            .unit("rad")
            .depends_on(none)
            .initial_depends_on(&[Q0 + i as u32])
    }));
    v.extend(joints(DQ, "dq", "joint velocity", &|v, i| {
        v.output()
            .unit("rad/s")
            .depends_on(none)
            .initial_depends_on(&[DQ0 + i as u32])
    }));
    let inputs = input_vrs();
    v.extend(joints(
        DDQ,
        "ddq",
        "joint acceleration at the current state and inputs (direct feedthrough)",
        &|v, _| v.output().unit("rad/s2").depends_on(&inputs),
    ));
    v.extend(joints(
        TAU_F,
        "tau_f",
        "friction torque Ff(dq) of Eq. 47, subtracted from the applied torque (0 if friction_on = false)",
        &|v, i| {
            let mut d = vec![DQ0 + i as u32, FRICTION_ON];
            d.extend((0..3).flat_map(|k| [FRICTION_A + 10 * k + i as u32, FRICTION_B + 10 * k + i as u32]));
            v.output().unit("N.m").depends_on(none).initial_depends_on(&d)
        },
    ));
    v.extend(cyls(CYL_L, "L", "cylinder pin-to-pin length L", &|v, k| {
        v.output()
            .unit("m")
            .min(0.0)
            .depends_on(none)
            .initial_depends_on(&pin_deps(k))
    }));
    v.extend(cyls(CYL_V, "v", "cylinder extension rate dL/dt", &|v, k| {
        let mut d = pin_deps(k);
        d.push(DQ0 + k as u32 + 1);
        v.output().unit("m/s").depends_on(none).initial_depends_on(&d)
    }));
    v.extend(cyls(
        CYL_ARM,
        "arm",
        "cylinder moment arm dL/dq (m per rad = N.m per N)",
        &|v, k| v.output().unit("m").depends_on(none).initial_depends_on(&pin_deps(k)),
    ));
    let q0s: Vec<u32> = (0..N as u32).map(|i| Q0 + i).collect();
    let ee = [
        ("x", "m", "tool (frame {7}) origin x in the base frame {0}"),
        ("y", "m", "tool origin y in {0}"),
        ("z", "m", "tool origin z in {0}"),
        (
            "roll",
            "rad",
            "tool orientation roll: R_07 = RotZ(yaw) RotY(pitch) RotX(roll) (rotations about the fixed axes X, then Y, then Z)",
        ),
        ("pitch", "rad", "tool orientation pitch, in [-pi/2, pi/2]"),
        (
            "yaw",
            "rad",
            "tool orientation yaw (at pitch = +-pi/2 roll is 0 and yaw carries the rotation)",
        ),
        ("qw", "1", "tool orientation unit quaternion of R_07, scalar part"),
        ("qx", "1", "tool orientation unit quaternion, x part"),
        ("qy", "1", "tool orientation unit quaternion, y part"),
        ("qz", "1", "tool orientation unit quaternion, z part"),
    ];
    for (k, (n, u, d)) in ee.iter().enumerate() {
        v.push(
            Variable::real(EE + k as u32, &format!("ee.{n}"), d)
                .output()
                .unit(u)
                .depends_on(none)
                .initial_depends_on(&q0s),
        );
    }
    v.push(
        Variable::real(
            ENERGY,
            "energy",
            "total mechanical energy: kinetic + gravitational (zero at z0 = 0) + end-stop springs",
        )
        .output()
        .unit("J")
        .depends_on(none),
    );
    for i in 0..N {
        let u = i as u32;
        v.push(
            Variable::boolean(
                STOP_ACTIVE + u,
                &format!("stop_active[{}]", i + 1),
                &format!(
                    "joint {} is beyond an end stop (end_stops_on and q outside [stop.q_min, stop.q_max])",
                    i + 1
                ),
            )
            .output()
            .depends_on(none)
            .initial_depends_on(&[Q0 + u, END_STOPS_ON, STOP_Q_MIN + u, STOP_Q_MAX + u]),
        );
    }

    // Parameters: the initial state is fixed, everything else tunable (takes effect at the next step).
    v.extend(joints(
        Q0,
        "q0",
        "initial joint angle (default: waypoint 1, Table 5)",
        &|v, i| v.parameter(q0[i]).unit("rad"),
    ));
    v.extend(joints(DQ0, "dq0", "initial joint velocity", &|v, _| {
        v.parameter(0.0).unit("rad/s")
    }));
    v.push(
        Variable::real(G, "g", "gravitational acceleration, acting along -Z0")
            .tunable(9.8)
            .unit("m/s2")
            .min(0.0),
    );
    v.push(
        Variable::real(
            PAYLOAD_MASS,
            "payload_mass",
            "payload point mass at the origin of frame {7} (model uncertainty)",
        )
        .tunable(0.0)
        .unit("kg")
        .min(0.0),
    );
    v.push(
        Variable::real(
            MASS_SCALE,
            "mass_scale",
            "factor on every link mass and inertia (model uncertainty)",
        )
        .tunable(1.0)
        .unit("1")
        .min(1e-3)
        .max(1e3),
    );
    v.push(
        Variable::real(
            H_MAX,
            "h_max",
            "largest internal step of the RKN4 integrator (Runge-Kutta-Nystrom, 4th order): each doStep of size h is cut into ceil(h / h_max) equal slots, each one RKN4 step while no joint is beyond an end stop",
        )
        .tunable(cfg.h_max)
        .unit("s")
        .min(1e-7)
        .max(0.1),
    );
    v.push(
        Variable::real(
            H_CONTACT,
            "h_contact",
            "largest internal RKN4 step where an end stop acts: a slot in which a joint is beyond a stop (at an RKN4 stage or its end) is redone with ceil(slot / h_contact) equal sub-steps; >= h_max: no refinement",
        )
        .tunable(cfg.h_contact)
        .unit("s")
        .min(1e-7)
        .max(0.1),
    );
    v.push(Variable::boolean(FRICTION_ON, "friction_on", "joint friction of Eq. 47 on").tunable(cfg.friction_on));
    v.push(
        Variable::boolean(
            END_STOPS_ON,
            "end_stops_on",
            "mechanical end stops (spring-dampers beyond stop.q_min / stop.q_max) on",
        )
        .tunable(cfg.end_stops_on),
    );
    let fa = [
        (
            "a1",
            "N.m",
            "friction a1 of Eq. 47 (Table 7), amplitude of a1 (tanh(b1 dq) - tanh(b2 dq))",
        ),
        ("a2", "N.m", "friction a2 of Eq. 47, amplitude of a2 tanh(b3 dq)"),
        ("a3", "N.m.s/rad", "friction a3 of Eq. 47, viscous coefficient of a3 dq"),
    ];
    for (k, (n, u, d)) in fa.iter().enumerate() {
        v.extend(joints(
            FRICTION_A + 10 * k as u32,
            &format!("friction.{n}"),
            d,
            &|v, i| v.tunable(fr.a[i][k]).unit(u).min(0.0),
        ));
    }
    let fb = [
        ("b1", "friction b1 of Eq. 47 (Table 8)"),
        ("b2", "friction b2 of Eq. 47 (Table 8)"),
        ("b3", "friction b3 of Eq. 47 (Table 8)"),
    ];
    for (k, (n, d)) in fb.iter().enumerate() {
        v.extend(joints(
            FRICTION_B + 10 * k as u32,
            &format!("friction.{n}"),
            d,
            &|v, i| v.tunable(fr.b[i][k]).unit("s/rad").min(0.0),
        ));
    }
    v.extend(joints(
        STOP_K,
        "stop.k",
        "end-stop stiffness k (default D_ii w^2 with w = 100 rad/s)",
        &|v, i| v.tunable(cfg.stop_stiffness[i]).unit("N.m/rad").min(0.0),
    ));
    v.extend(joints(
        STOP_C,
        "stop.c",
        "end-stop damping c (default 2 zeta D_ii w with zeta = 1)",
        &|v, i| v.tunable(cfg.stop_damping[i]).unit("N.m.s/rad").min(0.0),
    ));
    v.extend(joints(
        STOP_Q_MIN,
        "stop.q_min",
        "lower end-stop position (default: Table 2 range)",
        &|v, i| v.tunable(lim.q_min[i]).unit("rad"),
    ));
    v.extend(joints(
        STOP_Q_MAX,
        "stop.q_max",
        "upper end-stop position (default: Table 2 range)",
        &|v, i| v.tunable(lim.q_max[i]).unit("rad"),
    ));
    for (k, p) in pins.iter().enumerate() {
        for (c, axis) in AXES.iter().enumerate() {
            v.push(
                Variable::real(
                    PIN + 10 * k as u32 + c as u32,
                    &format!("{}.base.{axis}", cyl_name(k)),
                    &format!("cylinder base pin A, {axis} coordinate in frame {{{}}}", k + 1),
                )
                .tunable(p.base[c])
                .unit("m"),
            );
        }
        for (c, axis) in AXES.iter().enumerate() {
            v.push(
                Variable::real(
                    PIN + 10 * k as u32 + 3 + c as u32,
                    &format!("{}.rod.{axis}", cyl_name(k)),
                    &format!("cylinder rod pin B, {axis} coordinate in frame {{{}}}", k + 2),
                )
                .tunable(p.rod[c])
                .unit("m"),
            );
        }
    }
    v
}

/// Value references of the Reals the model stores (inputs and parameters), in table order.
pub fn stored_real_vrs() -> Vec<u32> {
    hydroarm_fmi_export::variable::stored_real_vrs(&variables())
}

/// The README's variable table (markdown), one row per variable in table order; the test
/// `readme_lists_every_variable` keeps README.md in step with it.
pub fn markdown_table() -> String {
    use hydroarm_fmi_export::variable::Kind;
    let mut s = String::from(
        "| name | vr | causality | variability | unit | start | range | description |\n|---|---|---|---|---|---|---|---|\n",
    );
    for v in variables() {
        let (unit, start, range) = match &v.kind {
            Kind::Real { start, unit, min, max } => (
                unit.unwrap_or("").to_string(),
                start.map(|x| x.to_string()).unwrap_or_default(),
                match (min, max) {
                    (None, None) => String::new(),
                    (a, b) => format!(
                        "{} .. {}",
                        a.map(|x| x.to_string()).unwrap_or_default(),
                        b.map(|x| x.to_string()).unwrap_or_default()
                    ),
                },
            ),
            Kind::Boolean { start } => (
                "Boolean".into(),
                start.map(|x| x.to_string()).unwrap_or_default(),
                String::new(),
            ),
            _ => (String::new(), String::new(), String::new()),
        };
        s.push_str(&format!(
            "| `{}` | {} | {} | {} | {} | {} | {} | {} |\n",
            v.name,
            v.vr,
            v.causality.as_str(),
            v.variability.as_str(),
            unit,
            start,
            range,
            v.description.replace('|', "\\|")
        ));
    }
    s
}
