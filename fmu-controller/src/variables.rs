//! The controller's variable table: value references and the FMI variables built from them.
//!
//! Value references come in blocks of ten (`base + index`, index 0-based), as in the plant FMU;
//! two-index parameters use one block per row (`wp[j].q[i]` at `WP + 10 (j-1) + (i-1)`,
//! `fuzzy.c[i,l]` at `FUZZY_C + 10 (i-1) + (l-1)`). Start values are the library defaults
//! (`ControllerParams::paper`, `params::paper_waypoints`, `PAPER_SEGMENT_TIMES`); the test
//! `starts_match_the_library` checks that the table and `ControllerFmu::new()` agree.
use hydroarm_control::fuzzy::NSETS;
use hydroarm_control::{ControllerParams, Method};
use hydroarm_fmi_export::{joint_reals, EnumType, Variable};
use hydroarm_model::params::{paper_waypoints, PAPER_SEGMENT_TIMES};
use hydroarm_model::{Vec7, N};

/// Number of hydraulic cylinders (joints 2..6).
pub const NCYL: usize = 5;
/// Waypoints in the table (Tables 5/6); `n_seg` of them minus one segments are used.
pub const NWP: usize = 8;
/// Segment times in the table.
pub const NSEG: usize = NWP - 1;
/// Name of the enumeration type of `method`.
pub const METHOD_TYPE: &str = "Method";

/// Value references.
pub mod vr {
    pub const TIME: u32 = 0;
    // Inputs.
    pub const Q: u32 = 10;
    pub const DQ: u32 = 20;
    // Outputs.
    pub const TAU: u32 = 100;
    /// `cyl2.F .. cyl6.F`.
    pub const CYL_F: u32 = 110;
    pub const Q_D: u32 = 120;
    pub const DQ_D: u32 = 130;
    pub const DDQ_D: u32 = 140;
    pub const E: u32 = 150;
    pub const S: u32 = 160;
    pub const F_OBS: u32 = 170;
    pub const F_FUZZY: u32 = 180;
    pub const TAU_UNSAT: u32 = 190;
    pub const F_RL: u32 = 200;
    // Scalar parameters.
    /// Enumeration `Method`.
    pub const METHOD: u32 = 300;
    /// Integer.
    pub const LESO_SUBSTEPS: u32 = 301;
    /// Integer: number of segments used (1..=7).
    pub const N_SEG: u32 = 302;
    pub const PAYLOAD_MASS: u32 = 303;
    pub const MASS_SCALE: u32 = 304;
    // Per-joint gains: see [`super::GAINS`] (blocks 400 ..= 650).
    pub const GAIN0: u32 = 400;
    /// `fuzzy.c[i,l]` at FUZZY_C + 10 (i - 1) + (l - 1).
    pub const FUZZY_C: u32 = 700;
    /// `wp[j].q[i]` at WP + 10 (j - 1) + (i - 1).
    pub const WP: u32 = 800;
    pub const T_SEG: u32 = 900;
}

/// One per-joint gain of [`ControllerParams`]: its block of value references, FMI name,
/// unit, description and field.
pub struct Gain {
    pub base: u32,
    pub name: &'static str,
    pub unit: Option<&'static str>,
    pub description: &'static str,
    pub get: fn(&ControllerParams) -> &Vec7,
    pub get_mut: fn(&mut ControllerParams) -> &mut Vec7,
}

macro_rules! gain {
    ($k:expr, $name:literal, $unit:expr, $desc:literal, $field:ident) => {
        Gain {
            base: vr::GAIN0 + 10 * $k,
            name: $name,
            unit: $unit,
            description: $desc,
            get: |p| &p.$field,
            get_mut: |p| &mut p.$field,
        }
    };
}

/// Every per-joint Real gain of [`ControllerParams`], in table order.
pub const GAINS: [Gain; 26] = [
    gain!(0, "C", Some("1/s"), "sliding surface slope C in s = de + C e (Eq. 31)", c),
    gain!(1, "k1", None, "fast reaching law (Eq. 40) gain k1 of |s|^lambda sign(s), unit rad/s2 per (rad/s)^lambda (torque = D(q) times it); k1 > k2", k1),
    gain!(2, "k2", None, "fast reaching law (Eq. 40) gain k2 of |s|^mu sign(s), unit rad/s2 per (rad/s)^mu", k2),
    gain!(3, "k3", Some("1/s"), "fast reaching law (Eq. 40) linear gain k3 of s", k3),
    gain!(4, "lambda1", Some("1"), "fast reaching law exponent lambda for |s| >= 1 (lambda1 > mu1 > 1)", lambda1),
    gain!(5, "mu1", Some("1"), "fast reaching law exponent mu for |s| >= 1", mu1),
    gain!(6, "lambda2", Some("1"), "fast reaching law exponent lambda for |s| < 1 (0 < lambda2 < mu2 < 1)", lambda2),
    gain!(7, "mu2", Some("1"), "fast reaching law exponent mu for |s| < 1", mu2),
    gain!(25, "rl_layer", Some("rad/s"), "fast reaching law linear layer for the sampled implementation (|s| below it: linear law); 0 = Eq. 40 exactly", rl_layer),
    gain!(8, "eps", Some("rad/s2"), "sliding mode observer injection gain eps, u = -eps sign(sigma) (Eq. 34)", eps),
    gain!(9, "eps_layer", Some("rad/s"), "observer boundary layer: sign(sigma) replaced by sat(sigma/eps_layer); 0 = pure sign", eps_layer),
    gain!(10, "gamma", Some("s"), "observer low-pass time constant gamma of the equivalent control (Eq. 35)", gamma),
    gain!(11, "fuzzy.width", Some("rad/s"), "width of the Gaussian fuzzy sets on the joint velocity (Eq. 39)", fuzzy_width),
    gain!(12, "rho", Some("rad/(N.m)"), "fuzzy adaptation constant rho of d eta/dt = -s xi / rho (Eq. 37)", fuzzy_rho),
    gain!(13, "smc_exp.k_sw", Some("rad/s2"), "smc_exp reaching law ds/dt = -k_sw sat(s/phi) - k s: switching gain k_sw", exp_k_sw),
    gain!(14, "smc_exp.k", Some("1/s"), "smc_exp reaching law linear gain k", exp_k),
    gain!(15, "smc_exp.phi", Some("rad/s"), "smc_exp boundary layer phi", exp_phi),
    gain!(16, "tsmc.a", None, "tsmc_leso surface s_t = e + a sig(e)^p + b sig(de)^r: a (rad^(1-p))", tsmc_a),
    gain!(17, "tsmc.p", Some("1"), "tsmc_leso surface exponent p (p > r)", tsmc_p),
    gain!(18, "tsmc.b", None, "tsmc_leso surface coefficient b (rad^(1-r) s^r)", tsmc_b),
    gain!(19, "tsmc.r", Some("1"), "tsmc_leso surface exponent r (1 < r < 2)", tsmc_r),
    gain!(20, "tsmc.ks", Some("1/s2"), "tsmc_leso reaching v = -ks s_t - kt sig(s_t)^kappa: linear gain ks", tsmc_ks),
    gain!(21, "tsmc.kt", None, "tsmc_leso reaching power gain kt (rad^(1-kappa)/s2)", tsmc_kt),
    gain!(22, "tsmc.kappa", Some("1"), "tsmc_leso reaching exponent kappa (> 0)", tsmc_kappa),
    gain!(23, "leso.omega", Some("1/s"), "linear extended state observer bandwidth omega_o, gains (3 w, 3 w^2, w^3)", leso_omega),
    gain!(24, "tau_max", Some("N.m"), "torque limit |tau| <= tau_max, applied before the observers see the torque (default Table 2 / SPEC.md)", tau_max),
];

/// The gain and joint (0-based) of a value reference in the gain blocks.
pub fn gain_of(r: u32) -> Option<(&'static Gain, usize)> {
    let i = (r % 10) as usize;
    let g = GAINS.iter().find(|g| g.base == r - r % 10)?;
    (i < N).then_some((g, i))
}

/// (joint, set) of a `fuzzy.c[i,l]` value reference, 0-based.
pub fn fuzzy_c_of(r: u32) -> Option<(usize, usize)> {
    let off = r.checked_sub(vr::FUZZY_C)?;
    let (i, l) = ((off / 10) as usize, (off % 10) as usize);
    (i < N && l < NSETS).then_some((i, l))
}

/// (waypoint, joint) of a `wp[j].q[i]` value reference, 0-based.
pub fn wp_of(r: u32) -> Option<(usize, usize)> {
    let off = r.checked_sub(vr::WP)?;
    let (j, i) = ((off / 10) as usize, (off % 10) as usize);
    (j < NWP && i < N).then_some((j, i))
}

/// Segment (0-based) of a `t_seg[s]` value reference.
pub fn t_seg_of(r: u32) -> Option<usize> {
    let s = r.checked_sub(vr::T_SEG)? as usize;
    (s < NSEG).then_some(s)
}

/// Index of `r` in the block `base .. base + n`.
pub fn at(r: u32, base: u32, n: usize) -> Option<usize> {
    (r >= base && r < base + n as u32).then(|| (r - base) as usize)
}

/// The enumeration type `Method`: the codes and names of [`Method`].
pub fn method_type() -> EnumType {
    EnumType {
        name: METHOD_TYPE,
        description: "control law (Sec. 5.3 of the paper)",
        items: Method::ALL
            .iter()
            .map(|m| {
                let d = match m {
                    Method::Afsmc => "proposed: sliding mode disturbance observer + adaptive fuzzy estimator + fast reaching law (Eqs. 31-41)",
                    Method::AfsmcNoFuzzy => "proposed method without the fuzzy estimator (ablation of Fig. 13)",
                    Method::SmcExp => "traditional SMC: same observer, exponential reaching law with saturation",
                    Method::TsmcLeso => "existing method [9]: nonsingular fast terminal SMC + linear extended state observer",
                };
                (m.name(), m.code(), d)
            })
            .collect(),
    }
}

/// Value references of the inputs q[1..7], dq[1..7].
pub fn input_vrs() -> Vec<u32> {
    (0..N as u32)
        .map(|i| vr::Q + i)
        .chain((0..N as u32).map(|i| vr::DQ + i))
        .collect()
}

/// Value references the reference trajectory is built from (waypoints, segment times, n_seg).
fn trajectory_vrs() -> Vec<u32> {
    let mut d: Vec<u32> = (0..NWP as u32)
        .flat_map(|j| (0..N as u32).map(move |i| vr::WP + 10 * j + i))
        .collect();
    d.extend((0..NSEG as u32).map(|s| vr::T_SEG + s));
    d.push(vr::N_SEG);
    d
}

/// Default parameters (the library's, `ControllerParams::paper(Method::Afsmc)`).
pub fn default_params() -> ControllerParams {
    ControllerParams::paper(Method::Afsmc).expect("the library's default gains are valid")
}

/// The complete table, in the order of the modelDescription.
pub fn variables() -> Vec<Variable> {
    use vr::*;
    let p = default_params();
    let wps = paper_waypoints();
    let inputs = input_vrs();
    let none: &[u32] = &[];
    let traj = trajectory_vrs();
    let joints = |base: u32, name: &str, desc: &str, f: &dyn Fn(Variable, usize) -> Variable| {
        joint_reals(base, name, desc, N, f)
    };
    let q_of = |i: usize| [Q + i as u32];
    let q_dq_of = |i: usize| [Q + i as u32, DQ + i as u32];
    let all_q: Vec<u32> = (0..N as u32).map(|i| Q + i).collect();

    let mut v = vec![Variable::time(TIME)];
    // Inputs.
    v.extend(joints(Q, "q", "measured joint angle", &|v, i| {
        v.input(wps[0][i]).unit("rad")
    }));
    v.extend(joints(DQ, "dq", "measured joint velocity", &|v, _| {
        v.input(0.0).unit("rad/s")
    }));

    // Outputs: feedthrough ones depend on the inputs at the same instant.
    v.extend(joints(
        TAU,
        "tau",
        "joint torque command, saturated at tau_max (Eq. 41)",
        &|v, _| v.output().unit("N.m").depends_on(&inputs),
    ));
    for k in 0..NCYL {
        v.push(
            Variable::real(
                CYL_F + k as u32,
                &format!("cyl{}.F", k + 2),
                &format!(
                    "cylinder force command of joint {}: tau[{}] divided by the moment arm dL/dq at the measured q (> 0 pushes the pins apart)",
                    k + 2,
                    k + 2
                ),
            )
            .output()
            .unit("N")
            .depends_on(&inputs),
        );
    }
    let reference = |v: Variable, i: usize, unit: &'static str| -> Variable {
        let mut d: Vec<u32> = traj
            .iter()
            .copied()
            .filter(|&r| wp_of(r).is_none_or(|(_, k)| k == i))
            .collect();
        d.sort_unstable();
        v.output().unit(unit).depends_on(none).initial_depends_on(&d)
    };
    v.extend(joints(
        Q_D,
        "q_d",
        "reference joint angle (7th-order segments through the waypoints)",
        &|v, i| reference(v, i, "rad"),
    ));
    v.extend(joints(DQ_D, "dq_d", "reference joint velocity", &|v, i| {
        reference(v, i, "rad/s")
    }));
    v.extend(joints(DDQ_D, "ddq_d", "reference joint acceleration", &|v, i| {
        reference(v, i, "rad/s2")
    }));
    v.extend(joints(E, "e", "tracking error e = q - q_d", &|v, i| {
        v.output().unit("rad").depends_on(&q_of(i))
    }));
    v.extend(joints(
        S,
        "s",
        "sliding variable s = de + C e (Eq. 31, rad/s); for tsmc_leso the terminal surface s_t (rad)",
        &|v, i| v.output().depends_on(&q_dq_of(i)),
    ));
    v.extend(joints(
        F_OBS,
        "F_obs",
        "lumped disturbance estimate F_hat = D(q) u_eq (Eq. 36; tsmc_leso: -D(q) x3), estimating friction minus external torque plus model error",
        &|v, _| v.output().unit("N.m").depends_on(&all_q),
    ));
    v.extend(joints(
        F_FUZZY,
        "F_fuzzy",
        "adaptive fuzzy compensation eta^T xi(dq) (Eq. 37; 0 unless method = afsmc)",
        &|v, i| v.output().unit("N.m").depends_on(&[DQ + i as u32]),
    ));
    v.extend(joints(
        TAU_UNSAT,
        "tau_unsat",
        "joint torque of the control law before saturation",
        &|v, _| v.output().unit("N.m").depends_on(&inputs),
    ));
    v.extend(joints(
        F_RL,
        "F_RL",
        "reaching-law torque D(q) rl(s) (Eq. 40; 0 for tsmc_leso)",
        &|v, _| v.output().unit("N.m").depends_on(&inputs),
    ));

    // Parameters (all fixed: set them before exitInitializationMode).
    v.push(Variable::enumeration(METHOD, "method", "control law", METHOD_TYPE).parameter(p.method.code()));
    v.push(
        Variable::integer(
            LESO_SUBSTEPS,
            "leso.substeps",
            "explicit Euler sub-steps of the LESO per communication step",
        )
        .parameter(p.leso_substeps as i32)
        .min(1.0)
        .max(10000.0),
    );
    v.push(
        Variable::integer(
            N_SEG,
            "n_seg",
            "number of trajectory segments used: waypoints wp[1..n_seg+1], times t_seg[1..n_seg]",
        )
        .parameter(NSEG as i32)
        .min(1.0)
        .max(NSEG as f64),
    );
    v.push(
        Variable::real(
            PAYLOAD_MASS,
            "nominal.payload_mass",
            "payload point mass at the origin of frame {7} in the controller's nominal model",
        )
        .parameter(0.0)
        .unit("kg")
        .min(0.0),
    );
    v.push(
        Variable::real(
            MASS_SCALE,
            "nominal.mass_scale",
            "factor on every link mass and inertia of the controller's nominal model",
        )
        .parameter(1.0)
        .unit("1")
        .min(1e-3)
        .max(1e3),
    );
    for g in GAINS.iter() {
        v.extend(joints(g.base, g.name, g.description, &|v, i| {
            let v = v.parameter((g.get)(&p)[i]).min(0.0);
            match g.unit {
                Some(u) => v.unit(u),
                None => v,
            }
        }));
    }
    for i in 0..N {
        for l in 0..NSETS {
            v.push(
                Variable::real(
                    FUZZY_C + 10 * i as u32 + l as u32,
                    &format!("fuzzy.c[{},{}]", i + 1, l + 1),
                    &format!(
                        "centre of fuzzy set {} on the velocity of joint {} (Eq. 39)",
                        l + 1,
                        i + 1
                    ),
                )
                .parameter(p.fuzzy_centres[i][l])
                .unit("rad/s"),
            );
        }
    }
    for (j, w) in wps.iter().enumerate() {
        for i in 0..N {
            v.push(
                Variable::real(
                    WP + 10 * j as u32 + i as u32,
                    &format!("wp[{}].q[{}]", j + 1, i + 1),
                    &format!("waypoint {} joint {} angle (default Tables 5/6)", j + 1, i + 1),
                )
                .parameter(w[i])
                .unit("rad"),
            );
        }
    }
    for (s, t) in PAPER_SEGMENT_TIMES.iter().enumerate() {
        v.push(
            Variable::real(
                T_SEG + s as u32,
                &format!("t_seg[{}]", s + 1),
                &format!(
                    "duration of segment {} (wp[{}] to wp[{}]; default: the paper's GA time)",
                    s + 1,
                    s + 1,
                    s + 2
                ),
            )
            .parameter(*t)
            .unit("s")
            .min(1e-6),
        );
    }
    v
}

/// Value references of the Reals the model stores (inputs and parameters), in table order.
pub fn stored_real_vrs() -> Vec<u32> {
    hydroarm_fmi_export::variable::stored_real_vrs(&variables())
}
