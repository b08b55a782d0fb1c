//! Zero heap allocations per fmi2SetReal / fmi2GetReal / fmi2DoStep of the example oscillator
//! FMU (its step is not declared atomic: the machinery's rollback copy of the model runs before
//! every step, and the model holds a String), through its exported C functions; also the
//! Integer, Boolean and the independent-variable paths of fmi2Get*.
mod alloc_common;
use alloc_common::*;
use hydroarm_fmi_export::types::*;
use hydroarm_oscillator::fmi2_abi::*;
use hydroarm_oscillator::vr;

#[global_allocator]
static A: Counting = Counting;

#[test]
fn oscillator_steps_without_allocating() {
    let cb = callbacks();
    let guid =
        std::ffi::CString::new(hydroarm_fmi_export::description::guid::<hydroarm_oscillator::Oscillator>().unwrap())
            .unwrap();
    let c = unsafe {
        fmi2Instantiate(
            c"osc".as_ptr(),
            fmi2CoSimulation,
            guid.as_ptr(),
            std::ptr::null(),
            &*cb,
            0,
            0,
        )
    };
    assert!(!c.is_null());
    unsafe {
        assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), fmi2OK);
        assert_eq!(fmi2EnterInitializationMode(c), fmi2OK);
        assert_eq!(fmi2ExitInitializationMode(c), fmi2OK);
    }
    let (f, reals) = ([vr::F], [vr::TIME, vr::X, vr::V, vr::A]);
    let (ints, bools) = ([vr::STEPS, vr::SUBSTEPS], [vr::DAMPING_ON, vr::STOP]);
    let (mut r, mut i, mut b) = ([0.0; 4], [0; 2], [0; 2]);
    let h = 1e-2;
    for k in 0..300 {
        let t = k as f64 * h;
        let force = [(k % 7) as f64 * 0.1];
        let n = allocations(|| unsafe {
            assert_eq!(fmi2SetReal(c, f.as_ptr(), 1, force.as_ptr()), fmi2OK);
            assert_eq!(fmi2GetReal(c, reals.as_ptr(), reals.len(), r.as_mut_ptr()), fmi2OK);
            assert_eq!(fmi2GetReal(c, reals[1..].as_ptr(), 3, r.as_mut_ptr()), fmi2OK);
            assert_eq!(fmi2GetInteger(c, ints.as_ptr(), 2, i.as_mut_ptr()), fmi2OK);
            assert_eq!(fmi2GetBoolean(c, bools.as_ptr(), 0, b.as_mut_ptr()), fmi2OK);
            assert_eq!(fmi2DoStep(c, t, h, 1), fmi2OK);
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
    unsafe { fmi2FreeInstance(c) };
}
