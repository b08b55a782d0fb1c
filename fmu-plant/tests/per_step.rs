//! What a master reads and writes every communication step (q, dq, tau_f; tau, tau_ext): the
//! fast paths (`real_run`, the inlined get/set) agree with the full ones and with the library.
mod common;
use common::*;
use hydroarm_fmi_export::logging::Logger;
use hydroarm_fmi_export::types::*;
use hydroarm_fmi_export::variable::{BaseType, Causality};
use hydroarm_fmi_export::{Context, FmuModel};
use hydroarm_model::plant::{self, PlantConfig};
use hydroarm_model::{Vec7, N};
use hydroarm_plant::{vr, Plant, NCYL};
use std::ptr::null_mut;

/// The runs fmi2GetReal copies (`FmuModel::real_run`) are exactly `get_real` per value, at a
/// moving state (q, dq, tau_f all non-trivial); q, dq, tau_f are the only runs, every one of
/// their value references begins one.
#[test]
fn real_runs_agree_with_get_real() {
    let mut m = Plant::new();
    let logger = Logger::new(None, null_mut(), "test", false);
    let ctx = Context::new(&logger);
    m.enter_initialization(&ctx, 0.0).unwrap();
    m.exit_initialization(&ctx, 0.0).unwrap();
    for i in 0..N as u32 {
        m.set_real(vr::TAU + i, 50.0 * (i as f64 + 1.0)).unwrap();
    }
    for k in 0..20 {
        m.do_step(&ctx, k as f64 * 1e-3, 1e-3).unwrap();
    }
    m.update_outputs(&ctx, 0.02).unwrap();
    let tau_f = Vec7::from_fn(|i, _| m.get_real(vr::TAU_F + i as u32).unwrap());
    assert!(
        m.state().dq.iter().all(|x| *x != 0.0) && tau_f.iter().all(|x| *x != 0.0),
        "{tau_f:?}"
    );
    assert_eq!(hydroarm_fmi_export::testing::check_real_runs(&m), 3 * N);
    // The inputs tau, cylinder forces, tau_ext are written as runs, each exactly a set_real.
    assert_eq!(hydroarm_fmi_export::testing::check_real_input_runs(&m), 2 * N + NCYL);
    for (base, n) in [(vr::TAU, N), (vr::CYL_F, NCYL), (vr::TAU_EXT, N)] {
        for j in 0..n as u32 {
            let len = m.real_input_run_mut(base + j).map(|r| r.len());
            assert_eq!(len, Some(n - j as usize), "vr {}", base + j);
        }
    }
    assert!(m.real_input_run_mut(vr::Q0).is_none() && m.real_input_run_mut(vr::Q).is_none());
    for base in [vr::Q, vr::DQ, vr::TAU_F] {
        for j in 0..N as u32 {
            assert_eq!(
                m.real_run(base + j).map(<[f64]>::len),
                Some(N - j as usize),
                "vr {}",
                base + j
            );
        }
    }
    // Everything else is get_real per value.
    for v in Plant::variables()
        .iter()
        .filter(|v| v.kind.base_type() == BaseType::Real)
    {
        let state = [vr::Q, vr::DQ, vr::TAU_F].contains(&(v.vr - v.vr % 10));
        assert_eq!(m.real_run(v.vr).is_some(), state, "{} (vr {})", v.name, v.vr);
    }
}

/// fmi2SetReal of every settable Real (the inlined tau, tau_ext and all the others) then
/// fmi2GetReal returns the value written, and the inputs land in the library's inputs.
#[test]
fn every_real_set_is_read_back() {
    let mut m = Plant::new();
    let vars = Plant::variables();
    for (n, v) in vars
        .iter()
        .filter(|v| {
            v.kind.base_type() == BaseType::Real
                && v.causality != Causality::Output
                && v.causality != Causality::Independent
        })
        .enumerate()
    {
        let x = 0.25 + n as f64 * 1e-3;
        m.set_real(v.vr, x).unwrap();
        assert_eq!(
            m.get_real(v.vr).unwrap().to_bits(),
            x.to_bits(),
            "{} (vr {})",
            v.name,
            v.vr
        );
    }
    let i = m.inputs();
    for k in 0..N {
        assert_eq!(m.get_real(vr::TAU + k as u32).unwrap(), i.tau[k]);
        assert_eq!(m.get_real(vr::TAU_EXT + k as u32).unwrap(), i.tau_ext[k]);
    }
    assert!(m.set_real(vr::Q, 1.0).is_err() && m.set_real(vr::TAU + 7, 1.0).is_err());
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
    let vrs: Vec<u32> = ["q", "dq", "tau_f"]
        .iter()
        .flat_map(|b| (1..=N).map(move |i| common::vr(&format!("{b}[{i}]"))))
        .collect();
    let mut out = [0.0; 3 * N];
    let mut moving = 0;
    for k in 0..400 {
        // A torque that changes every step, the same in both.
        let tau = Vec7::from_fn(|i, _| 300.0 * ((k as f64) * 0.01 + i as f64).sin());
        f.put7("tau", &tau);
        r.inputs.tau = tau;
        if k % 3 == 0 {
            // The lazily computed outputs read before the step.
            assert_eq!(
                f.real7("ddq"),
                plant::acceleration(&r.model, &r.cfg, &r.state, &r.inputs).unwrap()
            );
        }
        if k == 150 || k == 250 {
            let on = k == 250;
            f.put_bool("friction_on", on);
            r.cfg.friction_on = on;
        }
        // (A warning: a joint entered an end stop, which the library's run goes through too.)
        let st = f.step(1e-3);
        assert!(
            st == fmi2OK || st == fmi2Warning,
            "step {k}: {st} {:?}",
            f.messages().last()
        );
        r.step(1e-3);
        assert_eq!(f.get_real(&vrs, &mut out), fmi2OK);
        let expect_f = plant::friction_torque(&r.model, &r.cfg, &r.state.dq);
        let want = r.state.q.iter().chain(r.state.dq.iter()).chain(expect_f.iter());
        for (j, (got, want)) in out.iter().zip(want).enumerate() {
            assert_eq!(
                got.to_bits(),
                want.to_bits(),
                "vr {} after step {k}: {got} vs {want}",
                vrs[j]
            );
        }
        // The same through the full outputs.
        if k % 5 == 0 {
            assert_eq!(
                f.real7("ddq"),
                plant::acceleration(&r.model, &r.cfg, &r.state, &r.inputs).unwrap()
            );
            assert_eq!(f.real7("tau_f"), expect_f);
        }
        moving += usize::from(expect_f.iter().any(|x| *x != 0.0));
        assert_eq!(
            expect_f == Vec7::zeros(),
            (150..250).contains(&k),
            "friction at step {k}: {expect_f:?}"
        );
    }
    assert_eq!(moving, 300);
    assert!(
        f.warnings().iter().any(|w| w.contains("end stop")),
        "{:?}",
        f.warnings()
    );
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
    assert!(f.error().contains("plant outputs"), "{}", f.error());
    let g = ready();
    let s2 = g.deserialize_fmu_state(&bytes).unwrap();
    assert_eq!(g.set_fmu_state(&s2), fmi2OK);
    assert_eq!(g.dq(), dq);
    let got = g.real7("tau_f");
    assert_eq!(got.map(f64::to_bits), fr.map(f64::to_bits), "{got:?} vs {fr:?}");
}
