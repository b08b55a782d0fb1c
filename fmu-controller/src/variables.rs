//! The controller's variables, each declared once. Value references come in blocks of ten, as
//! in the plant FMU; two-index parameters use one block per row (`wp[j].q[i]` at
//! `800 + 10 (j-1) + (i-1)`, `fuzzy.c[i,l]` at `700 + 10 (i-1) + (l-1)`). Starts are the
//! library's defaults as `ControllerFmu::new()` holds them (`ControllerParams::paper`, the
//! paper's waypoints and segment times).
use crate::{model_err, ControllerFmu, NCYL, NSEG, NWP};
use hydroarm_control::fuzzy::NSETS;
use hydroarm_control::outputs::range;
use hydroarm_control::params::GAINS;
use hydroarm_control::Method;
use hydroarm_fmi_export::{field, Access, At, Declarations, EnumType, FmuError};
use hydroarm_model::N;
use std::ops::Range;

/// Name of the enumeration type of `method`.
pub const METHOD_TYPE: &str = "Method";

/// The block of value references of `GAINS[k]`: `400 + 10 GAIN_BLOCK[k]` (rl_layer came last).
const GAIN_BLOCK: [u32; 26] =
    [0, 1, 2, 3, 4, 5, 6, 7, 25, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19, 20, 21, 22, 23, 24];

/// The enumeration type `Method`: the codes and names of [`Method`].
pub fn method_type() -> EnumType {
    let items = Method::ALL.iter().map(|m| {
        let d = match m {
            Method::Afsmc => "proposed: sliding mode disturbance observer + adaptive fuzzy estimator + fast reaching law (Eqs. 31-41)",
            Method::AfsmcNoFuzzy => "proposed method without the fuzzy estimator (ablation of Fig. 13)",
            Method::SmcExp => "traditional SMC: same observer, exponential reaching law with saturation",
            Method::TsmcLeso => "existing method [9]: nonsingular fast terminal SMC + linear extended state observer",
        };
        (m.name(), m.code(), d)
    });
    EnumType { name: METHOD_TYPE, description: "control law (Sec. 5.3 of the paper)", items: items.collect() }
}

/// The outputs in `r` of the flat output block (the last evaluation's).
fn outputs(r: Range<usize>) -> impl FnOnce(At<ControllerFmu, f64>) -> Access<ControllerFmu, f64> {
    move |at| {
        let r2 = r.clone();
        at.field(
            move |c: &ControllerFmu| &c.outputs().as_slice()[r.clone()],
            move |c| &mut c.outputs_mut().as_mut_slice()[r2.clone()],
        )
    }
}

/// The reference outputs depend on the waypoint angles of their joint, the segment times and
/// `n_seg` only.
fn trajectory_of(i: usize) -> Vec<String> {
    let mut d: Vec<String> = (1..=NWP).map(|j| format!("wp[{j}].q[{i}]")).collect();
    d.extend((1..=NSEG).map(|s| format!("t_seg[{s}]")));
    d.push("n_seg".into());
    d
}

pub(crate) fn declare(v: &mut Declarations<ControllerFmu>) {
    v.time();
    // Inputs.
    v.reals("q", N, "measured joint angle (joint {i})", field!(q)).vr(10).input().unit("rad");
    v.reals("dq", N, "measured joint velocity (joint {i})", field!(dq)).vr(20).input().unit("rad/s");

    // Outputs: feedthrough ones depend on the inputs at the same instant.
    let (all, same_q) = (&["q", "dq"][..], |i: usize| vec![format!("q[{i}]")]);
    let tau = "joint torque command, saturated at tau_max (Eq. 41) (joint {i})";
    v.reals("tau", N, tau, outputs(range::TAU)).vr(100).output().unit("N.m").depends_on(all);
    let f = "cylinder force command of joint {i}: tau[{i}] divided by the moment arm dL/dq at the measured q (> 0 pushes the pins apart)";
    v.reals("cyl{i}.F", NCYL, f, outputs(range::CYLINDER_FORCE)).vr(110).first(2).output().unit("N").depends_on(all);
    let reference = [
        ("q_d", "reference joint angle (7th-order segments through the waypoints) (joint {i})", "rad", range::Q_D),
        ("dq_d", "reference joint velocity (joint {i})", "rad/s", range::DQ_D),
        ("ddq_d", "reference joint acceleration (joint {i})", "rad/s2", range::DDQ_D),
    ];
    for (k, (name, description, unit, r)) in reference.into_iter().enumerate() {
        v.reals(name, N, description, outputs(r))
            .vr(120 + 10 * k as u32)
            .output()
            .unit(unit)
            .depends_on(&[])
            .initial_depends_on_each(trajectory_of);
    }
    v.reals("e", N, "tracking error e = q - q_d (joint {i})", outputs(range::E))
        .vr(150)
        .output()
        .unit("rad")
        .depends_on_each(same_q);
    let s = "sliding variable s = de + C e (Eq. 31, rad/s); for tsmc_leso the terminal surface s_t (rad) (joint {i})";
    v.reals("s", N, s, outputs(range::S))
        .vr(160)
        .output()
        .depends_on_each(|i| vec![format!("q[{i}]"), format!("dq[{i}]")]);
    let f_obs = "lumped disturbance estimate F_hat = D(q) u_eq (Eq. 36; tsmc_leso: -D(q) x3), estimating friction minus external torque plus model error (joint {i})";
    v.reals("F_obs", N, f_obs, outputs(range::F_OBS)).vr(170).output().unit("N.m").depends_on(&["q"]);
    let f_fuzzy = "adaptive fuzzy compensation eta^T xi(dq) (Eq. 37; 0 unless method = afsmc) (joint {i})";
    v.reals("F_fuzzy", N, f_fuzzy, outputs(range::F_FUZZY))
        .vr(180)
        .output()
        .unit("N.m")
        .depends_on_each(|i| vec![format!("dq[{i}]")]);
    let unsat = "joint torque of the control law before saturation (joint {i})";
    v.reals("tau_unsat", N, unsat, outputs(range::TAU_UNSAT)).vr(190).output().unit("N.m").depends_on(all);
    let f_rl = "reaching-law torque D(q) rl(s) (Eq. 40; 0 for tsmc_leso) (joint {i})";
    v.reals("F_RL", N, f_rl, outputs(range::F_RL)).vr(200).output().unit("N.m").depends_on(all);

    // Parameters (all fixed: set them before exitInitializationMode).
    v.enumeration("method", "control law", METHOD_TYPE, |at| {
        at.value(
            |c: &ControllerFmu, _| c.params.method.code(),
            |c, _, x| {
                c.params.method = Method::from_code(x).map_err(|e| model_err("method", e))?;
                Ok(())
            },
        )
    })
    .vr(300)
    .parameter();
    let substeps = "explicit Euler sub-steps of the LESO per communication step";
    v.integer("leso.substeps", substeps, |at| {
        at.value(
            |c: &ControllerFmu, _| c.params.leso_substeps as i32,
            |c, _, x| {
                let n = usize::try_from(x).map_err(|_| FmuError::new(format!("leso.substeps = {x} must be >= 1")))?;
                c.params.leso_substeps = n;
                Ok(())
            },
        )
    })
    .parameter()
    .min(1)
    .max(10000);
    let n_seg = "number of trajectory segments used: waypoints wp[1..n_seg+1], times t_seg[1..n_seg]";
    v.integer("n_seg", n_seg, field!(n_seg)).parameter().min(1).max(NSEG as i32);
    let payload = "payload point mass at the origin of frame {7} in the controller's nominal model";
    v.real("nominal.payload_mass", payload, field!(payload_mass)).parameter().unit("kg").min(0.0);
    let scale = "factor on every link mass and inertia of the controller's nominal model";
    v.real("nominal.mass_scale", scale, field!(mass_scale)).parameter().unit("1").min(1e-3).max(1e3);
    for (g, block) in GAINS.iter().zip(GAIN_BLOCK) {
        let access = move |at: At<ControllerFmu, f64>| {
            at.field(move |c| (g.get)(&c.params).as_slice(), move |c| (g.get_mut)(&mut c.params).as_mut_slice())
        };
        let d = v.reals(g.name, N, &format!("{} (joint {{i}})", g.description), access);
        let d = d.vr(400 + 10 * block).parameter().min(0.0);
        if let Some(u) = g.unit {
            d.unit(u);
        }
    }
    for i in 0..N {
        let (name, j) = (format!("fuzzy.c[{},{{i}}]", i + 1), i + 1);
        let description = format!("centre of fuzzy set {{i}} on the velocity of joint {j} (Eq. 39)");
        v.reals(&name, NSETS, &description, field!(params.fuzzy_centres[i]))
            .vr(700 + 10 * i as u32)
            .parameter()
            .unit("rad/s");
    }
    for j in 0..NWP {
        let description = format!("waypoint {} joint {{i}} angle (default Tables 5/6)", j + 1);
        v.reals(&format!("wp[{}].q", j + 1), N, &description, field!(waypoints[j]))
            .vr(800 + 10 * j as u32)
            .parameter()
            .unit("rad");
    }
    for s in 0..NSEG {
        let (a, b) = (s + 1, s + 2);
        let description = format!("duration of segment {a} (wp[{a}] to wp[{b}]; default: the paper's GA time)");
        v.real(&format!("t_seg[{a}]"), &description, field!(t_seg[s]))
            .vr(900 + s as u32)
            .parameter()
            .unit("s")
            .min(1e-6);
    }
}
