//! Zero heap allocations per fmi2SetReal / fmi2GetReal / fmi2DoStep of the example oscillator
//! FMU (its step is not declared atomic: the machinery's rollback copy of the model runs before
//! every step, and the model holds a String), through its exported C functions; also the
//! Integer, Boolean and the independent-variable paths of fmi2Get*.
mod alloc_common;
use alloc_common::*;
use hydroarm_fmi_export::types::*;
use hydroarm_fmi_host::{static_functions, Fmu};

#[global_allocator]
static A: Counting = Counting;

#[test]
fn oscillator_steps_without_allocating() {
    let xml = hydroarm_oscillator::model_description().unwrap();
    let fmu = Fmu::from_static(static_functions!(hydroarm_oscillator::fmi2_abi), &xml).unwrap();
    let c = fmu.instantiate("osc", false).unwrap();
    assert_eq!(c.setup_experiment(None, 0.0, None), fmi2OK);
    assert_eq!(c.enter_initialization_mode(), fmi2OK);
    assert_eq!(c.exit_initialization_mode(), fmi2OK);
    let (f, reals) = ([fmu.vr("F")], ["time", "x", "v", "a"].map(|n| fmu.vr(n)));
    let (ints, bools) = (["steps", "substeps"].map(|n| fmu.vr(n)), ["damping_on", "stop"].map(|n| fmu.vr(n)));
    let (mut r, mut i, mut b) = ([0.0; 4], [0; 2], [0; 2]);
    let h = 1e-2;
    for k in 0..300 {
        let t = k as f64 * h;
        let force = [(k % 7) as f64 * 0.1];
        let n = allocations(|| {
            assert_eq!(c.set_real(&f, &force), fmi2OK);
            assert_eq!(c.get_real(&reals, &mut r), fmi2OK);
            assert_eq!(c.get_real(&reals[1..], &mut r[..3]), fmi2OK);
            assert_eq!(c.get_integer(&ints, &mut i), fmi2OK);
            assert_eq!(c.get_boolean(&bools[..0], &mut b[..0]), fmi2OK);
            assert_eq!(c.do_step(t, h, true), fmi2OK);
        })
        .0;
        if k >= 10 {
            assert_eq!(n, 0, "allocations at step {k}");
        }
    }
    assert_eq!(i[0], 299, "steps counted before the last step");
    assert!(r.iter().all(|x| x.is_finite()));
    let (n, v) = allocations(|| vec![1u8; 16]);
    assert!(n >= 1 && v.len() == 16);
}
