//! The controller driven through its real exported C functions (`hydroarm_controller::fmi2_abi`)
//! with a recording logger, and a master that closes the loop with the library plant exactly
//! as `hydroarm_control::closed_loop::simulate` does.
#![allow(dead_code, clippy::missing_safety_doc)]
use hydroarm_control::closed_loop::ClosedLoopConfig;
use hydroarm_controller::fmi2_abi::*;
use hydroarm_controller::vr;
use hydroarm_fmi_export::testing::{callbacks, Log};
use hydroarm_fmi_export::types::*;
use hydroarm_model::metrics::{is_sample_instant, ErrorStats, PaperMetrics};
use hydroarm_model::plant::{self, PlantInputs};
use hydroarm_model::{Vec7, N};
use std::ffi::CString;
use std::ptr::null;

pub fn guid() -> CString {
    CString::new(hydroarm_fmi_export::description::guid::<hydroarm_controller::ControllerFmu>().unwrap()).unwrap()
}

pub struct Fmu {
    pub c: fmi2Component,
    pub log: Box<Log>,
    _cb: Box<fmi2CallbackFunctions>,
}

impl Fmu {
    /// Instantiated, experiment set up (t = 0, no stop time), in initialization mode.
    pub fn init_mode() -> Fmu {
        let log: Box<Log> = Box::default();
        let cb = callbacks(&log);
        let g = guid();
        let c = unsafe { fmi2Instantiate(c"controller".as_ptr(), fmi2CoSimulation, g.as_ptr(), null(), &*cb, 0, 1) };
        assert!(!c.is_null());
        let f = Fmu { c, log, _cb: cb };
        assert_eq!(unsafe { fmi2SetupExperiment(f.c, 0, 0.0, 0.0, 0, 0.0) }, fmi2OK);
        assert_eq!(unsafe { fmi2EnterInitializationMode(f.c) }, fmi2OK);
        f
    }
    pub fn exit_init(&self) {
        assert_eq!(
            unsafe { fmi2ExitInitializationMode(self.c) },
            fmi2OK,
            "{:?}",
            self.messages()
        );
    }
    /// Initialised with the defaults (method afsmc).
    pub fn ready() -> Fmu {
        let f = Fmu::init_mode();
        f.exit_init();
        f
    }
    /// Initialised with `method` (enumeration code).
    pub fn with_method(code: i32) -> Fmu {
        let f = Fmu::init_mode();
        assert_eq!(f.set_int(vr::METHOD, code), fmi2OK, "{:?}", f.messages());
        f.exit_init();
        f
    }
    pub fn step(&self, t: f64, h: f64) -> fmi2Status {
        unsafe { fmi2DoStep(self.c, t, h, 1) }
    }
    pub fn get(&self, r: u32) -> f64 {
        let mut v = f64::NAN;
        assert_eq!(
            unsafe { fmi2GetReal(self.c, &r, 1, &mut v) },
            fmi2OK,
            "vr {r}: {:?}",
            self.messages()
        );
        v
    }
    pub fn get7(&self, base: u32) -> Vec7 {
        let vrs: [u32; N] = core::array::from_fn(|i| base + i as u32);
        let mut v = [f64::NAN; N];
        assert_eq!(
            unsafe { fmi2GetReal(self.c, vrs.as_ptr(), N, v.as_mut_ptr()) },
            fmi2OK,
            "{:?}",
            self.messages()
        );
        Vec7::from(v)
    }
    pub fn get_int(&self, r: u32) -> i32 {
        let mut v = -1;
        assert_eq!(unsafe { fmi2GetInteger(self.c, &r, 1, &mut v) }, fmi2OK);
        v
    }
    pub fn set(&self, r: u32, v: f64) -> fmi2Status {
        unsafe { fmi2SetReal(self.c, &r, 1, &v) }
    }
    pub fn set_ok(&self, r: u32, v: f64) {
        assert_eq!(self.set(r, v), fmi2OK, "set vr {r} = {v}: {:?}", self.messages());
    }
    pub fn set_int(&self, r: u32, v: i32) -> fmi2Status {
        unsafe { fmi2SetInteger(self.c, &r, 1, &v) }
    }
    /// Set the inputs q, dq in one call.
    pub fn set_inputs(&self, q: &Vec7, dq: &Vec7) {
        let vrs: [u32; 2 * N] = core::array::from_fn(|k| {
            if k < N {
                vr::Q + k as u32
            } else {
                vr::DQ + (k - N) as u32
            }
        });
        let vals: [f64; 2 * N] = core::array::from_fn(|k| if k < N { q[k] } else { dq[k - N] });
        assert_eq!(
            unsafe { fmi2SetReal(self.c, vrs.as_ptr(), 2 * N, vals.as_ptr()) },
            fmi2OK,
            "{:?}",
            self.messages()
        );
    }
    pub fn messages(&self) -> Vec<(fmi2Status, String, String)> {
        self.log.lock().unwrap().clone()
    }
    pub fn last_error(&self) -> String {
        let m = self.messages();
        let e = m.iter().rev().find(|x| x.0 == fmi2Error).unwrap_or_else(|| panic!("no error logged: {m:?}"));
        assert_eq!(e.1, "logStatusError");
        e.2.clone()
    }
}

impl Drop for Fmu {
    fn drop(&mut self) {
        unsafe { fmi2FreeInstance(self.c) };
    }
}

/// Time series and figures of a closed-loop run of the FMU with the library plant.
#[derive(Default)]
pub struct FmuRun {
    pub tau: Vec<Vec7>,
    pub e: Vec<Vec7>,
    pub q_d: Vec<Vec7>,
    pub f_obs: Vec<Vec7>,
    pub paper: PaperMetrics,
    pub error: ErrorStats,
}

/// Master loop in the order of `closed_loop::simulate`: at t_k = k h set (q, dq), read the
/// outputs, advance the plant with tau held, then doStep the controller from t_k.
pub fn run_with_plant(f: &Fmu, cfg: &ClosedLoopConfig) -> FmuRun {
    let n = (cfg.t_end / cfg.h).round() as usize;
    let mut state = cfg.initial;
    let mut run = FmuRun::default();
    for k in 0..=n {
        let t = k as f64 * cfg.h;
        f.set_inputs(&state.q, &state.dq);
        let tau = f.get7(vr::TAU);
        let e = f.get7(vr::E);
        if is_sample_instant(k, cfg.h) && t <= cfg.t_metrics_end + 1e-9 {
            run.paper.add(&e, &tau);
        }
        if t >= cfg.t_stats_from - 1e-12 {
            run.error.add(&e);
        }
        run.tau.push(tau);
        run.e.push(e);
        run.q_d.push(f.get7(vr::Q_D));
        run.f_obs.push(f.get7(vr::F_OBS));
        if k == n {
            break;
        }
        let inputs = PlantInputs {
            tau,
            cylinder_force: [0.0; 5],
            tau_ext: cfg.disturbance.at(t),
        };
        plant::advance(&cfg.plant_model, &cfg.plant_cfg, &mut state, &inputs, cfg.h).unwrap();
        assert_eq!(f.step(t, cfg.h), fmi2OK, "t = {t}: {:?}", f.messages().last());
    }
    run
}

/// Bit patterns of a series.
pub fn bits(v: &[Vec7]) -> Vec<[u64; N]> {
    v.iter().map(|x| core::array::from_fn(|i| x[i].to_bits())).collect()
}
