//! What a master reads and writes every communication step (q, dq, tau_f; tau, tau_ext):
//! every settable variable reads back what was written, and the values a master reads after
//! each step are the library's.
mod common;
use common::*;
use hydroarm_fmi_export::description::variables;
use hydroarm_fmi_export::instance::Instance;
use hydroarm_fmi_export::logging::Logger;
use hydroarm_fmi_export::types::*;
use hydroarm_fmi_export::variable::{BaseType, Causality, Kind};
use hydroarm_model::plant::{self, PlantConfig};
use hydroarm_model::{Vec7, N};
use hydroarm_plant::Plant;
use std::ptr::null_mut;

/// fmi2SetReal of every settable Real, then fmi2GetReal returns the values written: each
/// declaration reads and writes the same place (the friction coefficients are a column of the
/// library's table, the pins fields of its vectors). In process, on the machinery's checked
/// operations; the value references of outputs and beyond a block refuse.
#[test]
fn every_real_set_is_read_back() {
    let mut m = Instance::<Plant>::in_process(Logger::new(None, null_mut(), "test", false)).unwrap();
    m.enter_initialization().unwrap();
    let vars = variables::<Plant>().unwrap();
    let settable: Vec<_> = vars
        .iter()
        .filter(|v| {
            v.kind.base_type() == BaseType::Real
                && v.causality != Causality::Output
                && v.causality != Causality::Independent
        })
        .collect();
    assert_eq!(settable.len(), 19 + 14 + 6 + 42 + 28 + 30);
    // Positive, within every bound (above a minimum of 1 or more), distinct per variable
    // (stop.q_max after stop.q_min).
    let value = |n: usize, v: &hydroarm_fmi_export::variable::Variable| {
        let min = match v.kind {
            Kind::Real { min: Some(m), .. } if m >= 1.0 => m,
            _ => 0.0,
        };
        min + 1e-3 * (n + 1) as f64
    };
    for (n, v) in settable.iter().enumerate() {
        let x = value(n, v);
        m.set_real(&[v.vr], &[x]).unwrap_or_else(|_| panic!("{}", v.name));
    }
    // Written one by one, read back all at once (the limits are valid only after the last
    // write): each value where it was written, no declaration writing another's place.
    let vrs: Vec<u32> = settable.iter().map(|v| v.vr).collect();
    let mut all = vec![f64::NAN; vrs.len()];
    m.get_real(&vrs, &mut all).unwrap();
    for (n, (v, y)) in settable.iter().zip(&all).enumerate() {
        let x = value(n, v);
        assert_eq!(y.to_bits(), x.to_bits(), "{}", v.name);
    }
    let vr = |name: &str| vars.iter().find(|v| v.name == name).unwrap().vr;
    assert!(m.set_real(&[vr("q[1]")], &[1.0]).is_err() && m.set_real(&[vr("tau[7]") + 1], &[1.0]).is_err());
}

/// The master's loop: one fmi2GetReal of q, dq, tau_f (21 values, three runs) after every
/// step. tau_f is bit for bit the library's friction at the new state (as is q, dq to the
/// library's own run), whether or not the other outputs were read before the step (then
/// `complete` was true at the step), follows friction_on switched off and on between steps, and
/// through an end-stop contact (joint 7 runs into its stop on the way).
#[test]
fn tau_f_is_the_friction_at_the_new_state_after_every_step() {
    let f = ready();
    let mut r = Reference::new(PlantConfig::default());
    let vrs: Vec<u32> =
        ["q", "dq", "tau_f"].iter().flat_map(|b| (1..=N).map(move |i| common::vr(&format!("{b}[{i}]")))).collect();
    let mut out = [0.0; 3 * N];
    let mut moving = 0;
    for k in 0..400 {
        // A torque that changes every step, the same in both.
        let tau = Vec7::from_fn(|i, _| 300.0 * ((k as f64) * 0.01 + i as f64).sin());
        f.put7("tau", &tau);
        r.inputs.tau = tau;
        if k % 3 == 0 {
            // The lazily computed outputs read before the step.
            assert_eq!(f.real7("ddq"), plant::acceleration(&r.model, &r.cfg, &r.state, &r.inputs).unwrap());
        }
        if k == 150 || k == 250 {
            let on = k == 250;
            f.put_bool("friction_on", on);
            r.cfg.friction_on = on;
        }
        // (A joint enters an end stop, which the library's run goes through too: an event.)
        let st = f.step(1e-3);
        assert_eq!(st, fmi2OK, "step {k}: {:?}", f.messages().last());
        r.step(1e-3);
        assert_eq!(f.get_real(&vrs, &mut out), fmi2OK);
        let expect_f = plant::friction_torque(&r.model, &r.cfg, &r.state.dq);
        let want = r.state.q.iter().chain(r.state.dq.iter()).chain(expect_f.iter());
        for (j, (got, want)) in out.iter().zip(want).enumerate() {
            assert_eq!(got.to_bits(), want.to_bits(), "vr {} after step {k}: {got} vs {want}", vrs[j]);
        }
        // The same through the full outputs.
        if k % 5 == 0 {
            assert_eq!(f.real7("ddq"), plant::acceleration(&r.model, &r.cfg, &r.state, &r.inputs).unwrap());
            assert_eq!(f.real7("tau_f"), expect_f);
        }
        moving += usize::from(expect_f.iter().any(|x| *x != 0.0));
        assert_eq!(expect_f == Vec7::zeros(), (150..250).contains(&k), "friction at step {k}: {expect_f:?}");
    }
    assert_eq!(moving, 300);
    assert!(!f.stop_events().is_empty() && f.warnings().is_empty(), "{:?}", f.messages());
}

/// At a state whose other outputs cannot be computed (a huge torque: non-finite ddq), tau_f is
/// still the friction at the state, and a saved FMU state keeps it: serialized, restored into
/// a fresh instance, read back bit for bit.
#[test]
fn saved_state_keeps_tau_f_where_the_outputs_fail() {
    let f = ready();
    f.put_ok("tau[2]", 800.0);
    for _ in 0..30 {
        assert_eq!(f.step(1e-3), fmi2OK);
    }
    f.put_ok("tau[7]", f64::MAX);
    f.put_ok("tau[6]", -f64::MAX);
    let r = Reference::new(PlantConfig::default());
    let dq = f.dq();
    let fr = plant::friction_torque(&r.model, &r.cfg, &dq);
    assert!(fr.iter().all(|x| *x != 0.0), "{fr:?}");
    assert_eq!(f.real7("tau_f"), fr);
    let s = f.get_fmu_state().unwrap();
    let bytes = f.serialize_fmu_state(&s).unwrap(); // size, then the bytes: both fmi2OK
                                                    // The outputs at that state fail indeed (so serialize took its fallback).
    assert_eq!(f.get_real(&[common::vr("ddq[1]")], &mut [0.0]), fmi2Error);
    assert!(f.error().contains("plant acceleration"), "{}", f.error());
    let g = ready();
    let s2 = g.deserialize_fmu_state(&bytes).unwrap();
    assert_eq!(g.set_fmu_state(&s2), fmi2OK);
    assert_eq!(g.dq(), dq);
    let got = g.real7("tau_f");
    assert_eq!(got.map(f64::to_bits), fr.map(f64::to_bits), "{got:?} vs {fr:?}");
}
