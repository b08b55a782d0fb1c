//! Zero heap allocations per communication step in steady state: the plant FMU's fmi2SetReal
//! (tau, tau_ext), fmi2DoStep and fmi2GetReal (q, dq, tau_f, and the lazily computed ddq,
//! pose, energy), called through its exported C functions on the paper scenario, closed by the
//! library's afsmc controller in-process (outside the counted calls).
mod alloc_common;
use alloc_common::*;
use hydroarm_control::{Controller, Method};
use hydroarm_fmi_export::types::*;
use hydroarm_fmi_host::{static_functions, Fmu};
use hydroarm_model::{Vec7, N};

#[global_allocator]
static A: Counting = Counting;

#[test]
fn plant_steps_without_allocating() {
    let xml = hydroarm_plant::model_description().unwrap();
    let fmu = Fmu::from_static(static_functions!(hydroarm_plant::fmi2_abi), &xml).unwrap();
    let c = fmu.instantiate("plant", false).unwrap();
    assert_eq!(c.setup_experiment(None, 0.0, Some(13.87)), fmi2OK);
    assert_eq!(c.enter_initialization_mode(), fmi2OK);
    assert_eq!(c.exit_initialization_mode(), fmi2OK);
    let ctrl = Controller::paper(Method::Afsmc).unwrap();
    let (tau, tau_ext): ([u32; N], [u32; N]) = (fmu.vrs("tau"), fmu.vrs("tau_ext"));
    let in_vr: [u32; 2 * N] = core::array::from_fn(|k| if k < N { tau[k] } else { tau_ext[k - N] });
    let outs: [[u32; N]; 3] = [fmu.vrs("q"), fmu.vrs("dq"), fmu.vrs("tau_f")];
    let out_vr: [u32; 3 * N] = core::array::from_fn(|k| outs[k / N][k % N]);
    let ddq: [u32; N] = fmu.vrs("ddq");
    let more_vr: [u32; N + 2] =
        core::array::from_fn(|k| if k < N { ddq[k] } else { fmu.vr(["ee.x", "energy"][k - N]) });
    let (mut out, mut more) = ([0.0; 3 * N], [0.0; N + 2]);
    let h = 1e-3;
    let mut counted = 0;
    let mut total = 0;
    for k in 0..1500 {
        let t = k as f64 * h;
        let (a, s) = allocations(|| c.get_real(&out_vr, &mut out));
        assert_eq!(s, fmi2OK);
        let q = Vec7::from_fn(|i, _| out[i]);
        let dq = Vec7::from_fn(|i, _| out[N + i]);
        let tau = ctrl.outputs(t, &q, &dq).unwrap().tau();
        let vals: [f64; 2 * N] = core::array::from_fn(|i| if i < N { tau[i] } else { 0.0 });
        let (b, s) = allocations(|| c.set_real(&in_vr, &vals));
        assert_eq!(s, fmi2OK);
        let (d, s) = allocations(|| c.do_step(t, h, true));
        assert_eq!(s, fmi2OK);
        let (e, s) = allocations(|| c.get_real(&more_vr, &mut more));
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
}
