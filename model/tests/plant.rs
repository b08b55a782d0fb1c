//! The plant ODE and its RKN4 advance: energy conservation and dissipation, gravity hold,
//! end stops, input paths, error handling.

use hydroarm_model::dynamics;
use hydroarm_model::integrator::{rk4_step, rkn4_step};
use hydroarm_model::params::paper_waypoints;
use hydroarm_model::plant::{self, AdvanceStats, PlantConfig, PlantInputs, PlantState};
use hydroarm_model::{cylinders, Model, ModelError, Vec7, N};

fn free_config(friction_on: bool, end_stops_on: bool) -> PlantConfig {
    PlantConfig { friction_on, end_stops_on, ..PlantConfig::default() }
}

fn q0() -> Vec7 {
    paper_waypoints()[0]
}

/// Free motion without friction, stops off, zero torque, from waypoint 1 at rest, RKN4 at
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
            assert!(en <= e + 1e-10 * e0.abs(), "stops {stops}: energy rose by {:e} J at step {k}", en - e);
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
    let inputs = PlantInputs { tau: dynamics::gravity(&m, &q), ..Default::default() };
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

/// Away from the stops advance(h) = n RKN4 steps of h/n with n = ceil(h / h_max - 1e-9),
/// inputs held; the result depends on the communication step only through the held input.
#[test]
fn advance_is_substepped_rkn4() {
    let m = Model::paper();
    let cfg = PlantConfig::default();
    let inputs = PlantInputs {
        tau: Vec7::repeat(30.0),
        cylinder_force: [1000.0, -500.0, 200.0, 50.0, 10.0],
        tau_ext: Vec7::repeat(-2.0),
    };
    let s0 = PlantState { q: q0(), dq: Vec7::repeat(0.1) };
    let mut a = s0;
    let st = plant::advance(&m, &cfg, &mut a, &inputs, 1.2e-3).unwrap();
    assert_eq!(st, AdvanceStats { slots: 2, contact_slots: 0, steps: 2, stages: 8 });
    let mut b = s0;
    for _ in 0..2 {
        b = rkn4(&m, &cfg, &b, &inputs, 1.2e-3 / 2.0);
    }
    assert_eq!(a, b);
    // 20 ms in one call vs 20 calls of 1 ms: the same 1 ms steps, the same result.
    let mut c = s0;
    plant::advance(&m, &cfg, &mut c, &inputs, 0.02).unwrap();
    let mut d = s0;
    for _ in 0..20 {
        plant::advance(&m, &cfg, &mut d, &inputs, 1e-3).unwrap();
    }
    assert!((c.q - d.q).abs().max() < 1e-12 && (c.dq - d.dq).abs().max() < 1e-10);
}

/// One explicit RKN4 step of the plant ODE, every stage by `plant::acceleration` (the reference
/// the step-size rule and the plant's shared stage work are compared with).
fn rkn4(m: &Model, cfg: &PlantConfig, s: &PlantState, inputs: &PlantInputs, h: f64) -> PlantState {
    let (q, dq) =
        rkn4_step(&s.q, &s.dq, h, |_, q, dq| plant::acceleration(m, cfg, &PlantState { q: *q, dq: *dq }, inputs))
            .unwrap();
    PlantState { q, dq }
}

/// One classical RK4 step of the plant ODE.
fn rk4(m: &Model, cfg: &PlantConfig, s: &PlantState, inputs: &PlantInputs, h: f64) -> PlantState {
    let (q, dq) =
        rk4_step(&s.q, &s.dq, h, |q, dq| plant::acceleration(m, cfg, &PlantState { q: *q, dq: *dq }, inputs)).unwrap();
    PlantState { q, dq }
}

/// RKN4 and RK4 on the plant: 0.5 s of the arm falling with friction from waypoint 1 (no stop
/// reached), at 1 ms against RK4 at 0.0625 ms: both converge at about fourth order (errors at
/// 2 ms / 1 ms >= 10), and RKN4's error at 1 ms is within a factor 4 of RK4's.
#[test]
fn rkn4_converges_like_rk4_on_the_plant() {
    let m = Model::paper();
    let cfg = PlantConfig { end_stops_on: false, ..PlantConfig::default() };
    let inputs = PlantInputs {
        tau: Vec7::from_fn(|i, _| 0.2 * m.limits.tau_max[i] * if i % 2 == 0 { 1.0 } else { -1.0 }),
        ..Default::default()
    };
    let run = |f: fn(&Model, &PlantConfig, &PlantState, &PlantInputs, f64) -> PlantState, h: f64| {
        let mut s = PlantState { q: q0(), dq: Vec7::repeat(0.2) };
        for _ in 0..(0.5 / h).round() as usize {
            s = f(&m, &cfg, &s, &inputs, h);
        }
        s
    };
    let fine = run(rk4, 1e-3 / 16.0);
    let err = |s: PlantState| (s.q - fine.q).abs().max() + 1e-3 * (s.dq - fine.dq).abs().max();
    let (n2, n1, k1) = (err(run(rkn4, 2e-3)), err(run(rkn4, 1e-3)), err(run(rk4, 1e-3)));
    let k2 = err(run(rk4, 2e-3));
    println!("error vs RK4 at 1/16 ms: RKN4 {n2:.2e} (2 ms) {n1:.2e} (1 ms), RK4 {k2:.2e} (2 ms) {k1:.2e} (1 ms)");
    assert!(n2 / n1 >= 10.0 && k2 / k1 >= 10.0, "orders: RKN4 {}, RK4 {}", (n2 / n1).log2(), (k2 / k1).log2());
    assert!(n1 < 4.0 * k1 && k1 < 4.0 * n1, "RKN4 {n1:e} vs RK4 {k1:e}");
    assert!(n1 < 1e-9, "{n1:e}");
}

/// The plant's integration before the step-size rule: fixed RKN4 steps of at most 0.5 ms.
fn fixed_half_ms() -> PlantConfig {
    PlantConfig { h_max: 5e-4, h_contact: 5e-4, ..PlantConfig::default() }
}

/// The falling arm (zero input, defaults) at 1 ms communication steps over 1 s; joint 2 meets
/// its upper stop at 0.45 s. Every step is either one RKN4 step of 1 ms (4 forward dynamics,
/// bit for bit an explicit `rkn4_step`) when no stage is beyond a stop, or else exactly the
/// former fixed integration (two 0.5 ms steps, bit for bit), and both kinds occur.
#[test]
fn one_rkn4_step_per_millisecond_away_from_the_stops_two_in_contact() {
    let m = Model::paper();
    let cfg = PlantConfig::default();
    let inputs = PlantInputs::default();
    let mut s = PlantState::at_rest(q0());
    let (mut free, mut contact, mut wasted) = (0, 0, 0);
    for k in 0..1000 {
        let s0 = s;
        let mut seen = Vec::new();
        let st = plant::Plant::new(&m, &cfg)
            .advance(&mut plant::Workspace::default(), &mut s, &inputs, 1e-3, |t, x, stopped| {
                assert_eq!(stopped, plant::beyond_any_stop(&m, &x.q), "step {k}");
                seen.push((t, *x))
            })
            .unwrap();
        assert_eq!((st.slots, st.steps), (1, 1 + st.contact_slots), "step {k}");
        if st.contact_slots == 0 {
            free += 1;
            assert_eq!(st.stages, 4, "step {k}");
            assert_eq!(s, rkn4(&m, &cfg, &s0, &inputs, 1e-3), "step {k}");
            assert_eq!(seen, vec![(1e-3, s)]);
        } else {
            contact += 1;
            assert!(st.stages >= 8 && st.stages <= 11, "step {k}: {st:?}");
            wasted += st.stages - 8;
            let mut old = s0;
            plant::advance(&m, &fixed_half_ms(), &mut old, &inputs, 1e-3).unwrap();
            assert_eq!(s, old, "step {k}");
            let half = rkn4(&m, &cfg, &s0, &inputs, 5e-4);
            assert_eq!(seen, vec![(5e-4, half), (1e-3, rkn4(&m, &cfg, &half, &inputs, 5e-4))]);
            assert!(
                plant::joints_beyond_stops(&m, &old.q).iter().any(|&b| b)
                    || plant::joints_beyond_stops(&m, &s0.q).iter().any(|&b| b)
                    || plant::joints_beyond_stops(&m, &half.q).iter().any(|&b| b),
                "step {k} refined without a stop in sight"
            );
        }
    }
    println!("1 s of free fall: {free} single 1 ms steps, {contact} steps in contact ({wasted} forward dynamics thrown away)");
    assert!(free > 400 && contact > 100, "{free} free, {contact} in contact");
    // In the stop the single 1 ms step would give another result: the refinement is not vacuous.
    let mut probe = PlantState::at_rest(q0());
    probe.q[1] = m.limits.q_max[1] + 1e-5;
    probe.dq[1] = 0.05;
    let mut a = probe;
    let st = plant::advance(&m, &cfg, &mut a, &inputs, 1e-3).unwrap();
    // Starting beyond the stop: straight to the sub-steps, no forward dynamics wasted.
    assert_eq!(st, AdvanceStats { slots: 1, contact_slots: 1, steps: 2, stages: 8 });
    let mut old = probe;
    plant::advance(&m, &fixed_half_ms(), &mut old, &inputs, 1e-3).unwrap();
    assert_eq!(a, old);
    assert_ne!(a, rkn4(&m, &cfg, &probe, &inputs, 1e-3));
    // Entering within the step: the single attempt stops at the first stage beyond the stop.
    probe.q[1] = m.limits.q_max[1] - 2e-5;
    let mut b = probe;
    let st = plant::advance(&m, &cfg, &mut b, &inputs, 1e-3).unwrap();
    assert_eq!((st.contact_slots, st.steps, st.stages), (1, 2, 9), "{st:?}");
    let mut old = probe;
    plant::advance(&m, &fixed_half_ms(), &mut old, &inputs, 1e-3).unwrap();
    assert_eq!(b, old);
}

/// With the stops off, or h_contact >= h_max, every slot is one RKN4 step, beyond a stop or not.
#[test]
fn without_stops_or_refinement_it_is_fixed_step_rkn4() {
    let m = Model::paper();
    let inputs = PlantInputs::default();
    let mut s0 = PlantState::at_rest(q0());
    s0.q[1] = m.limits.q_max[1] + 1e-3;
    s0.dq[1] = 0.05;
    let off = free_config(true, false);
    let mut a = s0;
    let st = plant::advance(&m, &off, &mut a, &inputs, 1e-3).unwrap();
    assert_eq!((st.contact_slots, st.steps, st.stages), (0, 1, 4));
    assert_eq!(a, rkn4(&m, &off, &s0, &inputs, 1e-3));
    let same = PlantConfig { h_contact: 1e-3, ..PlantConfig::default() };
    let mut b = s0;
    let st = plant::advance(&m, &same, &mut b, &inputs, 1e-3).unwrap();
    assert_eq!((st.contact_slots, st.steps, st.stages), (0, 1, 4));
    assert_eq!(b, rkn4(&m, &same, &s0, &inputs, 1e-3));
    // h_max = h_contact = 0.5 ms: two unchecked 0.5 ms steps, in the stop as well.
    let mut c = s0;
    let st = plant::advance(&m, &fixed_half_ms(), &mut c, &inputs, 1e-3).unwrap();
    assert_eq!((st.slots, st.contact_slots, st.steps, st.stages), (2, 0, 2, 8));
    let half = rkn4(&m, &same, &s0, &inputs, 5e-4);
    assert_eq!(c, rkn4(&m, &same, &half, &inputs, 5e-4));
}

/// A torque through cylinder 3's force equals the same torque through tau[3].
#[test]
fn cylinder_force_equals_joint_torque() {
    let m = Model::paper();
    let cfg = PlantConfig::default();
    let s = PlantState { q: q0(), dq: Vec7::repeat(0.05) };
    let arm = cylinders::state(&m, 1, &s.q, &s.dq).arm;
    let f = 12000.0;
    let by_cyl = PlantInputs { cylinder_force: [0.0, f, 0.0, 0.0, 0.0], ..Default::default() };
    let mut by_tau = PlantInputs::default();
    by_tau.tau[2] = f * arm;
    let a1 = plant::acceleration(&m, &cfg, &s, &by_cyl).unwrap();
    let a2 = plant::acceleration(&m, &cfg, &s, &by_tau).unwrap();
    assert!((a1 - a2).abs().max() < 1e-12 * a1.abs().max());
    assert!((a1 - plant::acceleration(&m, &cfg, &s, &PlantInputs::default()).unwrap()).abs().max() > 1e-3);
}

/// The plant's acceleration is forward dynamics of tau - friction at the current state.
#[test]
fn acceleration_is_forward_dynamics_of_net_torque() {
    let m = Model::paper();
    let cfg = PlantConfig::default();
    let s = PlantState { q: q0(), dq: Vec7::from_fn(|i, _| 0.23 - 0.05 * i as f64) };
    let inputs = PlantInputs { tau: Vec7::repeat(40.0), ..Default::default() };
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
    println!("after 5 s: q = {:?}\n dq = {:?}\n stops hit {hit:?}", s.q.as_slice(), s.dq.as_slice());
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
    let s0 = PlantState { q: q0(), dq: Vec7::repeat(0.1) };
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
    assert!(matches!(plant::advance(&m, &cfg, &mut s, &nan_in, 1e-3), Err(ModelError::NonFinite { .. })));
    assert_eq!(s, s0);
    // A finite input that overflows the state.
    let huge = PlantInputs { tau: Vec7::repeat(f64::MAX), ..Default::default() };
    assert!(matches!(plant::advance(&m, &cfg, &mut s, &huge, 1e-3), Err(ModelError::NonFinite { .. })));
    assert_eq!(s, s0);
    for x in [0.0, -1e-3, f64::NAN, f64::INFINITY] {
        for bad in [PlantConfig { h_max: x, ..cfg }, PlantConfig { h_contact: x, ..cfg }] {
            assert!(matches!(
                plant::advance(&m, &bad, &mut s, &PlantInputs::default(), 1e-3),
                Err(ModelError::InvalidParameter(_))
            ));
            assert_eq!(s, s0);
        }
    }
}
