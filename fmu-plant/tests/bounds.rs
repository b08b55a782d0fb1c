//! The plant's bounded work and physical range through the C ABI (issue 20's two holes): a
//! communication step longer than `max_substeps` allows is refused at once, and a step whose
//! sub-steps leave the physical range (here: a torque 10^8 times the limit) returns
//! fmi2Error with the state of the step's start kept, never fmi2OK with absurd values.
mod common;
use common::*;
use hydroarm_fmi_export::types::*;
use std::time::{Duration, Instant};

/// A step of 1e6 s (no stop time defined) or 1e300 s needs more than 10^7 sub-steps: fmi2Error
/// within a second, the message naming the bound and its parameter, the state unchanged; the
/// instance still frees cleanly. Raising `max_substeps` lets a long step through.
#[test]
fn huge_step_is_refused_at_once() {
    for h in [1e6, 1e300, f64::MAX] {
        let f = ready();
        let q0 = f.q();
        let t = Instant::now();
        assert_eq!(f.do_step(0.0, h, true), fmi2Error, "h = {h}");
        assert!(t.elapsed() < Duration::from_secs(1), "h = {h}: {:?}", t.elapsed());
        let e = f.error();
        assert!(e.contains("max_substeps = 10000000") && e.contains("raise the parameter max_substeps"), "{e}");
        assert_eq!(f.q(), q0, "h = {h}: the state changed");
        drop(f);
    }
    // 2 s at h_max = 1 ms: 2000 slots of up to 2 sub-steps, refused below 4000 and taken at it
    // (falling under gravity into the stops, logged, fmi2OK).
    for (max, want) in [(3999, fmi2Error), (4000, fmi2OK)] {
        let f = init_mode();
        assert_eq!(f.set_integer(&[vr("max_substeps")], &[max]), fmi2OK);
        f.exit_init();
        assert_eq!(f.do_step(0.0, 2.0, true), want, "max_substeps = {max}: {:?}", f.last_error());
    }
}

/// tau[2] = 1e12 N m for one 1 ms step (10^8 times the limit): the exact motion leaves any
/// physical range within the step (about 6e8 rad/s^2), so fmi2Error naming the rate bound, the
/// state of the step's start kept and finite; the step is fine again with sane inputs after a
/// reset. A torque at the limit in the same place stays fmi2OK.
#[test]
fn huge_torque_is_an_error_with_the_state_kept() {
    for j in 1..=7 {
        let f = ready();
        let (q0, dq0) = (f.q(), f.dq());
        f.put_ok(&format!("tau[{j}]"), 1e12);
        assert_eq!(f.do_step(0.0, 1e-3, true), fmi2Error, "joint {j}");
        let e = f.error();
        assert!(e.contains("outside the physical range") && e.contains("dq_bound = 1000 rad/s"), "joint {j}: {e}");
        assert_eq!((f.q(), f.dq()), (q0, dq0), "joint {j}: the state of the step's start is kept");
        assert_eq!(f.reset(), fmi2OK);
        drop(f);
    }
    let f = ready();
    f.put_ok("tau[2]", 8000.0);
    for k in 0..20 {
        assert_eq!(f.do_step(k as f64 * 1e-3, 1e-3, true), fmi2OK);
    }
    assert!(f.dq().iter().all(|x| x.is_finite() && x.abs() < 10.0), "{:?}", f.dq());
}

/// A joint pushed slowly more than 1 rad past its stop (a torque 2000 times the limit, ramped
/// through the stop spring at rates within dq_bound): fmi2Error naming the overtravel, never
/// fmi2OK beyond it. With dq_bound lowered the rate bound answers first.
#[test]
fn overtravel_and_lowered_rate_bound_are_errors() {
    let f = ready();
    // Joint 4's stop: k = D_44 w^2 = 2.1e6 N m/rad; 5e6 N m holds it 2.4 rad beyond.
    f.put_ok("tau[4]", 5e6);
    let mut last = fmi2OK;
    for k in 0..2000 {
        last = f.do_step(k as f64 * 1e-3, 1e-3, true);
        if last == fmi2Error {
            break;
        }
        assert!(f.q()[3] < 1.13 + 1.0 + 1e-9, "step {k}: q4 = {} returned as {last}", f.q()[3]);
    }
    assert_eq!(last, fmi2Error);
    let e = f.error();
    assert!(e.contains("joint 4") && e.contains("rad beyond its end stop range"), "{e}");

    let f = init_mode();
    f.put_ok("dq_bound", 1.0);
    f.exit_init();
    f.put_ok("tau[7]", 50.0);
    let mut last = fmi2OK;
    for k in 0..2000 {
        last = f.do_step(k as f64 * 1e-3, 1e-3, true);
        if last == fmi2Error {
            break;
        }
        assert!(f.dq()[6].abs() <= 1.0, "step {k}: dq7 = {}", f.dq()[6]);
    }
    assert_eq!(last, fmi2Error);
    assert!(f.error().contains("joint 7 rate"), "{}", f.error());
}
