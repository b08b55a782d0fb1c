//! The controller's co-simulation contract: pure outputs, held-input advance, state vector,
//! saturation, typed errors.

use hydroarm_control::closed_loop::{run_paper, Scenario};
use hydroarm_control::{Controller, ControllerParams, Method, STATE_LEN};
use hydroarm_model::trajectory::Trajectory;
use hydroarm_model::{cylinders, Model, Vec7};

fn off_reference(t: f64, c: &Controller) -> (Vec7, Vec7) {
    let r = c.trajectory().sample(t);
    (r.q + Vec7::from([1e-3, -2e-3, 3e-3, -1e-3, 2e-3, -3e-3, 1e-3]), r.dq + Vec7::repeat(0.01))
}

#[test]
fn outputs_are_pure_and_advance_changes_state() {
    for m in Method::ALL {
        let mut c = Controller::paper(m).unwrap();
        let (q, dq) = off_reference(0.5, &c);
        let a = c.outputs(0.5, &q, &dq).unwrap();
        let b = c.outputs(0.5, &q, &dq).unwrap();
        assert_eq!(a, b, "{m}");
        let s0 = c.state_vector();
        c.advance(0.5, 1e-3, &q, &dq).unwrap();
        assert_ne!(c.state_vector(), s0, "{m}: advance must move the internal state");
        // Outputs at t+h differ only through state and time, and stay deterministic.
        let x = c.outputs(0.501, &q, &dq).unwrap();
        assert_eq!(x, c.outputs(0.501, &q, &dq).unwrap());
    }
}

#[test]
fn state_vector_round_trip_reproduces_the_run() {
    let mut c = Controller::paper(Method::Afsmc).unwrap();
    let (q, dq) = off_reference(1.0, &c);
    for k in 0..50 {
        c.advance(1.0 + k as f64 * 1e-3, 1e-3, &q, &dq).unwrap();
    }
    let saved = c.state_vector();
    assert_eq!(saved.len(), STATE_LEN);
    let mut d = c.clone();
    for k in 0..20 {
        c.advance(1.05 + k as f64 * 1e-3, 1e-3, &q, &dq).unwrap();
    }
    let after = c.outputs(1.07, &q, &dq).unwrap();
    d.reset();
    assert_ne!(d.state_vector(), saved);
    d.set_state_vector(&saved).unwrap();
    assert_eq!(d.state_vector(), saved);
    for k in 0..20 {
        d.advance(1.05 + k as f64 * 1e-3, 1e-3, &q, &dq).unwrap();
    }
    assert_eq!(d.outputs(1.07, &q, &dq).unwrap(), after);
    // Bad state vectors are rejected and leave the state alone.
    let before = d.state_vector();
    assert!(d.set_state_vector(&saved[1..]).is_err());
    let mut bad = saved.clone();
    bad[3] = f64::NAN;
    assert!(d.set_state_vector(&bad).is_err());
    assert_eq!(d.state_vector(), before);
}

/// The controller keeps per-step-size values across steps (the observer's filter gain): a
/// run with changing h gives, step by step and bit for bit, what a fresh controller restored
/// from the state vector gives.
#[test]
fn changing_step_size_matches_a_fresh_controller_each_step() {
    for m in Method::ALL {
        let mut c = Controller::paper(m).unwrap();
        let mut t = 0.8;
        for (k, h) in [1e-3, 2e-3, 2e-3, 5e-4, 1e-3, 1e-3].into_iter().enumerate() {
            let (q, dq) = off_reference(t, &c);
            let mut fresh = Controller::paper(m).unwrap();
            fresh.set_state_vector(&c.state_vector()).unwrap();
            c.advance(t, h, &q, &dq).unwrap();
            fresh.advance(t, h, &q, &dq).unwrap();
            let bits = |v: Vec<f64>| v.into_iter().map(f64::to_bits).collect::<Vec<_>>();
            assert_eq!(bits(c.state_vector()), bits(fresh.state_vector()), "{m}, step {k}, h = {h}");
            t += h;
        }
    }
}

#[test]
fn reset_restores_the_initial_state() {
    let mut c = Controller::paper(Method::TsmcLeso).unwrap();
    let s0 = c.state_vector();
    let (q, dq) = off_reference(0.2, &c);
    c.advance(0.2, 1e-3, &q, &dq).unwrap();
    c.reset();
    assert_eq!(c.state_vector(), s0);
}

#[test]
fn non_finite_inputs_are_errors_not_nan() {
    let mut c = Controller::paper(Method::Afsmc).unwrap();
    let (q, dq) = off_reference(0.3, &c);
    let s0 = c.state_vector();
    let mut qn = q;
    qn[2] = f64::NAN;
    let mut dqi = dq;
    dqi[6] = f64::INFINITY;
    assert!(c.outputs(0.3, &qn, &dq).is_err());
    assert!(c.outputs(0.3, &q, &dqi).is_err());
    assert!(c.outputs(f64::NAN, &q, &dq).is_err());
    assert!(c.advance(0.3, 1e-3, &qn, &dq).is_err());
    assert!(c.advance(0.3, 0.0, &q, &dq).is_err());
    assert!(c.advance(0.3, f64::NAN, &q, &dq).is_err());
    assert_eq!(c.state_vector(), s0);
}

#[test]
fn torque_is_saturated_and_cylinder_forces_match_it() {
    let mut p = ControllerParams::paper(Method::Afsmc).unwrap();
    p.tau_max = Vec7::repeat(10.0);
    let c = Controller::new(Model::paper(), p, Trajectory::paper()).unwrap();
    let r = c.trajectory().sample(2.0);
    // Far from the reference: every joint demands more than 10 N m.
    let q = r.q + Vec7::repeat(0.2);
    let out = c.outputs(2.0, &q, &r.dq).unwrap();
    for i in 0..7 {
        assert!(out.tau()[i].abs() <= 10.0);
        if out.tau_unsat()[i].abs() > 10.0 {
            assert_eq!(out.tau()[i].abs(), 10.0);
        }
    }
    assert!(out.tau_unsat().abs().max() > 10.0);
    // Cylinder forces reproduce the (saturated) torques of joints 2..6 through the moment arms.
    let back = cylinders::torques_from_forces(c.model(), &q, &out.cylinder_force());
    for i in 1..6 {
        assert!((back[i] - out.tau()[i]).abs() < 1e-9 * (1.0 + out.tau()[i].abs()), "joint {}", i + 1);
    }
}

#[test]
fn invalid_parameters_are_rejected() {
    let good = ControllerParams::paper(Method::Afsmc).unwrap();
    let mut p = good.clone();
    p.lambda2[3] = 1.2; // must be < mu2 < 1
    assert!(Controller::new(Model::paper(), p, Trajectory::paper()).is_err());
    let mut p = good.clone();
    p.gamma[0] = 0.0;
    assert!(Controller::new(Model::paper(), p, Trajectory::paper()).is_err());
    let mut p = good.clone();
    p.c[6] = f64::NAN;
    assert!(Controller::new(Model::paper(), p, Trajectory::paper()).is_err());
    let mut p = good;
    p.leso_substeps = 0;
    assert!(Controller::new(Model::paper(), p, Trajectory::paper()).is_err());
}

/// The closed loop is deterministic: two runs agree bit for bit.
#[test]
fn closed_loop_is_deterministic() {
    let a = run_paper(Method::SmcExp, Scenario::Nominal).unwrap();
    let b = run_paper(Method::SmcExp, Scenario::Nominal).unwrap();
    assert_eq!(a.t.len(), 13871);
    assert_eq!(a.tau, b.tau);
    assert_eq!(a.q, b.q);
    assert_eq!(a.metrics, b.metrics);
}

/// The observer integrates the nominal acceleration of the *saturated* torque:
/// z(t+h) = z + h (u - (D^-1 (tau_sat - H dq - G) - ddq_r)), u = -eps sat(sigma/layer).
#[test]
fn observer_sees_the_saturated_torque() {
    use hydroarm_model::dynamics;
    let mut p = ControllerParams::paper(Method::AfsmcNoFuzzy).unwrap();
    p.tau_max = Vec7::repeat(20.0);
    let mut c = Controller::new(Model::paper(), p.clone(), Trajectory::paper()).unwrap();
    let (q, dq) = off_reference(1.0, &c);
    let out = c.outputs(1.0, &q, &dq).unwrap();
    assert!(out.tau_unsat().abs().max() > 20.0, "test needs saturation");
    let m = Model::paper();
    let d = dynamics::mass_matrix(&m, &q);
    let rhs = out.tau() - dynamics::coriolis_matrix(&m, &q, &dq) * dq - dynamics::gravity(&m, &q);
    let a_nom = d.cholesky().unwrap().solve(&rhs);
    let de = dq - out.dq_d();
    let ddq_r = out.ddq_d() - p.c.component_mul(&de);
    let h = 1e-3;
    c.advance(1.0, h, &q, &dq).unwrap();
    let z = &c.state_vector()[0..7];
    for i in 0..7 {
        let u = -p.eps[i] * (out.s()[i] / p.eps_layer[i]).clamp(-1.0, 1.0);
        let expect = h * (u - (a_nom[i] - ddq_r[i]));
        assert!((z[i] - expect).abs() < 1e-9 * (1.0 + expect.abs()), "joint {}: {} vs {}", i + 1, z[i], expect);
    }
}

/// `Sampled` steps from its kept evaluation exactly where it is of the current state and the
/// same (t, q, dq), giving `Controller::advance`'s state bit for bit; after an evaluation at
/// other inputs or time, after a step (a state change) or a failed evaluation it evaluates
/// afresh, with the same result as a controller that kept nothing.
#[test]
fn sampled_steps_from_its_evaluation_only_where_it_is_current() {
    use hydroarm_control::Sampled;
    for m in Method::ALL {
        let c0 = Controller::paper(m).unwrap();
        let (q, dq) = off_reference(0.5, &c0);
        let (t, h) = (0.5, 1e-3);
        let fresh = |c: &Controller, t: f64, q: &Vec7, dq: &Vec7| {
            let mut c = c.clone();
            c.advance(t, h, q, dq).unwrap();
            c.state_vector()
        };
        let want = fresh(&c0, t, &q, &dq);
        let mut s = Sampled::new(c0.clone());
        assert_eq!(s.evaluate(t, &q, &dq).unwrap(), &c0.outputs(t, &q, &dq).unwrap(), "{m}");
        s.clone().advance(t, h, &q, &dq).unwrap();
        let mut kept = s.clone();
        kept.advance(t, h, &q, &dq).unwrap();
        assert_eq!(kept.state_vector(), want, "{m}: the kept evaluation");
        // Evaluations that would change the step if they were taken.
        for (t1, q1) in [(t, q * 1.01), (t + 0.1, q)] {
            let mut other = s.clone();
            other.evaluate(t1, &q1, &dq).unwrap();
            other.advance(t, h, &q, &dq).unwrap();
            assert_eq!(other.state_vector(), want, "{m}: an evaluation at other inputs");
        }
        // After a step the state has changed: the evaluation before it is not taken again.
        let mut twice = s.clone();
        twice.advance(t, h, &q, &dq).unwrap();
        let after_one = twice.controller().clone();
        twice.advance(t, h, &q, &dq).unwrap();
        assert_eq!(twice.state_vector(), fresh(&after_one, t, &q, &dq), "{m}: an earlier state");
        // A state restored from a vector: not stepped from the evaluation of the state before.
        let mut restored = s.clone();
        let moved = Controller::paper(m).unwrap();
        let mut moved_state = moved.clone();
        moved_state.advance(t - h, h, &q, &dq).unwrap();
        restored.set_state_vector(&moved_state.state_vector()).unwrap();
        restored.advance(t, h, &q, &dq).unwrap();
        assert_eq!(restored.state_vector(), fresh(&moved_state, t, &q, &dq), "{m}: a restored state");
        // An evaluation that fails late (the torque is not finite) keeps the last outputs and
        // is not stepped from: the step evaluates afresh and fails too.
        let mut failed = s.clone();
        let wild = Vec7::repeat(f64::MAX);
        assert!(failed.evaluate(t, &q, &wild).is_err(), "{m}");
        assert_eq!(failed.outputs(), s.outputs(), "{m}: a failed evaluation keeps the outputs");
        assert!(failed.advance(t, h, &q, &wild).is_err(), "{m}");
    }
}
