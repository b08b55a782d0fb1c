//! The plant driven through its real exported C functions (`hydroarm_plant::fmi2_abi`), with a
//! recording logger, plus the library's own in-process simulation to compare against.
#![allow(dead_code, clippy::missing_safety_doc)]
use hydroarm_fmi_export::testing::{callbacks, Log};
use hydroarm_fmi_export::types::*;
use hydroarm_model::plant::{self, PlantConfig, PlantInputs, PlantState};
use hydroarm_model::{params, Model, Vec7, N};
use hydroarm_plant::fmi2_abi::*;
use hydroarm_plant::vr;
use std::ffi::CString;
use std::ptr::null;

pub struct Fmu {
    pub c: fmi2Component,
    pub log: Box<Log>,
    _cb: Box<fmi2CallbackFunctions>,
    pub t: f64,
}

pub fn guid() -> CString {
    CString::new(hydroarm_fmi_export::description::guid::<hydroarm_plant::Plant>().unwrap()).unwrap()
}

impl Fmu {
    /// Instantiated, experiment set up (t = 0, no stop time), in initialization mode.
    pub fn init_mode() -> Fmu {
        let log: Box<Log> = Box::default();
        let cb = callbacks(&log);
        let g = guid();
        let c = unsafe { fmi2Instantiate(c"plant".as_ptr(), fmi2CoSimulation, g.as_ptr(), null(), &*cb, 0, 1) };
        assert!(!c.is_null());
        let f = Fmu {
            c,
            log,
            _cb: cb,
            t: 0.0,
        };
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
    /// Initialised with the defaults.
    pub fn ready() -> Fmu {
        let f = Fmu::init_mode();
        f.exit_init();
        f
    }
    pub fn step(&mut self, h: f64) -> fmi2Status {
        let s = unsafe { fmi2DoStep(self.c, self.t, h, 1) };
        if s == fmi2OK || s == fmi2Warning {
            self.t += h;
        }
        s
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
        Vec7::from_fn(|i, _| self.get(base + i as u32))
    }
    pub fn get_bool(&self, r: u32) -> bool {
        let mut v = -1;
        assert_eq!(unsafe { fmi2GetBoolean(self.c, &r, 1, &mut v) }, fmi2OK);
        v != 0
    }
    pub fn set(&self, r: u32, v: f64) -> fmi2Status {
        unsafe { fmi2SetReal(self.c, &r, 1, &v) }
    }
    pub fn set_ok(&self, r: u32, v: f64) {
        assert_eq!(self.set(r, v), fmi2OK, "set vr {r} = {v}: {:?}", self.messages());
    }
    pub fn set7(&self, base: u32, v: &Vec7) {
        for i in 0..N {
            self.set_ok(base + i as u32, v[i]);
        }
    }
    pub fn set_bool(&self, r: u32, v: bool) {
        let x = v as fmi2Boolean;
        assert_eq!(unsafe { fmi2SetBoolean(self.c, &r, 1, &x) }, fmi2OK);
    }
    pub fn messages(&self) -> Vec<(fmi2Status, String, String)> {
        self.log.lock().unwrap().clone()
    }
    pub fn warnings(&self) -> Vec<String> {
        self.messages()
            .into_iter()
            .filter(|m| m.0 == fmi2Warning)
            .inspect(|m| assert_eq!(m.1, "logStatusWarning"))
            .map(|m| m.2)
            .collect()
    }
    pub fn last_error(&self) -> String {
        let m = self.messages();
        m.iter()
            .rev()
            .find(|x| x.0 == fmi2Error)
            .map(|x| x.2.clone())
            .unwrap_or_else(|| panic!("no error logged: {m:?}"))
    }
    pub fn q(&self) -> Vec7 {
        self.get7(vr::Q)
    }
    pub fn dq(&self) -> Vec7 {
        self.get7(vr::DQ)
    }
}

impl Drop for Fmu {
    fn drop(&mut self) {
        unsafe { fmi2FreeInstance(self.c) };
    }
}

/// The library's own simulation: the plant of `Model::paper()` with `cfg`, from waypoint 1 at
/// rest, `n` steps of `h` with the inputs held.
pub struct Reference {
    pub model: Model,
    pub cfg: PlantConfig,
    pub state: PlantState,
    pub inputs: PlantInputs,
}

impl Reference {
    pub fn new(cfg: PlantConfig) -> Self {
        let model = Model::paper().with_uncertainty(0.0, 1.0).unwrap();
        Reference {
            model,
            cfg,
            state: PlantState::at_rest(params::paper_waypoints()[0]),
            inputs: PlantInputs::default(),
        }
    }
    pub fn step(&mut self, h: f64) {
        plant::advance(&self.model, &self.cfg, &mut self.state, &self.inputs, h).unwrap();
    }
}

pub fn max_abs(v: &Vec7) -> f64 {
    v.amax()
}
