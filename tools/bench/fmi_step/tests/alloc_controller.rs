//! Zero heap allocations per communication step in steady state: the controller FMU's
//! fmi2SetReal (q, dq), fmi2GetReal (tau and the recorded outputs: the control law runs here)
//! and fmi2DoStep, through its exported C functions on the paper scenario, closed by the
//! library's plant in-process (outside the counted calls).
mod alloc_common;
use alloc_common::*;
use hydroarm_controller::fmi2_abi::*;
use hydroarm_controller::vr;
use hydroarm_fmi_export::types::*;
use hydroarm_model::plant::{self, PlantConfig, PlantInputs, PlantState};
use hydroarm_model::{params, Model, Vec7, N};

#[global_allocator]
static A: Counting = Counting;

#[test]
fn controller_steps_without_allocating() {
    let cb = callbacks();
    let guid =
        std::ffi::CString::new(hydroarm_fmi_export::description::guid::<hydroarm_controller::ControllerFmu>().unwrap())
            .unwrap();
    let c = unsafe {
        fmi2Instantiate(
            c"ctrl".as_ptr(),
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
    let model = Model::paper();
    let cfg = PlantConfig::default();
    let mut s = PlantState::at_rest(params::paper_waypoints()[0]);
    let in_vr: [u32; 2 * N] = core::array::from_fn(|k| {
        if k < N {
            vr::Q + k as u32
        } else {
            vr::DQ + (k - N) as u32
        }
    });
    let out_vr: [u32; 4 * N] = core::array::from_fn(|k| [vr::TAU, vr::Q_D, vr::E, vr::F_OBS][k / N] + (k % N) as u32);
    let mut out = [0.0; 4 * N];
    let h = 1e-3;
    let mut counted = 0;
    for k in 0..1500 {
        let t = k as f64 * h;
        let vals: [f64; 2 * N] = core::array::from_fn(|i| if i < N { s.q[i] } else { s.dq[i - N] });
        let (a, st) = allocations(|| unsafe { fmi2SetReal(c, in_vr.as_ptr(), in_vr.len(), vals.as_ptr()) });
        assert_eq!(st, fmi2OK);
        let (b, st) = allocations(|| unsafe { fmi2GetReal(c, out_vr.as_ptr(), out_vr.len(), out.as_mut_ptr()) });
        assert_eq!(st, fmi2OK);
        let (d, st) = allocations(|| unsafe { fmi2DoStep(c, t, h, 1) });
        assert_eq!(st, fmi2OK);
        let inputs = PlantInputs {
            tau: Vec7::from_fn(|i, _| out[i]),
            ..Default::default()
        };
        plant::advance(&model, &cfg, &mut s, &inputs, h).unwrap();
        if k >= 100 {
            counted += 1;
            assert_eq!(
                (a, b, d),
                (0, 0, 0),
                "allocations at step {k}: set {a}, get {b}, doStep {d}"
            );
        }
    }
    assert_eq!(counted, 1400);
    // Tracking (not a timing): the loop closed, |e| stays at the paper's millirad level.
    assert!(
        out[2 * N..3 * N].iter().all(|e| e.abs() < 0.05),
        "{:?}",
        &out[2 * N..3 * N]
    );
    let (n, v) = allocations(|| vec![1u8; 16]);
    assert!(n >= 1 && v.len() == 16);
    unsafe { fmi2FreeInstance(c) };
}
