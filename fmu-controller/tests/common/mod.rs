//! The controller driven through its real exported C functions (linked in, called through
//! `hydroarm-fmi-host`; variables by name, as a master sees them), and a master that closes
//! the loop with the library plant exactly as `hydroarm_control::closed_loop::simulate` does.
#![allow(dead_code)]
use hydroarm_control::closed_loop::ClosedLoopConfig;
use hydroarm_fmi_export::types::*;
use hydroarm_fmi_host::{static_functions, Fmu, Instance};
use hydroarm_model::metrics::{is_sample_instant, ErrorStats, PaperMetrics};
use hydroarm_model::plant::{self, PlantInputs};
use hydroarm_model::{Vec7, N};
use std::sync::OnceLock;

/// The controller linked into this test, with its modelDescription.xml.
pub fn fmu() -> Fmu {
    static FMU: OnceLock<Fmu> = OnceLock::new();
    FMU.get_or_init(|| {
        let xml = hydroarm_controller::model_description().unwrap();
        Fmu::from_static(static_functions!(hydroarm_controller::fmi2_abi), &xml).unwrap()
    })
    .clone()
}

pub fn vr(name: &str) -> u32 {
    fmu().vr(name)
}

/// Instantiated ("controller", debug logging on), experiment set up (t = 0, no stop time), in
/// initialization mode.
pub fn init_mode() -> Instance {
    let f = fmu().instantiate("controller", true).unwrap();
    assert_eq!(f.setup_experiment(None, 0.0, None), fmi2OK);
    assert_eq!(f.enter_initialization_mode(), fmi2OK);
    f
}

/// Initialised with the defaults (method afsmc).
pub fn ready() -> Instance {
    let f = init_mode();
    f.exit_init();
    f
}

/// Initialised with `method` (enumeration code).
pub fn with_method(code: i32) -> Instance {
    let f = init_mode();
    assert_eq!(f.put_int("method", code), fmi2OK, "{:?}", f.messages());
    f.exit_init();
    f
}

/// The test's reads and writes of controller variables by name (each one call, asserting
/// fmi2OK unless it returns the status; `put` for a set, as `Instance::set` is the harness's).
pub trait ControllerCalls {
    fn exit_init(&self);
    fn step_from(&self, t: f64, h: f64) -> fmi2Status;
    /// The Real of value reference `vr`.
    fn real_at(&self, vr: u32) -> f64;
    fn real(&self, name: &str) -> f64 {
        self.real_at(vr(name))
    }
    /// `base[1]..base[7]` in one fmi2GetReal.
    fn real7(&self, base: &str) -> Vec7;
    fn int(&self, name: &str) -> i32;
    fn put(&self, name: &str, v: f64) -> fmi2Status;
    fn put_ok(&self, name: &str, v: f64);
    fn put_int(&self, name: &str, v: i32) -> fmi2Status;
    /// The inputs q, dq in one fmi2SetReal.
    fn set_inputs(&self, q: &Vec7, dq: &Vec7);
    /// The last error message (category logStatusError).
    fn error(&self) -> String;
}

impl ControllerCalls for Instance {
    fn exit_init(&self) {
        assert_eq!(self.exit_initialization_mode(), fmi2OK, "{:?}", self.messages());
    }
    fn step_from(&self, t: f64, h: f64) -> fmi2Status {
        self.do_step(t, h, true)
    }
    fn real_at(&self, r: u32) -> f64 {
        let mut v = [f64::NAN];
        assert_eq!(self.get_real(&[r], &mut v), fmi2OK, "vr {r}: {:?}", self.messages());
        v[0]
    }
    fn real7(&self, base: &str) -> Vec7 {
        let vrs: [u32; N] = self.vrs(base);
        let mut v = [f64::NAN; N];
        assert_eq!(self.get_real(&vrs, &mut v), fmi2OK, "{:?}", self.messages());
        Vec7::from(v)
    }
    fn int(&self, name: &str) -> i32 {
        let mut v = [-1];
        assert_eq!(self.get_integer(&[vr(name)], &mut v), fmi2OK);
        v[0]
    }
    fn put(&self, name: &str, v: f64) -> fmi2Status {
        self.set_real(&[vr(name)], &[v])
    }
    fn put_ok(&self, name: &str, v: f64) {
        assert_eq!(self.put(name, v), fmi2OK, "set {name} = {v}: {:?}", self.messages());
    }
    fn put_int(&self, name: &str, v: i32) -> fmi2Status {
        self.set_integer(&[vr(name)], &[v])
    }
    fn set_inputs(&self, q: &Vec7, dq: &Vec7) {
        let (qv, dqv): ([u32; N], [u32; N]) = (self.vrs("q"), self.vrs("dq"));
        let vrs: [u32; 2 * N] = core::array::from_fn(|k| if k < N { qv[k] } else { dqv[k - N] });
        let vals: [f64; 2 * N] = core::array::from_fn(|k| if k < N { q[k] } else { dq[k - N] });
        assert_eq!(self.set_real(&vrs, &vals), fmi2OK, "{:?}", self.messages());
    }
    fn error(&self) -> String {
        let e = self.last_error().unwrap_or_else(|| panic!("no error logged: {:?}", self.messages()));
        assert_eq!(e.category, "logStatusError");
        e.message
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
pub fn run_with_plant(f: &Instance, cfg: &ClosedLoopConfig) -> FmuRun {
    let n = (cfg.t_end / cfg.h).round() as usize;
    let mut state = cfg.initial;
    let mut run = FmuRun::default();
    for k in 0..=n {
        let t = k as f64 * cfg.h;
        f.set_inputs(&state.q, &state.dq);
        let tau = f.real7("tau");
        let e = f.real7("e");
        if is_sample_instant(k, cfg.h) && t <= cfg.t_metrics_end + 1e-9 {
            run.paper.add(&e, &tau);
        }
        if t >= cfg.t_stats_from - 1e-12 {
            run.error.add(&e);
        }
        run.tau.push(tau);
        run.e.push(e);
        run.q_d.push(f.real7("q_d"));
        run.f_obs.push(f.real7("F_obs"));
        if k == n {
            break;
        }
        let inputs = PlantInputs { tau, cylinder_force: [0.0; 5], tau_ext: cfg.disturbance.at(t) };
        plant::advance(&cfg.plant_model, &cfg.plant_cfg, &mut state, &inputs, cfg.h).unwrap();
        assert_eq!(f.step_from(t, cfg.h), fmi2OK, "t = {t}: {:?}", f.messages().last());
    }
    run
}

/// Bit patterns of a series.
pub fn bits(v: &[Vec7]) -> Vec<[u64; N]> {
    v.iter().map(|x| core::array::from_fn(|i| x[i].to_bits())).collect()
}
