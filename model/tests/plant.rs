//! The plant ODE and its RK4 advance: energy conservation and dissipation, gravity hold,
//! end stops, input paths, error handling.

use hydroarm_model::dynamics;
use hydroarm_model::integrator::rk4_step;
use hydroarm_model::params::paper_waypoints;
use hydroarm_model::plant::{self, PlantConfig, PlantInputs, PlantState};
use hydroarm_model::{cylinders, Model, ModelError, Vec7, N};

fn free_config(friction_on: bool, end_stops_on: bool) -> PlantConfig {
    PlantConfig {
        friction_on,
        end_stops_on,
        ..PlantConfig::default()
    }
}

fn q0() -> Vec7 {
    paper_waypoints()[0]
}

/// Free motion without friction, stops off, zero torque, from waypoint 1 at rest, RK4 at
/// 5e-4 s: total energy drifts by less than 1e-6 (relative) over 2 s.
#[test]
fn free_motion_conserves_energy() {
    let m = Model::paper();
    let cfg = free_config(false, false);
    let mut s = PlantState::at_rest(q0());
    let e0 = plant::energy(&m, &cfg, &s);
    let (mut drift, mut ke_max): (f64, f64) = (0.0, 0.0);
    for _ in 0..4000 {
        plant::advance(&m, &cfg, &mut s, &PlantInputs::default(), 5e-4).unwrap();
        drift = drift.max((plant::energy(&m, &cfg, &s) - e0).abs());
        ke_max = ke_max.max(dynamics::kinetic_energy(&m, &s.q, &s.dq));
    }
    let rel = drift / e0.abs();
    println!(
        "E0 = {e0:.3} J, max KE = {ke_max:.3} J, max |E - E0| = {drift:e} J (rel. to E0 {rel:e}, to max KE {:e})",
        drift / ke_max
    );
    // The arm really moves (it falls): otherwise the test would be empty.
    assert!(ke_max > 0.1 * e0.abs(), "max KE {ke_max} J");
    assert!(rel < 1e-6, "relative energy drift {rel:e}");
    assert!(drift / ke_max < 1e-6, "drift relative to max KE {:e}", drift / ke_max);
}

/// With friction, energy never increases (per 0.5 ms step, within round-off), over 2 s.
#[test]
fn friction_only_removes_energy() {
    let m = Model::paper();
    for stops in [false, true] {
        let cfg = free_config(true, stops);
        let mut s = PlantState::at_rest(q0());
        let mut e = plant::energy(&m, &cfg, &s);
        let e0 = e;
        for k in 0..4000 {
            plant::advance(&m, &cfg, &mut s, &PlantInputs::default(), 5e-4).unwrap();
            let en = plant::energy(&m, &cfg, &s);
            assert!(
                en <= e + 1e-10 * e0.abs(),
                "stops {stops}: energy rose by {:e} J at step {k}",
                en - e
            );
            e = en;
        }
        assert!(e < e0 - 1.0, "stops {stops}: friction removed only {} J", e0 - e);
    }
}

/// tau = G(q0), friction and stops off: the arm stays at q0 within 1e-9 rad over 1 s.
#[test]
fn gravity_torque_holds_the_arm() {
    let m = Model::paper();
    let cfg = free_config(false, false);
    let q = q0();
    let inputs = PlantInputs {
        tau: dynamics::gravity(&m, &q),
        ..Default::default()
    };
    let mut s = PlantState::at_rest(q);
    for _ in 0..1000 {
        plant::advance(&m, &cfg, &mut s, &inputs, 1e-3).unwrap();
    }
    let dev = (s.q - q).abs().max();
    println!("gravity hold: max |q - q0| after 1 s = {dev:e} rad");
    assert!(dev < 1e-9, "drift {dev:e} rad");
    // Without the hold torque it does fall (the test is not vacuous).
    let mut f = PlantState::at_rest(q);
    plant::advance(&m, &cfg, &mut f, &PlantInputs::default(), 0.1).unwrap();
    assert!((f.q - q).abs().max() > 1e-3);
}

/// advance(h) = n RK4 steps of h/n with n = ceil(h / h_max - 1e-9), inputs held; the result
/// depends on the communication step only through the held input.
#[test]
fn advance_is_substepped_rk4() {
    let m = Model::paper();
    let cfg = PlantConfig::default();
    let inputs = PlantInputs {
        tau: Vec7::repeat(30.0),
        cylinder_force: [1000.0, -500.0, 200.0, 50.0, 10.0],
        tau_ext: Vec7::repeat(-2.0),
    };
    let s0 = PlantState {
        q: q0(),
        dq: Vec7::repeat(0.1),
    };
    let mut a = s0;
    plant::advance(&m, &cfg, &mut a, &inputs, 1.2e-3).unwrap();
    let mut b = s0;
    for _ in 0..3 {
        let (q, dq) = rk4_step(&b.q, &b.dq, 1.2e-3 / 3.0, |q, dq| {
            plant::acceleration(&m, &cfg, &PlantState { q: *q, dq: *dq }, &inputs)
        })
        .unwrap();
        b = PlantState { q, dq };
    }
    assert_eq!(a, b);
    // 20 ms in one call vs 20 calls of 1 ms: same sub-steps, same result up to round-off.
    let mut c = s0;
    plant::advance(&m, &cfg, &mut c, &inputs, 0.02).unwrap();
    let mut d = s0;
    for _ in 0..20 {
        plant::advance(&m, &cfg, &mut d, &inputs, 1e-3).unwrap();
    }
    assert!((c.q - d.q).abs().max() < 1e-12 && (c.dq - d.dq).abs().max() < 1e-10);
}

/// A torque through cylinder 3's force equals the same torque through tau[3].
#[test]
fn cylinder_force_equals_joint_torque() {
    let m = Model::paper();
    let cfg = PlantConfig::default();
    let s = PlantState {
        q: q0(),
        dq: Vec7::repeat(0.05),
    };
    let arm = cylinders::state(&m, 1, &s.q, &s.dq).arm;
    let f = 12000.0;
    let by_cyl = PlantInputs {
        cylinder_force: [0.0, f, 0.0, 0.0, 0.0],
        ..Default::default()
    };
    let mut by_tau = PlantInputs::default();
    by_tau.tau[2] = f * arm;
    let a1 = plant::acceleration(&m, &cfg, &s, &by_cyl).unwrap();
    let a2 = plant::acceleration(&m, &cfg, &s, &by_tau).unwrap();
    assert!((a1 - a2).abs().max() < 1e-12 * a1.abs().max());
    assert!(
        (a1 - plant::acceleration(&m, &cfg, &s, &PlantInputs::default()).unwrap())
            .abs()
            .max()
            > 1e-3
    );
}

/// The plant's acceleration is forward dynamics of tau - friction at the current state.
#[test]
fn acceleration_is_forward_dynamics_of_net_torque() {
    let m = Model::paper();
    let cfg = PlantConfig::default();
    let s = PlantState {
        q: q0(),
        dq: Vec7::from_fn(|i, _| 0.23 - 0.05 * i as f64),
    };
    let inputs = PlantInputs {
        tau: Vec7::repeat(40.0),
        ..Default::default()
    };
    let a = plant::acceleration(&m, &cfg, &s, &inputs).unwrap();
    let tf = plant::friction_torque(&m, &cfg, &s.dq);
    assert!(tf.abs().min() > 0.0);
    let want = dynamics::forward_dynamics(&m, &s.q, &s.dq, &(inputs.tau - tf)).unwrap();
    assert!((a - want).abs().max() < 1e-12 * want.abs().max());
    let out = plant::outputs(&m, &cfg, &s, &inputs).unwrap();
    assert_eq!(out.ddq, a);
    assert_eq!(out.torques.friction, tf);
    assert_eq!(out.cylinders, cylinders::states(&m, &s.q, &s.dq));
    assert_eq!(out.beyond_stops, [false; N]);
    let off = plant::friction_torque(&m, &free_config(false, true), &s.dq);
    assert_eq!(off, Vec7::zeros());
}

/// End stops: zero inside the range, restoring and unilateral outside.
#[test]
fn end_stop_torque_is_active_only_outside_the_range() {
    let m = Model::paper();
    let cfg = PlantConfig::default();
    let mut q = q0();
    assert_eq!(plant::stop_torque(&m, &cfg, &q, &Vec7::repeat(1.0)), Vec7::zeros());
    assert_eq!(plant::joints_beyond_stops(&m, &q), [false; N]);
    q[2] = m.limits.q_max[2] + 0.01;
    q[4] = m.limits.q_min[4] - 0.02;
    let t = plant::stop_torque(&m, &cfg, &q, &Vec7::zeros());
    assert!(t[2] < 0.0 && t[4] > 0.0 && t[0] == 0.0);
    assert!((t[2] + cfg.stop_stiffness[2] * 0.01).abs() < 1e-6 * t[2].abs());
    assert_eq!(plant::joints_beyond_stops(&m, &q), [false, false, true, false, true, false, false]);
    // Leaving the stop fast: the damper would pull, the contact cannot.
    let mut dq = Vec7::zeros();
    dq[2] = -100.0;
    assert_eq!(plant::stop_torque(&m, &cfg, &q, &dq)[2], 0.0);
    assert_eq!(plant::stop_torque(&m, &free_config(true, false), &q, &Vec7::zeros()), Vec7::zeros());
}

/// Default stops are tuned to the paper model's D_ii at waypoint 1.
#[test]
fn default_stops_match_inertia() {
    let m = Model::paper();
    let a = PlantConfig::default();
    let b = PlantConfig::for_model(&m);
    for i in 0..N {
        assert!((a.stop_stiffness[i] / b.stop_stiffness[i] - 1.0).abs() < 1e-3, "joint {i}");
        assert!((a.stop_damping[i] / b.stop_damping[i] - 1.0).abs() < 1e-3, "joint {i}");
    }
}

/// Zero input for 5 s with friction and stops (the FMU's test): the arm falls, the heavy
/// joints 2 and 3 come to rest on their stops without error. (With the paper's friction,
/// 0.2..0.6 N m Coulomb, the distal joints 4..6 keep swinging inside their ranges for more
/// than a minute: that is physics, so they are only required to stay near their ranges.)
#[test]
fn falling_arm_comes_to_rest_on_its_stops() {
    let m = Model::paper();
    let cfg = PlantConfig::default();
    let mut s = PlantState::at_rest(q0());
    let e0 = plant::energy(&m, &cfg, &s);
    let mut hit = [false; N];
    for _ in 0..500 {
        plant::advance(&m, &cfg, &mut s, &PlantInputs::default(), 0.01).unwrap();
        for (h, b) in hit.iter_mut().zip(plant::joints_beyond_stops(&m, &s.q)) {
            *h |= b;
        }
    }
    println!(
        "after 5 s: q = {:?}\n dq = {:?}\n stops hit {hit:?}",
        s.q.as_slice(),
        s.dq.as_slice()
    );
    for i in 0..N {
        let over = (s.q[i] - m.limits.q_max[i]).max(m.limits.q_min[i] - s.q[i]);
        assert!(over < 0.01, "joint {i} {over} rad beyond its stop");
    }
    let beyond = plant::joints_beyond_stops(&m, &s.q);
    for i in [1, 2] {
        assert!(beyond[i], "joint {} should rest on a stop", i + 1);
        assert!(s.dq[i].abs() < 1e-2, "joint {} still moving at {} rad/s", i + 1, s.dq[i]);
    }
    assert!(plant::energy(&m, &cfg, &s) < e0);
}

#[test]
fn bad_steps_and_non_finite_values_are_errors_and_keep_the_state() {
    let m = Model::paper();
    let cfg = PlantConfig::default();
    let s0 = PlantState {
        q: q0(),
        dq: Vec7::repeat(0.1),
    };
    let mut s = s0;
    for h in [0.0, -1e-3, f64::NAN, f64::INFINITY] {
        assert!(matches!(
            plant::advance(&m, &cfg, &mut s, &PlantInputs::default(), h),
            Err(ModelError::InvalidParameter(_))
        ));
        assert_eq!(s, s0);
    }
    let mut nan_in = PlantInputs::default();
    nan_in.cylinder_force[3] = f64::NAN;
    assert!(matches!(
        plant::advance(&m, &cfg, &mut s, &nan_in, 1e-3),
        Err(ModelError::NonFinite { .. })
    ));
    assert_eq!(s, s0);
    // A finite input that overflows the state.
    let huge = PlantInputs {
        tau: Vec7::repeat(f64::MAX),
        ..Default::default()
    };
    assert!(matches!(
        plant::advance(&m, &cfg, &mut s, &huge, 1e-3),
        Err(ModelError::NonFinite { .. })
    ));
    assert_eq!(s, s0);
    let bad = PlantConfig { h_max: 0.0, ..cfg };
    assert!(plant::advance(&m, &bad, &mut s, &PlantInputs::default(), 1e-3).is_err());
    assert_eq!(s, s0);
}
