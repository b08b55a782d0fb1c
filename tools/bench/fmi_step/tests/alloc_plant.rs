//! Zero heap allocations per communication step in steady state: the plant FMU's fmi2SetReal
//! (tau, tau_ext), fmi2DoStep and fmi2GetReal (q, dq, tau_f, and the lazily computed ddq,
//! pose, energy), called through its exported C functions on the paper scenario, closed by the
//! library's afsmc controller in-process (outside the counted calls).
mod alloc_common;
use alloc_common::*;
use hydroarm_control::{Controller, Method};
use hydroarm_fmi_export::types::*;
use hydroarm_model::{Vec7, N};
use hydroarm_plant::fmi2_abi::*;
use hydroarm_plant::vr;

#[global_allocator]
static A: Counting = Counting;

#[test]
fn plant_steps_without_allocating() {
    let cb = callbacks();
    let guid =
        std::ffi::CString::new(hydroarm_fmi_export::description::guid::<hydroarm_plant::Plant>().unwrap()).unwrap();
    let c = unsafe {
        fmi2Instantiate(
            c"plant".as_ptr(),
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
        assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 1, 13.87), fmi2OK);
        assert_eq!(fmi2EnterInitializationMode(c), fmi2OK);
        assert_eq!(fmi2ExitInitializationMode(c), fmi2OK);
    }
    let ctrl = Controller::paper(Method::Afsmc).unwrap();
    let in_vr: [u32; 2 * N] = core::array::from_fn(|k| {
        if k < N {
            vr::TAU + k as u32
        } else {
            vr::TAU_EXT + (k - N) as u32
        }
    });
    let out_vr: [u32; 3 * N] = core::array::from_fn(|k| [vr::Q, vr::DQ, vr::TAU_F][k / N] + (k % N) as u32);
    let more_vr: [u32; N + 2] = core::array::from_fn(|k| {
        if k < N {
            vr::DDQ + k as u32
        } else {
            [vr::EE_X, vr::ENERGY][k - N]
        }
    });
    let (mut out, mut more) = ([0.0; 3 * N], [0.0; N + 2]);
    let h = 1e-3;
    let mut counted = 0;
    let mut total = 0;
    for k in 0..1500 {
        let t = k as f64 * h;
        let (a, s) = allocations(|| unsafe { fmi2GetReal(c, out_vr.as_ptr(), out_vr.len(), out.as_mut_ptr()) });
        assert_eq!(s, fmi2OK);
        let q = Vec7::from_fn(|i, _| out[i]);
        let dq = Vec7::from_fn(|i, _| out[N + i]);
        let tau = ctrl.outputs(t, &q, &dq).unwrap().tau();
        let vals: [f64; 2 * N] = core::array::from_fn(|i| if i < N { tau[i] } else { 0.0 });
        let (b, s) = allocations(|| unsafe { fmi2SetReal(c, in_vr.as_ptr(), in_vr.len(), vals.as_ptr()) });
        assert_eq!(s, fmi2OK);
        let (d, s) = allocations(|| unsafe { fmi2DoStep(c, t, h, 1) });
        assert_eq!(s, fmi2OK);
        let (e, s) = allocations(|| unsafe { fmi2GetReal(c, more_vr.as_ptr(), more_vr.len(), more.as_mut_ptr()) });
        assert_eq!(s, fmi2OK);
        assert!(more.iter().all(|x| x.is_finite()));
        if k >= 100 {
            counted += 1;
            total += a + b + d + e;
            assert_eq!(
                (a, b, d, e),
                (0, 0, 0, 0),
                "allocations at step {k}: get {a}, set {b}, doStep {d}, get ddq/pose/energy {e}"
            );
        }
    }
    assert_eq!((counted, total), (1400, 0));
    // The counter works: a call that must allocate is seen.
    let (n, v) = allocations(|| vec![1u8; 16]);
    assert!(n >= 1 && v.len() == 16);
    unsafe { fmi2FreeInstance(c) };
}
