//! The controller's co-simulation contract: pure outputs, held-input advance, state vector,
//! saturation, typed errors.

use hydroarm_control::closed_loop::{run_paper, Scenario};
use hydroarm_control::{Controller, ControllerParams, Method, STATE_LEN};
use hydroarm_model::trajectory::Trajectory;
use hydroarm_model::{cylinders, Model, Vec7};

fn off_reference(t: f64, c: &Controller) -> (Vec7, Vec7) {
    let r = c.trajectory().sample(t);
    (
        r.q + Vec7::from([1e-3, -2e-3, 3e-3, -1e-3, 2e-3, -3e-3, 1e-3]),
        r.dq + Vec7::repeat(0.01),
    )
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
            assert_eq!(
                bits(c.state_vector()),
                bits(fresh.state_vector()),
                "{m}, step {k}, h = {h}"
            );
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
        assert!(
            (back[i] - out.tau()[i]).abs() < 1e-9 * (1.0 + out.tau()[i].abs()),
            "joint {}",
            i + 1
        );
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
        assert!(
            (z[i] - expect).abs() < 1e-9 * (1.0 + expect.abs()),
            "joint {}: {} vs {}",
            i + 1,
            z[i],
            expect
        );
    }
}

/// `advance_from` takes a kept evaluation exactly where it is of the current state and the
/// same (t, q, dq), giving `advance`'s state bit for bit; an evaluation of other inputs, of an
/// earlier state or a failed one is not taken.
#[test]
fn advance_from_takes_only_an_evaluation_of_the_same_state_and_inputs() {
    use hydroarm_control::Evaluation;
    for m in Method::ALL {
        let c0 = Controller::paper(m).unwrap();
        let (q, dq) = off_reference(0.5, &c0);
        let (t, h) = (0.5, 1e-3);
        let after = |mut c: Controller, kept: &Evaluation| {
            c.advance_from(kept, t, h, &q, &dq).unwrap();
            c.state_vector()
        };
        let mut want = c0.clone();
        want.advance(t, h, &q, &dq).unwrap();
        let want = want.state_vector();
        let mut ev = Evaluation::default();
        c0.evaluate_into(t, &q, &dq, &mut ev).unwrap();
        assert_eq!(ev.outputs(), &c0.outputs(t, &q, &dq).unwrap(), "{m}");
        assert_eq!(after(c0.clone(), &ev), want, "{m}: the kept evaluation");
        // Evaluations that would change the step if they were taken.
        let mut other = Evaluation::default();
        c0.evaluate_into(t, &(q * 1.01), &dq, &mut other).unwrap();
        assert_eq!(after(c0.clone(), &other), want, "{m}: other inputs");
        c0.evaluate_into(t + 0.1, &q, &dq, &mut other).unwrap();
        assert_eq!(after(c0.clone(), &other), want, "{m}: another time");
        let mut moved = c0.clone();
        moved.advance(t - h, h, &q, &dq).unwrap();
        let mut earlier = Evaluation::default();
        c0.evaluate_into(t, &q, &dq, &mut earlier).unwrap();
        let mut want_moved = moved.clone();
        want_moved.advance(t, h, &q, &dq).unwrap();
        moved.advance_from(&earlier, t, h, &q, &dq).unwrap();
        assert_eq!(moved.state_vector(), want_moved.state_vector(), "{m}: an earlier state");
        // An evaluation that fails late (the torque is not finite) keeps the last outputs and
        // is not stepped from: the step evaluates afresh and fails too.
        let mut failed = ev;
        let wild = Vec7::repeat(f64::MAX);
        let r = c0.evaluate_into(t, &q, &wild, &mut failed);
        assert!(r.is_err(), "{m}: {:?}", failed.outputs().tau_unsat());
        assert_eq!(
            failed.outputs(),
            ev.outputs(),
            "{m}: a failed evaluation keeps the outputs"
        );
        assert!(c0.clone().advance_from(&failed, t, h, &q, &wild).is_err(), "{m}");
    }
}
