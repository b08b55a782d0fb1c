//! The plant through its exported C ABI against the library's own simulation and physics.
mod common;
use common::*;
use hydroarm_fmi_export::types::*;
use hydroarm_fmi_host::Instance;
use hydroarm_model::plant::{self, PlantConfig, PlantState};
use hydroarm_model::{cylinders, dynamics, friction, params, Model, Vec7, N};

/// Zero input for 0.3 s at 1 ms: the arm falls under gravity, q and dq equal the library's
/// `plant::advance` with the same steps bit for bit, and the energy never rises.
#[test]
fn free_fall_equals_the_library_and_loses_energy() {
    let f = ready();
    let mut r = Reference::new(PlantConfig::default());
    let q0 = r.state.q;
    let mut e_prev = f.real("energy");
    let e0 = e_prev;
    let mut rise_max = 0.0f64;
    for k in 0..300 {
        assert_eq!(f.step(1e-3), fmi2OK, "step {k}: {:?}", f.messages());
        r.step(1e-3);
        for i in 0..N {
            assert_eq!(f.real(&format!("q[{}]", i + 1)).to_bits(), r.state.q[i].to_bits(), "q[{}] at step {k}", i + 1);
            assert_eq!(
                f.real(&format!("dq[{}]", i + 1)).to_bits(),
                r.state.dq[i].to_bits(),
                "dq[{}] at step {k}",
                i + 1
            );
        }
        let e = f.real("energy");
        assert_eq!(e.to_bits(), plant::energy(&r.model, &r.cfg, &r.state).to_bits());
        rise_max = rise_max.max(e - e_prev);
        e_prev = e;
    }
    let fall = (f.q() - q0).amax();
    println!("max |q - q0| after 0.3 s: {fall:.4} rad; energy {e0:.6} -> {e_prev:.6} J; largest one-step rise {rise_max:e} J");
    assert!(fall > 0.05, "the arm must fall under gravity ({fall} rad)");
    assert!(e_prev < e0 - 1e-3, "friction must remove energy: {e0} -> {e_prev}");
    // One RKN4 step of 1 ms (no stop in 0.3 s) conserves energy to ~1e-8 J per step on this arm;
    // friction only removes.
    assert!(rise_max < 1e-7, "energy rose by {rise_max} J in one step");
}

/// Without friction and stops the energy is conserved to the integrator's accuracy, so the
/// decrease above is friction's.
#[test]
fn without_friction_energy_is_conserved() {
    let f = ready();
    f.put_bool("friction_on", false);
    f.put_bool("end_stops_on", false);
    let e0 = f.real("energy");
    for _ in 0..300 {
        assert_eq!(f.step(1e-3), fmi2OK);
    }
    let e = f.real("energy");
    println!("frictionless energy drift over 0.3 s: {:e} J (of {e0:.3} J)", e - e0);
    assert!((e - e0).abs() < 1e-6 * e0.abs().max(1.0), "{e0} -> {e}");
    assert_eq!(f.real7("tau_f"), Vec7::zeros());
}

/// Over 5 s with zero input every step is fmi2OK (a strict master, which stops at the first
/// status above fmi2OK, runs through), the boom (joints 2 and 3, which carry most of the arm)
/// falls onto its upper end stops and comes to rest there, and each entry into a stop is
/// logged once as an event (not once per step spent in it). The wrist (joints 4..7) is still
/// swinging at 5 s: the paper's friction (a2 = 0.2 N m, a3 = 0.02 N m s against D_66 = 26 kg
/// m^2) barely damps it; see `heavy_friction_brings_everything_to_rest`.
#[test]
fn five_seconds_boom_comes_to_rest_on_its_stops() {
    let f = ready();
    let e0 = f.real("energy");
    let mut steps_in_stop = 0;
    let mut entries = 0;
    let mut prev = [false; N];
    for k in 0..5000 {
        let s = f.step(1e-3);
        assert_eq!(s, fmi2OK, "step {k}: a strict master stops here: {:?}", f.messages().last());
        for (i, was) in prev.iter_mut().enumerate() {
            let a = f.boolean(&format!("stop_active[{}]", i + 1));
            steps_in_stop += a as usize;
            entries += (a && !*was) as usize;
            *was = a;
        }
    }
    let (q, dq) = (f.q(), f.dq());
    let lim = params::paper_limits();
    let w = f.stop_events();
    println!(
        "q(5 s) = {:?}\ndq(5 s) = {:?}\nenergy {e0:.3} -> {:.3} J\n{} entries logged, {entries} seen at communication points, {steps_in_stop} joint-steps in a stop",
        q.as_slice(),
        dq.as_slice(),
        f.real("energy"),
        w.len()
    );
    for i in [1, 2] {
        assert!(f.boolean(&format!("stop_active[{}]", i + 1)), "joint {} must rest on its stop", i + 1);
        let over = q[i] - lim.q_max[i];
        assert!(over > 0.0 && over < 1e-3, "joint {} is {over} rad into its upper stop", i + 1);
        assert!(dq[i].abs() < 1e-3, "joint {}: dq = {}", i + 1, dq[i]);
    }
    assert!(f.real("energy") < e0 - 100.0);
    // One event per entry: entries seen at communication points are a lower bound (a joint
    // may touch and leave within a step), the joint-steps spent in stops far more.
    assert!(w.len() >= entries && entries >= 2, "{w:?}");
    assert!(w.len() < steps_in_stop / 100, "{} entries logged for {steps_in_stop} joint-steps in a stop", w.len());
    assert!(f.warnings().is_empty(), "{:?}", f.warnings());
    assert!(f.messages().iter().all(|m| m.status == fmi2OK));
}

/// With `stop_warning` the step in which a joint enters a stop returns fmi2Warning, its entry
/// logged as logStatusWarning; the other steps stay fmi2OK, and the state is that of the
/// default run (the parameter changes the status, not the physics).
#[test]
fn stop_warning_makes_the_entry_step_a_warning() {
    let (f, g) = (init_mode(), ready());
    f.put_bool("stop_warning", true);
    f.exit_init();
    let mut warned = 0;
    for k in 0..1000 {
        match f.step(1e-3) {
            s if s == fmi2Warning => warned += 1,
            s => assert_eq!(s, fmi2OK, "step {k}"),
        }
        assert_eq!(g.step(1e-3), fmi2OK);
    }
    let w = f.warnings();
    println!("{warned} steps of 1000 returned fmi2Warning, {} warnings: {w:?}", w.len());
    assert!(warned >= 1 && warned <= w.len() && w.iter().all(|m| m.contains("end stop")), "{w:?}");
    assert!(f.stop_events().is_empty());
    assert_eq!(g.stop_events().len(), w.len());
    assert_eq!((f.q(), f.dq()), (g.q(), g.dq()));
}

/// With heavy viscous friction (friction.a3 = 200 N m s/rad) the whole arm comes to rest
/// within 20 s: the boom on its upper stops, the wrist hanging where its gravity torque vanishes.
#[test]
fn heavy_friction_brings_everything_to_rest() {
    let f = init_mode();
    for i in 1..=N {
        f.put_ok(&format!("friction.a3[{i}]"), 200.0);
    }
    f.exit_init();
    for k in 0..20000 {
        let s = f.step(1e-3);
        assert!(s == fmi2OK || s == fmi2Warning, "step {k}: {s}");
    }
    let (q, dq, ddq) = (f.q(), f.dq(), f.real7("ddq"));
    println!("q(20 s) = {:?}\n|dq| = {:e}, |ddq| = {:e}", q.as_slice(), dq.amax(), ddq.amax());
    assert!(dq.amax() < 1e-3 && ddq.amax() < 1e-2, "not at rest: {dq:?}");
    assert!(f.boolean("stop_active[2]") && f.boolean("stop_active[3]"));
    let g = dynamics::gravity(&Model::paper(), &q);
    for i in 3..N {
        assert!(!f.boolean(&format!("stop_active[{}]", i + 1)));
        assert!(g[i].abs() < 1.0, "joint {}: gravity torque {} N m at rest", i + 1, g[i]);
    }
}

/// G(q0) as constant input with friction off: the arm stays at q0.
#[test]
fn gravity_torque_holds_the_arm() {
    let f = init_mode();
    f.put_bool("friction_on", false);
    let model = Model::paper();
    let q0 = params::paper_waypoints()[0];
    f.put7("tau", &dynamics::gravity(&model, &q0));
    f.exit_init();
    for _ in 0..1000 {
        assert_eq!(f.step(1e-3), fmi2OK);
    }
    let drift = (f.q() - q0).amax();
    println!("drift over 1 s: {drift:e} rad, |dq| {:e} rad/s", f.dq().amax());
    assert!(drift < 1e-9, "drift {drift} rad");
}

/// Run T_RUN of the free fall at communication step `h` and return (q, dq).
/// 0.6 s: joint 2 meets its stop at 0.45 s, so the runs include a (non-smooth) stop contact.
const T_RUN: f64 = 0.6;

/// With `h_max` set (h_contact at its default) or the defaults for `None`.
fn run_at(h: f64, h_max: Option<f64>) -> (Vec7, Vec7) {
    let f = init_mode();
    if let Some(x) = h_max {
        f.put_ok("h_max", x);
    }
    f.exit_init();
    let n = (T_RUN / h).round() as usize;
    for _ in 0..n {
        let s = f.step(h);
        assert!(s == fmi2OK || s == fmi2Warning, "{s}");
    }
    assert!((f.time() - T_RUN).abs() < 1e-12);
    (f.q(), f.dq())
}

/// 1, 5 and 20 ms communication steps agree to the integrator's accuracy (h_max fixed), over
/// a run that includes a stop contact. With the defaults (slots of h_max = 1 ms, a divisor
/// of all three, each one RKN4 step or two of h_contact = 0.5 ms in contact, decided per slot)
/// and with h_max = 0.5 ms (= h_contact: plain 0.5 ms steps) every run takes the same RKN4
/// steps: identical results, equal to the library's. With h_max = 0.3 ms the sub-steps differ
/// (0.25, 0.294, 0.2985 ms): each run equals the library's own fixed-step run at its sub-step,
/// and the runs differ from each other only as much as those library runs differ from a fine
/// (0.01 ms) one, i.e. by RKN4's error at that step.
#[test]
fn communication_step_size_does_not_matter() {
    let hs = [1e-3, 5e-3, 20e-3];
    for h_max in [None, Some(5e-4)] {
        let runs: Vec<_> = hs.iter().map(|&h| run_at(h, h_max)).collect();
        for (k, (q, dq)) in runs.iter().enumerate().skip(1) {
            let d = (q - runs[0].0).amax().max((dq - runs[0].1).amax());
            println!("h_max {h_max:?}: {} ms vs 1 ms: {d:e}", hs[k] * 1e3);
            assert!(d == 0.0, "{d}");
        }
        let mut r = Reference::new(PlantConfig {
            h_max: h_max.unwrap_or(PlantConfig::default().h_max),
            ..PlantConfig::default()
        });
        r.step(T_RUN);
        assert_eq!((r.state.q, r.state.dq), runs[2], "h_max {h_max:?}: library, one call of 0.6 s");
    }
    let h_max = 3e-4;
    let lib = |h_max: f64| {
        let mut r = Reference::new(PlantConfig { h_max, ..PlantConfig::default() });
        r.step(T_RUN);
        r.state
    };
    let dist = |a: &(Vec7, Vec7), b: &PlantState| (a.0 - b.q).amax().max((a.1 - b.dq).amax());
    let fine = lib(1e-5);
    let mut err = 0.0f64;
    let runs: Vec<_> = hs.iter().map(|&h| run_at(h, Some(h_max))).collect();
    for (k, run) in runs.iter().enumerate() {
        let dt = hs[k] / hydroarm_model::integrator::substeps(hs[k], h_max) as f64;
        let same = lib(dt);
        let e = dist(&(same.q, same.dq), &fine);
        err = err.max(e);
        println!(
            "h_max 0.3 ms, {} ms steps (sub-step {:.4} ms): vs library at that sub-step {:e}, vs fine {:e}; library's own error {e:e}",
            hs[k] * 1e3,
            dt * 1e3,
            dist(run, &same),
            dist(run, &fine)
        );
        assert!(dist(run, &same) < 1e-9);
    }
    for a in 0..3 {
        for b in a + 1..3 {
            let d = (runs[a].0 - runs[b].0).amax().max((runs[a].1 - runs[b].1).amax());
            assert!(d <= 2.0 * err, "{} vs {} ms: {d} > 2 x {err}", hs[a] * 1e3, hs[b] * 1e3);
        }
    }
    assert!(err < 5e-3, "RKN4 error at 0.3 ms: {err}");
}

/// A torque applied as cyl3.F = T / arm3 gives the same ddq as T on tau[3].
#[test]
fn cylinder_force_equals_joint_torque() {
    let t3 = 1500.0;
    let a = ready();
    let arm = a.real("cyl3.arm");
    let model = Model::paper();
    let q0 = params::paper_waypoints()[0];
    assert_eq!(arm, cylinders::state(&model, 1, &q0, &Vec7::zeros()).arm);
    assert!(arm > 0.3 && arm < 0.5, "arm {arm}");
    a.put_ok("tau[3]", t3);
    let b = ready();
    b.put_ok("cyl3.F", t3 / arm);
    let (da, db) = (a.real7("ddq"), b.real7("ddq"));
    let free = ready().real7("ddq");
    println!("ddq via tau[3]: {:?}\nddq via cyl3.F: {:?}", da.as_slice(), db.as_slice());
    assert!((da - free).amax() > 0.1, "the torque must change ddq");
    assert!((da - db).amax() < 1e-12 * da.amax(), "{}", (da - db).amax());
}

/// ddq read right after initialisation equals forward dynamics at (q0, dq0) of the net torque,
/// with payload and mass scale applied.
#[test]
fn ddq_after_initialisation_is_forward_dynamics() {
    let f = init_mode();
    let q0 = params::paper_waypoints()[2];
    let dq0 = Vec7::from([0.3, -0.2, 0.1, 0.4, -0.5, 0.2, 1.0]);
    let tau = Vec7::from([100.0, -200.0, 300.0, 50.0, -20.0, 5.0, 1.0]);
    let tau_ext = Vec7::from([-10.0, 20.0, 0.0, 5.0, 1.0, -1.0, 0.5]);
    let force = [2000.0, -3000.0, 1000.0, 500.0, -100.0];
    f.put7("q0", &q0);
    f.put7("dq0", &dq0);
    f.put7("tau", &tau);
    f.put7("tau_ext", &tau_ext);
    for (k, x) in force.iter().enumerate() {
        f.put_ok(&format!("cyl{}.F", k + 2), *x);
    }
    f.put_ok("payload_mass", 25.0);
    f.put_ok("mass_scale", 1.1);
    f.exit_init();
    let model = Model::paper().with_uncertainty(25.0, 1.1).unwrap();
    let fr = friction::friction_torque(&model.friction, &dq0);
    let net = tau + tau_ext + cylinders::torques_from_forces(&model, &q0, &force) - fr;
    let expect = dynamics::forward_dynamics(&model, &q0, &dq0, &net).unwrap();
    let got = f.real7("ddq");
    println!("ddq {:?}\nexpected {:?}", got.as_slice(), expect.as_slice());
    assert!((got - expect).amax() <= 1e-12 * expect.amax(), "{}", (got - expect).amax());
    assert_eq!(f.real7("tau_f"), fr);
    assert_eq!(f.q(), q0);
    assert_eq!(f.dq(), dq0);
    // The other outputs come from the library too.
    let cyl = cylinders::states(&model, &q0, &dq0);
    for (k, c) in cyl.iter().enumerate() {
        assert_eq!(f.real(&format!("cyl{}.L", k + 2)), c.length);
        assert_eq!(f.real(&format!("cyl{}.v", k + 2)), c.velocity);
        assert_eq!(f.real(&format!("cyl{}.arm", k + 2)), c.arm);
    }
    let pose = hydroarm_model::kinematics::tool_pose(&model, &q0);
    let rpy = hydroarm_model::kinematics::rpy(&pose);
    assert_eq!(
        [f.real("ee.x"), f.real("ee.y"), f.real("ee.z")],
        [pose.translation.x, pose.translation.y, pose.translation.z]
    );
    assert_eq!([f.real("ee.roll"), f.real("ee.pitch"), f.real("ee.yaw")], rpy);
    let qn = ["ee.qw", "ee.qx", "ee.qy", "ee.qz"].map(|n| f.real(n).powi(2)).iter().sum::<f64>();
    assert!((qn - 1.0).abs() < 1e-12);
    let e = plant::energy(&model, &PlantConfig::default(), &PlantState { q: q0, dq: dq0 });
    assert_eq!(f.real("energy"), e);
}

/// Waypoint 1: the tool origin of the paper's Table 3 (SPEC.md: 3942.11, 131.95, 211.28 mm).
#[test]
fn tool_pose_at_waypoint_1() {
    let f = ready();
    let p = [f.real("ee.x"), f.real("ee.y"), f.real("ee.z")];
    let paper = params::PAPER_WAYPOINT1_TOOL_MM;
    for k in 0..3 {
        assert!((p[k] * 1e3 - paper[k]).abs() < 0.2, "{p:?} vs {paper:?} mm");
    }
}

/// A tunable parameter changed between steps takes effect at the next step, as in the library.
#[test]
fn tunable_payload_and_gravity_take_effect() {
    let f = ready();
    assert_eq!(f.step(1e-3), fmi2OK);
    f.put_ok("payload_mass", 40.0);
    f.put_ok("g", 9.81);
    let mut model = Model::paper().with_uncertainty(40.0, 1.0).unwrap();
    model.gravity = 9.81;
    let cfg = PlantConfig::default();
    let mut r = Reference::new(cfg);
    r.step(1e-3);
    let expect = plant::acceleration(&model, &cfg, &r.state, &r.inputs).unwrap();
    assert_eq!(f.real7("ddq"), expect);
    assert_eq!(f.step(1e-3), fmi2OK);
    plant::advance(&model, &cfg, &mut r.state, &r.inputs, 1e-3).unwrap();
    assert_eq!(f.q(), r.state.q);
}

/// A NaN input is rejected (fmi2Error, logged) and the state is kept; a huge torque that makes
/// the state non-finite is fmi2Error with a message, the last valid state kept, never NaN outputs.
#[test]
fn non_finite_input_or_state_is_an_error_and_the_state_is_kept() {
    let f = ready();
    assert_eq!(f.step(1e-3), fmi2OK);
    let (q, dq) = (f.q(), f.dq());
    assert_eq!(f.put("tau[1]", f64::NAN), fmi2Error);
    assert!(f.error().contains("not finite"), "{}", f.error());
    assert_eq!(f.q(), q);
    assert_eq!(f.dq(), dq);
    assert_eq!(f.real("tau[1]"), 0.0);

    let g = ready();
    assert_eq!(g.step(1e-3), fmi2OK);
    let (q, dq) = (g.q(), g.dq());
    let s = g.get_fmu_state().unwrap();
    g.put_ok("tau[7]", 1e300);
    assert_eq!(g.step(1e-3), fmi2Error);
    let e = g.error();
    println!("{e}");
    assert!(e.contains("non-finite") && e.contains("kept"), "{e}");
    assert_eq!(g.q(), q);
    assert_eq!(g.dq(), dq);
    assert!((g.real("time") - 1e-3).abs() < 1e-15);
    // Roll back and continue.
    assert_eq!(g.set_fmu_state(&s), fmi2OK);
    assert_eq!(g.step(1e-3), fmi2OK);
    assert_eq!(s.free(), fmi2OK);
}

/// Get/serialize the FMU state, step on, restore (in this and in a fresh instance), replay:
/// bit-identical outputs, also after a parameter changed in between.
#[test]
fn fmu_state_replays_bit_identically() {
    let f = ready();
    f.put_ok("tau[2]", 500.0);
    for _ in 0..50 {
        assert_eq!(f.step(2e-3), fmi2OK);
    }
    let s = f.get_fmu_state().unwrap();
    let bytes = f.serialize_fmu_state(&s).unwrap(); // size, then the bytes: both fmi2OK
    let t_save = f.time();
    let run = |f: &Instance| -> Vec<u64> {
        let mut out = Vec::new();
        for _ in 0..50 {
            assert_eq!(f.step(2e-3), fmi2OK);
            out.extend(f.q().iter().chain(f.real7("ddq").iter()).map(|x| x.to_bits()));
        }
        out
    };
    let first = run(&f);
    f.put_ok("payload_mass", 30.0); // changed after the save: the restore must undo it
    assert_eq!(f.set_fmu_state(&s), fmi2OK);
    assert_eq!(f.real("payload_mass"), 0.0);
    f.set_time(t_save);
    assert_eq!(run(&f), first);
    let g = ready();
    let s2 = g.deserialize_fmu_state(&bytes).unwrap();
    assert_eq!(g.set_fmu_state(&s2), fmi2OK);
    g.set_time(t_save);
    assert_eq!(g.real("tau[2]"), 500.0);
    assert_eq!(run(&g), first);
}

/// Stop parameters: with the stops off a joint passes its range silently; q0 beyond a stop is
/// reported at initialisation.
#[test]
fn end_stop_switch_and_initial_contact() {
    let f = init_mode();
    f.put_bool("end_stops_on", false);
    f.exit_init();
    for _ in 0..2000 {
        assert_eq!(f.step(1e-3), fmi2OK);
    }
    let lim = params::paper_limits();
    let q = f.q();
    assert!((0..N).any(|i| q[i] > lim.q_max[i] || q[i] < lim.q_min[i]), "the arm must leave its range: {q:?}");
    assert!(f.warnings().is_empty() && f.stop_events().is_empty());

    let g = init_mode();
    g.put_ok("q0[3]", lim.q_max[2] + 0.01);
    g.exit_init();
    let w = g.stop_events();
    assert_eq!(w.len(), 1, "{w:?}");
    assert!(w[0].contains("joint 3 hit its upper end stop"), "{w:?}");
    assert!(g.boolean("stop_active[3]"));
    // Bad stop range: an error naming the parameters.
    let h = init_mode();
    h.put_ok("stop.q_min[2]", 0.0);
    h.put_ok("stop.q_max[2]", -0.5);
    assert_eq!(h.exit_initialization_mode(), fmi2Error);
    assert!(h.error().contains("stop.q_min[2]"), "{}", h.error());
}

/// Tunable parameters set between steps take effect at the next step, also those behind the
/// FMU's kept `plant::Plant` (the links' rigid inertias from mass scale and payload, the
/// validated h_max): the FMU equals the library with the changed model and config, bit for bit.
#[test]
fn parameters_set_mid_run_take_effect_at_the_next_step() {
    let f = ready();
    let tau = Vec7::from([300.0, -2000.0, 1500.0, 200.0, -30.0, 4.0, 0.5]);
    f.put7("tau", &tau);
    let mut r = Reference::new(PlantConfig::default());
    r.inputs.tau = tau;
    let run = |f: &Instance, r: &mut Reference| {
        for _ in 0..40 {
            // (joint 3 reaches its upper stop: fmi2Warning)
            let s = f.step(1e-3);
            assert!(s == fmi2OK || s == fmi2Warning, "{:?}", f.error());
            r.step(1e-3);
        }
        assert_eq!((f.q(), f.dq()), (r.state.q, r.state.dq));
    };
    run(&f, &mut r);
    f.put_ok("mass_scale", 1.1);
    f.put_ok("payload_mass", 12.0);
    r.model = Model::paper().with_uncertainty(12.0, 1.1).unwrap();
    run(&f, &mut r);
    f.put_ok("h_max", 2.5e-4);
    r.cfg.h_max = 2.5e-4;
    run(&f, &mut r);
    // And back: nothing of the earlier model is kept.
    f.put_ok("mass_scale", 1.0);
    f.put_ok("payload_mass", 0.0);
    r.model = Model::paper();
    run(&f, &mut r);
}
