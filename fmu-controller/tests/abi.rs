//! The controller FMU through its real C ABI: variable table and defaults, ModelStructure,
//! the method enumeration, direct feedthrough, reference sampling, FMU state replay, and errors.
mod common;
use common::{bits, init_mode, ready, with_method, ControllerCalls};
use hydroarm_control::closed_loop::{ClosedLoopConfig, Scenario};
use hydroarm_control::fuzzy::NSETS;
use hydroarm_control::params::GAINS;
use hydroarm_control::{Controller, ControllerParams, Method};
use hydroarm_controller::{ControllerFmu, NCYL};
use hydroarm_fmi_export::description::variables;
use hydroarm_fmi_export::types::*;
use hydroarm_fmi_export::variable::{Kind, Variable};
use hydroarm_fmi_export::{Causality, FmuModel, Variability};
use hydroarm_fmi_host::Instance;
use hydroarm_model::plant::{self, PlantInputs, PlantState};
use hydroarm_model::trajectory::Trajectory;
use hydroarm_model::{cylinders, params, Model, Vec7, N};

fn vars() -> Vec<Variable> {
    variables::<ControllerFmu>().expect("valid declarations")
}

fn var(name: &str) -> Variable {
    vars().into_iter().find(|v| v.name == name).unwrap_or_else(|| panic!("no variable {name}"))
}

#[test]
fn table_is_valid() {
    let errs = hydroarm_fmi_export::description::check_table(&ControllerFmu::info(), &vars());
    assert!(errs.is_empty(), "{errs:?}");
    let vars = vars();
    let count = |c: Causality| vars.iter().filter(|v| v.causality == c).count();
    assert_eq!(count(Causality::Input), 2 * N);
    assert_eq!(count(Causality::Output), 10 * N + NCYL);
    // 26 gains x 7, 42 fuzzy centres, 56 waypoint angles, 7 segment times, 5 scalars.
    assert_eq!(count(Causality::Parameter), 26 * N + N * NSETS + 8 * N + 7 + 5);
    // Every parameter is fixed: the controller is built once, at exitInitializationMode.
    assert!(vars.iter().filter(|v| v.causality == Causality::Parameter).all(|v| v.variability == Variability::Fixed));
    for name in [
        "tau[7]",
        "cyl2.F",
        "cyl6.F",
        "q_d[1]",
        "dq_d[3]",
        "ddq_d[7]",
        "e[2]",
        "s[4]",
        "F_obs[5]",
        "F_fuzzy[6]",
        "C[1]",
        "k1[7]",
        "lambda2[3]",
        "eps[1]",
        "gamma[2]",
        "rho[3]",
        "fuzzy.c[7,6]",
        "wp[8].q[7]",
        "t_seg[7]",
        "tau_max[6]",
        "tsmc.kappa[1]",
        "leso.omega[2]",
        "smc_exp.phi[4]",
    ] {
        var(name);
    }
    let xml = hydroarm_controller::model_description().unwrap();
    assert!(xml.contains("<SimpleType name=\"Method\""), "no enumeration type Method");
    assert!(xml.contains("declaredType=\"Method\""), "method is not of type Method");
    for m in Method::ALL {
        assert!(xml.contains(&format!("name=\"{}\"", m.name())), "item {m} missing");
    }
}

/// Every start value in the table is what a fresh instance reports and what the library's
/// defaults are (ControllerParams::paper, Tables 5/6, the GA segment times, Table 2 limits).
#[test]
fn starts_are_the_library_defaults() {
    let p = ControllerParams::paper(Method::Afsmc).unwrap();
    // The FMU has one set of starts for all methods: the library must agree.
    for m in Method::ALL {
        let mut pm = ControllerParams::paper(m).unwrap();
        pm.method = Method::Afsmc;
        assert_eq!(pm, p, "{m} has method-specific defaults: the FMU table cannot express them");
    }
    // Every field of ControllerParams is mapped (this fails to compile when a field is added).
    let ControllerParams {
        method,
        c,
        k1,
        k2,
        k3,
        lambda1,
        mu1,
        lambda2,
        mu2,
        rl_layer,
        eps,
        eps_layer,
        gamma,
        fuzzy_centres,
        fuzzy_width,
        fuzzy_rho,
        exp_k_sw,
        exp_k,
        exp_phi,
        tsmc_a,
        tsmc_p,
        tsmc_b,
        tsmc_r,
        tsmc_ks,
        tsmc_kt,
        tsmc_kappa,
        leso_omega,
        leso_substeps,
        tau_max,
    } = p.clone();
    let _ = (
        method,
        c,
        k1,
        k2,
        k3,
        lambda1,
        mu1,
        lambda2,
        mu2,
        rl_layer,
        eps,
        eps_layer,
        gamma,
        fuzzy_centres,
        fuzzy_width,
        fuzzy_rho,
    );
    let _ = (
        exp_k_sw,
        exp_k,
        exp_phi,
        tsmc_a,
        tsmc_p,
        tsmc_b,
        tsmc_r,
        tsmc_ks,
        tsmc_kt,
        tsmc_kappa,
        leso_omega,
        leso_substeps,
    );
    assert_eq!(GAINS.len(), 26);
    assert_eq!(tau_max, Model::paper().limits.tau_max);
    assert_eq!(tau_max, Vec7::from([9000.0, 8000.0, 7000.0, 3000.0, 800.0, 100.0, 50.0]));

    let f = init_mode();
    for v in vars() {
        match v.kind {
            Kind::Real { start: Some(s), .. } => {
                assert_eq!(f.real(&v.name).to_bits(), s.to_bits(), "{}", v.name)
            }
            Kind::Integer { start: Some(s), .. } | Kind::Enumeration { start: Some(s), .. } => {
                assert_eq!(f.int(&v.name), s, "{}", v.name)
            }
            _ => {}
        }
    }
    for g in GAINS.iter() {
        let vr0 = var(&format!("{}[1]", g.name)).vr;
        assert_eq!((vr0 - 400) % 10, 0, "{}: a block of ten", g.name);
        for i in 0..N {
            let v = var(&format!("{}[{}]", g.name, i + 1));
            assert_eq!(v.vr, vr0 + i as u32);
            let Kind::Real { start: Some(s), unit, .. } = v.kind else { panic!() };
            assert_eq!((s, unit), ((g.get)(&p)[i], g.unit), "{}", v.name);
        }
    }
    let w = params::paper_waypoints();
    assert_eq!(f.real("wp[8].q[7]"), w[7][6]);
    assert_eq!(f.real("wp[3].q[4]"), w[2][3]);
    assert_eq!(f.real("t_seg[7]"), 2.34);
    assert_eq!(f.real("fuzzy.c[7,6]"), p.fuzzy_centres[6][5]);
    assert_eq!(f.int("method"), 1);
    assert_eq!(f.int("n_seg"), 7);
    assert_eq!(f.int("leso.substeps"), p.leso_substeps as i32);
    // Inputs start on the reference at rest: the outputs are the holding torques.
    assert_eq!(f.real7("q"), w[0]);
    assert_eq!(f.real7("e"), Vec7::zeros());
}

/// ModelStructure: feedthrough outputs list exactly the inputs they depend on; the reference
/// outputs depend on no input.
#[test]
fn model_structure_dependencies() {
    let vr = |name: &str| var(name).vr;
    let q: Vec<u32> = (1..=N).map(|i| vr(&format!("q[{i}]"))).collect();
    let dq: Vec<u32> = (1..=N).map(|i| vr(&format!("dq[{i}]"))).collect();
    let all: Vec<u32> = q.iter().chain(dq.iter()).copied().collect();
    for i in 1..=N {
        let k = i - 1;
        assert_eq!(var(&format!("tau[{i}]")).dependencies.as_deref(), Some(&all[..]));
        assert_eq!(var(&format!("tau_unsat[{i}]")).dependencies.as_deref(), Some(&all[..]));
        assert_eq!(var(&format!("F_RL[{i}]")).dependencies.as_deref(), Some(&all[..]));
        assert_eq!(var(&format!("e[{i}]")).dependencies.as_deref(), Some(&[q[k]][..]));
        assert_eq!(var(&format!("s[{i}]")).dependencies.as_deref(), Some(&[q[k], dq[k]][..]));
        assert_eq!(var(&format!("F_obs[{i}]")).dependencies.as_deref(), Some(&q[..]));
        assert_eq!(var(&format!("F_fuzzy[{i}]")).dependencies.as_deref(), Some(&[dq[k]][..]));
        for r in ["q_d", "dq_d", "ddq_d"] {
            let v = var(&format!("{r}[{i}]"));
            assert_eq!(v.dependencies.as_deref(), Some(&[][..]), "{r}[{i}]");
            let init = v.initial_dependencies.unwrap();
            assert!(
                init.contains(&vr(&format!("wp[4].q[{i}]")))
                    && init.contains(&vr("t_seg[3]"))
                    && init.contains(&vr("n_seg"))
            );
            assert!(!init.contains(&vr(&format!("wp[4].q[{}]", i % N + 1))));
        }
    }
    for k in 2..=6 {
        assert_eq!(var(&format!("cyl{k}.F")).dependencies.as_deref(), Some(&all[..]));
    }
    // In the XML: the Unknown of q_d[1] has dependencies="" and tau[1] lists 14 indices.
    let xml = hydroarm_controller::model_description().unwrap();
    let index = |name: &str| vars().iter().position(|v| v.name == name).unwrap() + 1;
    assert!(xml.contains(&format!("<Unknown index=\"{}\" dependencies=\"\"", index("q_d[1]"))), "q_d[1]");
    let tau_deps: Vec<String> =
        all.iter().map(|&r| (vars().iter().position(|v| v.vr == r).unwrap() + 1).to_string()).collect();
    assert!(
        xml.contains(&format!("<Unknown index=\"{}\" dependencies=\"{}\"", index("tau[1]"), tau_deps.join(" "))),
        "tau[1]"
    );
}

#[test]
fn method_enumeration_items_and_out_of_range_rejected() {
    let t = &ControllerFmu::info().enum_types[0];
    assert_eq!(t.name, "Method");
    let items: Vec<(&str, i32)> = t.items.iter().map(|it| (it.0, it.1)).collect();
    assert_eq!(items, vec![("afsmc", 1), ("afsmc_nofuzzy", 2), ("smc_exp", 3), ("tsmc_leso", 4)]);
    for bad in [0, 5, -1, i32::MAX] {
        let f = init_mode();
        assert_eq!(f.put_int("method", bad), fmi2Error);
        let msg = f.error();
        assert!(
            msg.contains("fmi2SetInteger") && msg.contains("method") && msg.contains("enumeration Method"),
            "{msg}"
        );
        assert_eq!(f.int("method"), 1, "rejected value must not be stored");
    }
    // Each value is accepted in initialization mode and selects its law (the closed-loop tests
    // run each one against the library); it cannot change after initialisation (fixed).
    for m in Method::ALL {
        let f = with_method(m.code());
        assert_eq!(f.int("method"), m.code());
        let ff = f.real7("F_fuzzy");
        assert_eq!(ff, Vec7::zeros());
        assert_eq!(f.put_int("method", 2), fmi2Error);
        assert!(f.error().contains("cannot be set in state StepComplete"), "{}", f.error());
    }
}

/// tau follows a change of the q input without a step, and equals the library's outputs for
/// the same inputs and state; the reference outputs at t are the trajectory at t.
#[test]
fn outputs_depend_on_inputs_at_the_same_instant() {
    let f = ready();
    let lib = Controller::paper(Method::Afsmc).unwrap();
    let w = params::paper_waypoints();
    let tau0 = f.real7("tau");
    let mut q = w[0];
    q[0] += 0.01;
    q[3] -= 0.02;
    let dq = Vec7::from([0.1, -0.2, 0.0, 0.05, 0.0, 0.3, -0.1]);
    f.set_inputs(&q, &dq);
    let tau1 = f.real7("tau");
    assert!((tau1 - tau0).amax() > 1.0, "tau did not follow q: {tau0} -> {tau1}");
    let o = lib.outputs(0.0, &q, &dq).unwrap();
    assert_eq!(bits(&[tau1]), bits(&[o.tau()]));
    assert_eq!(bits(&[f.real7("e")]), bits(&[o.e()]));
    assert_eq!(bits(&[f.real7("s")]), bits(&[o.s()]));
    assert_eq!(bits(&[f.real7("tau_unsat")]), bits(&[o.tau_unsat()]));
    assert_eq!(f.real7("e")[0], q[0] - w[0][0]);
    let cyl: [f64; NCYL] = core::array::from_fn(|k| f.real(&format!("cyl{}.F", k + 2)));
    assert_eq!(cyl, o.cylinder_force());
    // cyl.F is tau through the moment arm at the measured q.
    let arms = cylinders::states(&Model::paper(), &q, &dq);
    for k in 0..NCYL {
        assert!((cyl[k] * arms[k].arm - tau1[k + 1]).abs() < 1e-9 * tau1[k + 1].abs().max(1.0), "cyl{}", k + 2);
    }
    // Back to the reference: the first torque again, bit for bit.
    f.set_inputs(&w[0], &Vec7::zeros());
    assert_eq!(bits(&[f.real7("tau")]), bits(&[tau0]));

    // Reference outputs at t = k h (inputs held at the reference, 2.5 s: into segment 2).
    let traj = Trajectory::paper();
    let h = 1e-3;
    for k in 0..=2500usize {
        let t = k as f64 * h;
        let r = traj.sample(t);
        f.set_inputs(&r.q, &r.dq);
        if k % 250 == 0 {
            assert_eq!(bits(&[f.real7("q_d")]), bits(&[r.q]), "q_d at t = {t}");
            assert_eq!(bits(&[f.real7("dq_d")]), bits(&[r.dq]), "dq_d at t = {t}");
            assert_eq!(bits(&[f.real7("ddq_d")]), bits(&[r.ddq]), "ddq_d at t = {t}");
            assert_eq!(f.real7("e"), Vec7::zeros());
        }
        assert_eq!(f.step_from(t, h), fmi2OK);
    }
}

/// The waypoint and segment-time parameters are how a master applies a plan file: a shorter
/// plan (3 segments, other times) gives the library trajectory through the same points.
#[test]
fn waypoint_parameters_define_the_reference() {
    let w = params::paper_waypoints();
    let times = [1.5, 2.0, 2.5];
    let f = init_mode();
    assert_eq!(f.put_int("n_seg", 3), fmi2OK);
    for (s, t) in times.iter().enumerate() {
        f.put_ok(&format!("t_seg[{}]", s + 1), *t);
    }
    let mut w2 = w[2];
    w2[4] += 0.1;
    for (i, x) in w2.iter().enumerate() {
        f.put_ok(&format!("wp[3].q[{}]", i + 1), *x);
    }
    f.exit_init();
    let traj = Trajectory::through_waypoints(&[w[0], w[1], w2, w[3]], &times).unwrap();
    let h = 1e-3;
    for k in 0..=7000usize {
        let t = k as f64 * h;
        if k % 500 == 0 {
            let r = traj.sample(t);
            assert_eq!(bits(&[f.real7("q_d")]), bits(&[r.q]), "t = {t}");
            assert_eq!(bits(&[f.real7("dq_d")]), bits(&[r.dq]), "t = {t}");
        }
        assert_eq!(f.step_from(t, h), fmi2OK);
    }
    // Past the end (6 s) the last used waypoint is held.
    assert!((f.real7("q_d") - w[3]).amax() < 1e-12);
    assert_eq!(bits(&[f.real7("q_d")]), bits(&[traj.sample(7.0).q]));
    assert_eq!(f.real7("dq_d"), Vec7::zeros());
}

struct Loop {
    state: PlantState,
    cfg: ClosedLoopConfig,
}

impl Loop {
    fn new() -> Self {
        let cfg = ClosedLoopConfig::scenario(Scenario::Nominal, &Trajectory::paper()).unwrap();
        Loop { state: cfg.initial, cfg }
    }
    /// Steps k0..k1 of the loop; returns tau and F_obs bits at every step.
    fn run(&mut self, f: &Instance, k0: usize, k1: usize) -> Vec<[u64; N]> {
        let mut out = Vec::new();
        for k in k0..k1 {
            let t = k as f64 * self.cfg.h;
            f.set_inputs(&self.state.q, &self.state.dq);
            let tau = f.real7("tau");
            out.extend(bits(&[tau, f.real7("F_obs"), f.real7("F_fuzzy")]));
            let inp = PlantInputs { tau, ..Default::default() };
            plant::advance(&self.cfg.plant_model, &self.cfg.plant_cfg, &mut self.state, &inp, self.cfg.h).unwrap();
            assert_eq!(f.step_from(t, self.cfg.h), fmi2OK);
        }
        out
    }
}

/// Save, run, restore, run again: identical; also through serialize/deserialize into a
/// second instance.
#[test]
fn fmu_state_replays_bit_identically() {
    let f = ready();
    let mut lp = Loop::new();
    lp.run(&f, 0, 400);
    let saved_plant = lp.state;
    let s = f.get_fmu_state().unwrap();
    let first = lp.run(&f, 400, 700);
    // The fuzzy weights moved: the replay covers adapted internal state.
    assert!(first.iter().any(|b| b.iter().any(|x| f64::from_bits(*x) != 0.0)));
    assert_eq!(f.set_fmu_state(&s), fmi2OK);
    lp.state = saved_plant;
    let again = lp.run(&f, 400, 700);
    assert_eq!(first, again);

    // Serialize, deserialize into a fresh instance, replay there.
    let buf = f.serialize_fmu_state(&s).unwrap(); // size, then the bytes: both fmi2OK
    let g = ready();
    let s2 = g.deserialize_fmu_state(&buf).unwrap_or_else(|e| panic!("{e}: {:?}", g.messages()));
    assert_eq!(g.set_fmu_state(&s2), fmi2OK);
    lp.state = saved_plant;
    let third = lp.run(&g, 400, 700);
    assert_eq!(first, third);
}

#[test]
fn non_finite_input_is_rejected_and_nothing_is_lost() {
    let f = ready();
    let tau = f.real7("tau");
    for bad in [f64::NAN, f64::INFINITY] {
        let f = ready();
        assert_eq!(f.put("q[3]", bad), fmi2Error);
        assert!(f.error().contains("not finite"), "{}", f.error());
        assert_eq!(f.real("q[3]"), params::paper_waypoints()[0][2]);
        assert_eq!(bits(&[f.real7("tau")]), bits(&[tau]));
    }
}

#[test]
fn invalid_parameters_fail_initialisation_with_a_clear_message() {
    // lambda1 must exceed mu1 (Eq. 40): checked when the controller is built.
    let f = init_mode();
    f.put_ok("lambda1[3]", 1.1);
    assert_eq!(f.exit_initialization_mode(), fmi2Error);
    let msg = f.error();
    assert!(
        msg.contains("fmi2ExitInitializationMode")
            && msg.contains("controller parameters")
            && msg.contains("lambda1/mu1[3]"),
        "{msg}"
    );
    // Below a declared minimum: rejected by the machinery at the set.
    let f = init_mode();
    assert_eq!(f.put("gamma[1]", -0.1), fmi2Error);
    assert!(f.error().contains("outside"), "{}", f.error());
    // Fixed parameters cannot change after initialisation.
    let f = ready();
    assert_eq!(f.put("C[1]", 10.0), fmi2Error);
    assert!(f.error().contains("cannot be set"), "{}", f.error());
    assert_eq!(f.real("C[1]"), 20.0);
}

/// A controller error at run time (a cylinder at dead centre for the measured q) is fmi2Error
/// with the library's message; a state saved before resumes exactly.
#[test]
fn controller_error_is_reported_and_recoverable() {
    let model = Model::paper();
    // Find a q2 (joint 2) where the cylinder of joint 2 has a zero moment arm.
    let w = params::paper_waypoints()[0];
    let arm = |x: f64| {
        let mut q = w;
        q[1] = x;
        cylinders::states(&model, &q, &Vec7::zeros())[0].arm
    };
    let n = 3600;
    let grid: Vec<f64> =
        (0..=n).map(|k| -std::f64::consts::PI + 2.0 * std::f64::consts::PI * k as f64 / n as f64).collect();
    let k =
        (0..n).find(|&k| arm(grid[k]).signum() != arm(grid[k + 1]).signum()).expect("the arm changes sign somewhere");
    let (mut lo, mut hi) = (grid[k], grid[k + 1]);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if arm(mid).signum() == arm(lo).signum() {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let mut q = w;
    q[1] = lo;
    assert!(arm(lo).abs() < cylinders::DEAD_CENTRE_ARM);

    let f = ready();
    let tau0 = f.real7("tau");
    let s = f.get_fmu_state().unwrap();
    f.set_inputs(&q, &Vec7::zeros());
    assert_eq!(f.get_real(&[f.vr("tau[1]")], &mut [0.0]), fmi2Error);
    let msg = f.error();
    assert!(msg.contains("controller outputs at t = 0 s") && msg.contains("dead centre"), "{msg}");
    // Resume from the saved state: same outputs as before.
    assert_eq!(f.set_fmu_state(&s), fmi2OK);
    assert_eq!(bits(&[f.real7("tau")]), bits(&[tau0]));
    assert_eq!(f.step_from(0.0, 1e-3), fmi2OK);
    s.free();
}

/// The outputs are part of the FMU state: read back from the serialized state into another
/// instance they are what the first instance reports, bit for bit, on the kept list of all
/// outputs and value by value, before any new evaluation.
#[test]
fn serialized_state_restores_the_outputs() {
    let outputs: Vec<u32> = vars()
        .iter()
        .filter(|v| v.causality == Causality::Output && matches!(v.kind, Kind::Real { .. }))
        .map(|v| v.vr)
        .collect();
    let f = ready();
    let mut q = params::paper_waypoints()[0];
    q[1] += 0.03;
    f.set_inputs(&q, &Vec7::from([0.0, 0.0, 0.0, 0.0, 0.2, 0.0, 0.0]));
    assert_eq!(f.step_from(0.0, 1e-3), fmi2OK);
    let read = |f: &Instance| -> Vec<u64> {
        let mut out = vec![f64::NAN; outputs.len()];
        for _ in 0..2 {
            assert_eq!(f.get_real(&outputs, &mut out), fmi2OK, "{:?}", f.messages());
        }
        out.iter().map(|x| x.to_bits()).collect()
    };
    let want = read(&f);
    assert!(want.iter().any(|&b| f64::from_bits(b).abs() > 0.0));
    let state = f.get_fmu_state().unwrap();
    let bytes = f.serialize_fmu_state(&state).unwrap();
    let g = ready();
    let restored = g.deserialize_fmu_state(&bytes).unwrap();
    assert_eq!(g.set_fmu_state(&restored), fmi2OK);
    assert_eq!(read(&g), want);
    let one: Vec<u64> = outputs.iter().map(|&r| g.real_at(r).to_bits()).collect();
    assert_eq!(one, want);
}
