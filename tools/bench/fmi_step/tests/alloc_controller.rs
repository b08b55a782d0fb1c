//! Zero heap allocations per communication step in steady state: the controller FMU's
//! fmi2SetReal (q, dq), fmi2GetReal (tau and the recorded outputs: the control law runs here)
//! and fmi2DoStep, through its exported C functions on the paper scenario, closed by the
//! library's plant in-process (outside the counted calls).
mod alloc_common;
use alloc_common::*;
use hydroarm_fmi_export::types::*;
use hydroarm_fmi_host::{static_functions, Fmu};
use hydroarm_model::plant::{self, PlantConfig, PlantInputs, PlantState};
use hydroarm_model::{params, Model, Vec7, N};

#[global_allocator]
static A: Counting = Counting;

#[test]
fn controller_steps_without_allocating() {
    let xml = hydroarm_controller::model_description().unwrap();
    let fmu = Fmu::from_static(static_functions!(hydroarm_controller::fmi2_abi), &xml).unwrap();
    let c = fmu.instantiate("ctrl", false).unwrap();
    assert_eq!(c.setup_experiment(None, 0.0, Some(13.87)), fmi2OK);
    assert_eq!(c.enter_initialization_mode(), fmi2OK);
    assert_eq!(c.exit_initialization_mode(), fmi2OK);
    let model = Model::paper();
    let cfg = PlantConfig::default();
    let mut s = PlantState::at_rest(params::paper_waypoints()[0]);
    let (q, dq): ([u32; N], [u32; N]) = (fmu.vrs("q"), fmu.vrs("dq"));
    let in_vr: [u32; 2 * N] = core::array::from_fn(|k| if k < N { q[k] } else { dq[k - N] });
    let outs: [[u32; N]; 4] = [fmu.vrs("tau"), fmu.vrs("q_d"), fmu.vrs("e"), fmu.vrs("F_obs")];
    let out_vr: [u32; 4 * N] = core::array::from_fn(|k| outs[k / N][k % N]);
    let mut out = [0.0; 4 * N];
    let h = 1e-3;
    let mut counted = 0;
    for k in 0..1500 {
        let t = k as f64 * h;
        let vals: [f64; 2 * N] = core::array::from_fn(|i| if i < N { s.q[i] } else { s.dq[i - N] });
        let (a, st) = allocations(|| c.set_real(&in_vr, &vals));
        assert_eq!(st, fmi2OK);
        let (b, st) = allocations(|| c.get_real(&out_vr, &mut out));
        assert_eq!(st, fmi2OK);
        let (d, st) = allocations(|| c.do_step(t, h, true));
        assert_eq!(st, fmi2OK);
        let inputs = PlantInputs { tau: Vec7::from_fn(|i, _| out[i]), ..Default::default() };
        plant::advance(&model, &cfg, &mut s, &inputs, h).unwrap();
        if k >= 100 {
            counted += 1;
            assert_eq!((a, b, d), (0, 0, 0), "allocations at step {k}: set {a}, get {b}, doStep {d}");
        }
    }
    assert_eq!(counted, 1400);
    // Tracking (not a timing): the loop closed, |e| stays at the paper's millirad level.
    assert!(out[2 * N..3 * N].iter().all(|e| e.abs() < 0.05), "{:?}", &out[2 * N..3 * N]);
    let (n, v) = allocations(|| vec![1u8; 16]);
    assert!(n >= 1 && v.len() == 16);
}
