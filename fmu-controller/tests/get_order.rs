//! fmi2GetReal of many value references at once (the machinery copies runs of consecutive
//! references, `FmuModel::real_run`) returns exactly what one-by-one calls return, whatever
//! the order: whole blocks, reversed, runs cut short or crossing a block's end, repeats,
//! the independent variable and stored variables between the runs.
mod common;
use common::Fmu;
use hydroarm_controller::fmi2_abi::*;
use hydroarm_controller::{vr, ControllerFmu};
use hydroarm_fmi_export::types::*;
use hydroarm_fmi_export::variable::Kind;
use hydroarm_fmi_export::FmuModel;
use hydroarm_model::{params, Vec7};

#[test]
fn get_real_in_any_order_equals_one_by_one() {
    let f = Fmu::ready();
    let mut q = params::paper_waypoints()[0];
    q[1] += 0.03;
    q[5] -= 0.02;
    f.set_inputs(&q, &Vec7::from([0.1, -0.2, 0.0, 0.05, 0.0, 0.3, -0.1]));
    assert_eq!(f.step(0.0, 1e-3), fmi2OK);
    f.set_inputs(&q, &Vec7::from([0.2, -0.1, 0.1, 0.0, 0.05, 0.2, -0.2]));
    let reals: Vec<u32> = ControllerFmu::variables()
        .iter()
        .filter(|v| matches!(v.kind, Kind::Real { .. }))
        .map(|v| v.vr)
        .collect();
    let one: Vec<u64> = reals.iter().map(|&r| f.get(r).to_bits()).collect();
    let want =
        |vrs: &[u32]| -> Vec<u64> { vrs.iter().map(|r| one[reals.iter().position(|x| x == r).unwrap()]).collect() };
    let mut ascending = reals.clone();
    ascending.sort_unstable();
    let descending: Vec<u32> = ascending.iter().rev().copied().collect();
    // Every other reference (runs of length one), and the outputs' blocks cut at odd places.
    let strided: Vec<u32> = ascending.iter().step_by(2).copied().collect();
    let tau: Vec<u32> = (0..7).map(|i| vr::TAU + i).collect();
    let e: Vec<u32> = (0..7).map(|i| vr::E + i).collect();
    let mut cut = vec![vr::TAU + 3, vr::TAU + 4, vr::E, vr::E + 1, vr::E + 2, vr::TAU + 6];
    cut.extend_from_slice(&tau[..5]);
    cut.extend_from_slice(&[vr::S + 6, vr::S + 6, vr::Q, vr::E + 5, vr::E + 6]);
    let mut mixed = e.clone();
    mixed.insert(3, vr::Q + 2);
    mixed.insert(0, vr::TIME); // the independent variable
    mixed.extend(tau.iter().rev());
    for (name, vrs) in [
        ("ascending", &ascending),
        ("descending", &descending),
        ("strided", &strided),
        ("cut", &cut),
        ("mixed", &mixed),
    ] {
        let vrs: Vec<u32> = vrs.iter().copied().filter(|r| reals.contains(r)).collect();
        let mut got = vec![f64::NAN; vrs.len()];
        let st = unsafe { fmi2GetReal(f.c, vrs.as_ptr(), vrs.len(), got.as_mut_ptr()) };
        assert_eq!(st, fmi2OK, "{name}: {:?}", f.messages());
        let got: Vec<u64> = got.iter().map(|x| x.to_bits()).collect();
        assert_eq!(got, want(&vrs), "{name}: {vrs:?}");
    }
}
