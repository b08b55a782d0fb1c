//! The checked operations of an instance on the test model [`Sum`]: the kept lists of the fast
//! path answer bit for bit what one access per value answers, and refuse what it refuses.
use super::test_model::{Sum, K, NU, Y};
use super::*;
use crate::testing::Log;
use crate::types::*;

/// An instance of `Sum<FIELD>` whose messages go to `log` (or nowhere).
fn instance<const FIELD: bool>(log: Option<&Log>) -> Instance<Sum<FIELD>> {
    let logger = match log {
        Some(log) => Logger::new(crate::testing::logger(), log as *const Log as *mut std::ffi::c_void, "t", false),
        None => Logger::new(None, std::ptr::null_mut(), "t", false),
    };
    let t = Table::<Sum<FIELD>>::new().unwrap();
    let m = t.new_model().unwrap();
    Instance::new(logger, String::new(), t.into(), m, crate::state::Interface::CoSimulation)
}

fn ready<const FIELD: bool>(log: Option<&Log>) -> Instance<Sum<FIELD>> {
    let mut i = instance(log);
    i.enter_initialization().unwrap();
    i.exit_initialization().unwrap();
    i
}

fn y<const FIELD: bool>(i: &mut Instance<Sum<FIELD>>) -> f64 {
    let mut y = [f64::NAN];
    i.get_real(&[Y], &mut y).unwrap();
    y[0]
}

/// `n` new values in (-1, 1) for a set call, `x` the running counter that keeps them fresh.
fn fresh_values(n: usize, x: &mut f64) -> Vec<f64> {
    (0..n)
        .map(|_| {
            *x += 1.0;
            0.99 * f64::sin(*x)
        })
        .collect()
}

/// All inputs, in the order u_free, u[1], u[2], ..., u[NU - 1].
fn rotated() -> Vec<u32> {
    let mut v: Vec<u32> = (1..=NU as u32).collect();
    v.rotate_right(1);
    v
}

fn bits(y: &[f64]) -> Vec<u64> {
    y.iter().map(|v| v.to_bits()).collect()
}

/// A list of inputs set again and again (kept by `real_inputs`) is checked every time:
/// a non-finite or out-of-range value is rejected and nothing of the call is written,
/// also after the list was accepted before; other lists and states take the full checks.
#[test]
fn repeated_input_sets_are_checked_every_time() {
    assert_eq!(Table::<Sum>::new().unwrap().vars.len(), NU + 3);
    let mut i = ready::<true>(None);
    let list = rotated();
    let vals = |x: f64| -> Vec<f64> { (0..NU).map(|j| if j == 0 { x } else { 0.125 }).collect() };
    for k in 0..5 {
        let x = 0.1 * k as f64;
        i.set_real(&list, &vals(x)).unwrap();
        assert_eq!(i.model.u[NU - 1], x);
        assert_eq!(y(&mut i), x + 0.125 * (NU - 1) as f64);
    }
    assert_eq!(i.real_inputs.list.vrs(), list);
    let before = i.model.u;
    for bad in [f64::NAN, f64::INFINITY, 1.5, -1.0000001] {
        let mut v = vals(0.25);
        v[NU / 2] = bad;
        assert!(i.set_real(&list, &v).is_err(), "{bad} accepted");
        assert_eq!(i.model.u, before, "{bad} changed something");
    }
    // Bounds are inclusive, on the fast path as on the full one.
    i.set_real(&list, &vals(-1.0)).unwrap();
    assert_eq!(i.model.u[NU - 1], -1.0);
    // Other lists take the full checks (an output cannot be set, a tunable parameter
    // can); the kept list is then the last accepted list of inputs.
    let mut with_output = list.clone();
    with_output[3] = Y;
    assert!(i.set_real(&with_output, &vals(0.0)).is_err());
    let mut with_parameter = list.clone();
    with_parameter[3] = K;
    i.set_real(&with_parameter, &vals(0.5)).unwrap();
    assert_eq!(i.real_inputs.state, None, "a list with a parameter is not kept");
    i.set_real(&list, &vals(0.5)).unwrap();
    assert_eq!(i.real_inputs.state, Some(MachineState::StepComplete));
    // The state is part of the key: a list kept in initialization mode is checked again
    // after it.
    let mut i = instance::<true>(None);
    i.enter_initialization().unwrap();
    i.set_real(&list, &vals(0.5)).unwrap();
    assert_eq!(i.real_inputs.state, Some(MachineState::InitializationMode));
    i.exit_initialization().unwrap();
    i.set_real(&list, &vals(0.25)).unwrap();
    assert_eq!(i.real_inputs.state, Some(MachineState::StepComplete));
    assert_eq!(y(&mut i), 0.25 + 0.125 * (NU - 1) as f64);
    // Short lists are not kept.
    i.set_real(&[1, 2], &[0.0, 0.0]).unwrap();
    assert_eq!(i.real_inputs.list.vrs(), list);
    // A list of inputs without bounds (u_free, NU times) is checked for finiteness only,
    // every time: the largest values pass, a non-finite one anywhere changes nothing.
    let free = vec![NU as u32; NU];
    for _ in 0..2 {
        i.set_real(&free, &[0.5; NU]).unwrap();
    }
    assert!(i.real_inputs.unbounded && i.real_inputs.list.vrs() == free);
    for (at, big) in [(0, f64::MAX), (NU - 1, -f64::MAX)] {
        let mut v = vec![f64::MAX; NU];
        v[at] = big;
        i.set_real(&free, &v).unwrap();
        assert_eq!(i.model.u[NU - 1], v[NU - 1]);
    }
    let before = i.model.u;
    for at in [0, NU / 2, NU - 1] {
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let mut v = vec![0.25; NU];
            v[at] = bad;
            assert!(i.set_real(&free, &v).is_err(), "{bad} at {at} accepted");
            assert_eq!(i.model.u.map(f64::to_bits), before.map(f64::to_bits), "{bad} at {at} wrote");
        }
    }
    assert!(i.real_inputs.unbounded);
    i.set_real(&list, &vals(0.5)).unwrap();
    i.set_real(&list, &vals(0.5)).unwrap();
    assert!(!i.real_inputs.unbounded, "bounded inputs are kept with their bounds");
}

/// Inputs reached element by element (not fields) are set through the per-value path every
/// time, with the rollback copy: never kept.
#[test]
fn inputs_outside_fields_are_not_kept() {
    let mut i = ready::<false>(None);
    let list = rotated();
    for _ in 0..3 {
        i.set_real(&list, &[0.25; NU]).unwrap();
    }
    assert_eq!(i.real_inputs.state, None);
    assert_eq!(i.model.u, [0.25; NU]);
}

/// The fast path of fmi2GetReal (a list known to be plain Reals) answers as the full one,
/// and a list with an unknown vr is still an error after a valid list was kept.
#[test]
fn kept_get_list_is_exact() {
    let mut i = ready::<true>(None);
    let vals: Vec<f64> = (0..NU).map(|j| 0.125 * j as f64).collect();
    let inputs: Vec<u32> = (1..=NU as u32).collect();
    i.set_real(&inputs, &vals).unwrap();
    let mut list = rotated();
    list.push(Y);
    let mut want = vals.clone();
    want.rotate_right(1);
    want.push(vals.iter().sum());
    let mut out = vec![0.0; list.len()];
    for _ in 0..3 {
        i.get_real(&list, &mut out).unwrap();
        assert_eq!(out, want);
    }
    assert_eq!(i.plain_reals.vrs(), list);
    let mut bad = list.clone();
    bad[2] = 99;
    assert!(i.get_real(&bad, &mut out).is_err());
    let mut with_time = list.clone();
    with_time[0] = 0;
    i.get_real(&with_time, &mut out).unwrap();
    assert_eq!(out[0], 0.0);
    assert_eq!(out[1..], want[1..]);
    assert_eq!(i.plain_reals.vrs(), list, "a list with the time is not kept");
}

/// The kept lists through the fields' runs give bit for bit what one access per value gives
/// (the model without fields): lists whose runs are cut by the declarations, with repeated
/// value references (the last value wins, as per value), outputs and parameters; and after
/// the instance's state was restored to an earlier snapshot and after a reset the same kept
/// list still reads the current values.
#[test]
fn kept_runs_equal_per_value() {
    let log = Log::default();
    let (mut a, mut b) = (ready::<true>(Some(&log)), ready::<false>(Some(&log)));
    let lists: Vec<Vec<u32>> = vec![
        (1..=NU as u32).collect(),
        rotated(),
        [3, 4, 5, 6, 7, 8, 1, 2, 3].to_vec(), // u[3] twice: the second value wins
        [8, 7, 6, 5, 4, 3, 2, 1].to_vec(),    // runs of one
    ];
    let mut x = 0.0;
    for round in 0..8 {
        // Each list twice in a row (new values): the second call is the kept one.
        let list = &lists[round / 2 % lists.len()];
        for _ in 0..2 {
            let vals = fresh_values(list.len(), &mut x);
            a.set_real(list, &vals).unwrap();
            b.set_real(list, &vals).unwrap();
            assert_eq!(a.model.u.map(f64::to_bits), b.model.u.map(f64::to_bits), "{list:?} {vals:?}");
            let mut gets = list.clone();
            gets.extend([Y, K]);
            for _ in 0..2 {
                let (mut ya, mut yb) = (vec![0.0; gets.len()], vec![1.0; gets.len()]);
                a.get_real(&gets, &mut ya).unwrap();
                b.get_real(&gets, &mut yb).unwrap();
                assert_eq!(bits(&ya), bits(&yb), "{gets:?}");
                assert_eq!(a.plain_reals.vrs(), gets.as_slice());
            }
        }
        assert_eq!(a.real_inputs.list.vrs(), list.as_slice());
    }
    // A parameter in the list: per value, with the rollback copy, in both.
    let list: Vec<u32> = (1..=NU as u32).collect();
    let vals: Vec<f64> = (0..NU).map(|j| 0.1 * j as f64 - 0.3).collect();
    let mut with_k = list.clone();
    with_k[4] = K;
    a.set_real(&with_k, &vals).unwrap();
    b.set_real(&with_k, &vals).unwrap();
    assert_eq!((a.model.u, a.model.k), (b.model.u, b.model.k));
    // A snapshot, new values, the snapshot restored, a reset: the kept lists stay kept and
    // read and write the model's current values.
    let mut gets = list.clone();
    gets.push(Y);
    let snap = a.snapshot();
    let mut out = vec![0.0; gets.len()];
    for _ in 0..2 {
        a.set_real(&list, &vals).unwrap();
    }
    a.get_real(&gets, &mut out).unwrap();
    assert_eq!(&out[..NU], vals.as_slice());
    a.restore(&snap).unwrap();
    a.get_real(&gets, &mut out).unwrap();
    assert_eq!(bits(&out[..NU]), bits(&snap.model().u), "after the restore");
    assert!(a.plain_reals.is(&gets));
    a.reset().unwrap();
    a.enter_initialization().unwrap();
    a.exit_initialization().unwrap();
    a.get_real(&gets, &mut out).unwrap();
    assert_eq!(&out[..NU], &[0.0; NU], "after the reset");
    assert!(log.lock().unwrap().is_empty());
}

/// A bad value in a kept list (non-finite, out of bounds, at the first, a middle and the
/// last position) is rejected with the message the per-value path gives, and nothing of
/// the call is written; the next good call is accepted again.
#[test]
fn bad_value_in_a_kept_list_is_rejected_and_nothing_written() {
    let (log_a, log_b) = (Log::default(), Log::default());
    let mut a = ready::<true>(Some(&log_a));
    let mut b = ready::<false>(Some(&log_b));
    let list = rotated();
    let good: Vec<f64> = (0..NU).map(|j| 0.05 * j as f64).collect();
    a.set_real(&list, &good).unwrap();
    a.set_real(&list, &good).unwrap();
    assert!(a.real_inputs.state.is_some(), "the list is kept");
    b.set_real(&list, &good).unwrap();
    let kept = a.model.u;
    // list[0] is u_free, the input without bounds: only non-finite values are bad there.
    for at in [0, NU / 2, NU - 1] {
        let out_of_range: &[f64] = if at == 0 { &[] } else { &[1.0000000000000002, -1.5, f64::MAX] };
        for &bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY].iter().chain(out_of_range) {
            let mut v = good.clone();
            v[at] = bad;
            assert!(a.set_real(&list, &v).is_err(), "{bad} at {at} accepted");
            assert_eq!(a.model.u.map(f64::to_bits), kept.map(f64::to_bits), "{bad} at {at} wrote something");
            // A fresh instance without fields, same list: the message of the per-value path.
            let mut fresh = ready::<false>(Some(&log_b));
            assert!(fresh.set_real(&list, &v).is_err());
            let (la, lb) = (log_a.lock().unwrap().pop(), log_b.lock().unwrap().pop());
            assert_eq!(la, lb, "{bad} at {at}");
            let (status, cat, msg) = la.unwrap();
            assert_eq!((status, cat.as_str()), (fmi2Error, "logStatusError"));
            let name = if at == 0 { "u_free".to_string() } else { format!("u[{}]", list[at]) };
            let head = format!("fmi2SetReal: {name} (vr {}): value ", list[at]);
            assert!(msg.starts_with(&head), "{msg}");
            a.set_real(&list, &good).unwrap();
        }
    }
    assert_eq!(a.model.u, b.model.u);
    // The largest finite values pass where there are no bounds, on the kept path too.
    for big in [f64::MAX, -f64::MAX] {
        let mut v = good.clone();
        v[0] = big;
        a.set_real(&list, &v).unwrap();
        b.set_real(&list, &v).unwrap();
        assert_eq!((a.model.u[NU - 1], b.model.u[NU - 1]), (big, big));
    }
    assert!(log_a.lock().unwrap().is_empty() && log_b.lock().unwrap().is_empty());
}

/// A non-finite output is an error of fmi2GetReal with its value reference, on the kept
/// list as on a short list and the first time; finite extremes pass.
#[test]
fn non_finite_outputs_are_rejected() {
    let log = Log::default();
    let mut i = ready::<true>(Some(&log));
    let inputs: Vec<u32> = (1..=NU as u32).collect();
    let mut list = rotated();
    list.push(Y);
    let mut out = vec![0.0; list.len()];
    // y = k (u_free + ...): u_free = MAX is finite, k = +-2 makes y overflow.
    let mut u = vec![0.0; NU];
    u[NU - 1] = f64::MAX;
    i.set_real(&inputs, &u).unwrap();
    for _ in 0..2 {
        i.get_real(&list, &mut out).unwrap();
        assert_eq!(out[NU], f64::MAX);
    }
    for (k, want) in [(2.0, f64::INFINITY), (-2.0, f64::NEG_INFINITY)] {
        i.set_real(&[K], &[k]).unwrap();
        for l in [&list[..], &list[NU..], &list[..]] {
            assert!(i.get_real(l, &mut out[..l.len()]).is_err());
            let (_, _, msg) = log.lock().unwrap().pop().unwrap();
            assert_eq!(msg, format!("fmi2GetReal: value reference {Y} is not finite ({want})"));
        }
    }
    assert_eq!(i.plain_reals.vrs(), list.as_slice());
    // A non-finite value stored in an input read through a run of the kept list, in a run of
    // one and in a run of NU - 2: named as well.
    i.set_real(&[K], &[1.0]).unwrap();
    for (at, bad) in [(NU - 1, f64::NAN), (2, f64::INFINITY), (NU - 2, f64::NEG_INFINITY)] {
        i.model.u = [0.0; NU];
        i.get_real(&list, &mut out).unwrap();
        i.model.u[at] = bad;
        assert!(i.get_real(&list, &mut out).is_err(), "{bad} in u[{at}] passed");
        let (_, _, msg) = log.lock().unwrap().pop().unwrap();
        assert_eq!(msg, format!("fmi2GetReal: value reference {} is not finite ({bad})", at + 1));
    }
    assert_eq!(i.plain_reals.vrs(), list.as_slice());
}

/// The serialized state holds every stored variable (inputs and the parameter, not the
/// computed output): read back it gives the same values bit for bit, and a parameter or input
/// out of its bounds, a NaN, a truncated or a longer state are refused.
#[test]
fn serialized_state_holds_the_stored_variables() {
    let mut i = ready::<true>(None);
    let vals: Vec<f64> = (0..NU).map(|j| 0.1 * j as f64 - 0.35).collect();
    i.set_real(&(1..=NU as u32).collect::<Vec<_>>(), &vals).unwrap();
    i.set_real(&[K], &[2.5]).unwrap();
    let bytes = i.serialize(&i.snapshot());
    let model = i.model_bytes(i.model());
    assert_eq!(model.len(), 8 * (NU + 1), "u and k, not y");
    let s = i.deserialize(&bytes).unwrap();
    assert_eq!((s.model().u.map(f64::to_bits), s.model().k), (i.model.u.map(f64::to_bits), 2.5));
    // Corrupt u[1] (bounded) and k, then cut and lengthen the state.
    let at = bytes.len() - model.len();
    for (off, x) in [(0, 1.5), (0, f64::NAN), (8 * NU, f64::INFINITY)] {
        let mut b = bytes.clone();
        b[at + off..at + off + 8].copy_from_slice(&x.to_bits().to_le_bytes());
        let e = i.deserialize(&b).err().expect("refused");
        assert!(e.0.starts_with("serialized FMU state: "), "{e}");
    }
    assert!(i.deserialize(&bytes[..bytes.len() - 1]).is_err());
    let mut longer = bytes.clone();
    longer.push(0);
    assert!(i.deserialize(&longer).is_err());
}

/// The machine state a serialized FMU state carries: accepted exactly where fmi2GetFMUstate is
/// allowed (every state of the instance's interface but Fatal), refused otherwise. A Fatal one
/// set into an instance made it refuse fmi2FreeFMUstate, so its states leaked at
/// fmi2FreeInstance (fuzz_controller, 2026-12-25).
#[test]
fn serialized_state_in_a_state_no_fmu_state_is_taken_in_is_refused() {
    use crate::state::{Call, ALL};
    let i = ready::<true>(None);
    let bytes = i.serialize(&i.snapshot());
    let at = 8 + 4 + 8 + i.guid.len();
    assert_eq!(bytes[at], i.state.to_u8(), "the machine state's byte");
    for s in ALL {
        let mut b = bytes.clone();
        b[at] = s.to_u8();
        let got = i.deserialize(&b);
        let allowed = s.occurs_in(i.interface) && Call::GetFMUstate.allowed_in(s);
        assert_eq!(got.is_ok(), allowed, "{s:?}");
        if !allowed {
            let e = got.err().unwrap().0;
            assert!(e.starts_with(&format!("serialized FMU state is in state {}, ", s.name())), "{e}");
        }
    }
    assert!(!Call::GetFMUstate.allowed_in(MachineState::Fatal));
}
