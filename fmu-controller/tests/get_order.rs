//! fmi2GetReal of many value references at once (the machinery copies runs of consecutive
//! references of one declaration) returns exactly what one-by-one calls return, whatever
//! the order: whole blocks, reversed, runs cut short or crossing a block's end, repeats,
//! the independent variable and stored variables between the runs.
mod common;
use common::{fmu, ready, vr, ControllerCalls};
use hydroarm_fmi_export::types::*;
use hydroarm_fmi_host::BaseType;
use hydroarm_model::{params, Vec7};

#[test]
fn get_real_in_any_order_equals_one_by_one() {
    let f = ready();
    let mut q = params::paper_waypoints()[0];
    q[1] += 0.03;
    q[5] -= 0.02;
    f.set_inputs(&q, &Vec7::from([0.1, -0.2, 0.0, 0.05, 0.0, 0.3, -0.1]));
    assert_eq!(f.step_from(0.0, 1e-3), fmi2OK);
    f.set_inputs(&q, &Vec7::from([0.2, -0.1, 0.1, 0.0, 0.05, 0.2, -0.2]));
    let reals: Vec<u32> = fmu()
        .description()
        .variables
        .iter()
        .filter(|v| v.base_type == BaseType::Real)
        .map(|v| v.value_reference)
        .collect();
    let one: Vec<u64> = reals.iter().map(|&r| f.real_at(r).to_bits()).collect();
    let want =
        |vrs: &[u32]| -> Vec<u64> { vrs.iter().map(|r| one[reals.iter().position(|x| x == r).unwrap()]).collect() };
    let mut ascending = reals.clone();
    ascending.sort_unstable();
    let descending: Vec<u32> = ascending.iter().rev().copied().collect();
    // Every other reference (runs of length one), and the outputs' blocks cut at odd places.
    let strided: Vec<u32> = ascending.iter().step_by(2).copied().collect();
    let tau: Vec<u32> = f.vrs::<7>("tau").to_vec();
    let e: Vec<u32> = f.vrs::<7>("e").to_vec();
    let mut cut = ["tau[4]", "tau[5]", "e[1]", "e[2]", "e[3]", "tau[7]"].map(vr).to_vec();
    cut.extend_from_slice(&tau[..5]);
    cut.extend_from_slice(&["s[7]", "s[7]", "q[1]", "e[6]", "e[7]"].map(vr));
    let mut mixed = e.clone();
    mixed.insert(3, vr("q[3]"));
    mixed.insert(0, vr("time")); // the independent variable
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
        let st = f.get_real(&vrs, &mut got);
        assert_eq!(st, fmi2OK, "{name}: {:?}", f.messages());
        let got: Vec<u64> = got.iter().map(|x| x.to_bits()).collect();
        assert_eq!(got, want(&vrs), "{name}: {vrs:?}");
    }
}
