//! The plant driven through its real exported C functions (linked in, called through
//! `hydroarm-fmi-host`; variables by name, as a master sees them), plus the library's own
//! in-process simulation to compare against.
#![allow(dead_code)]
use hydroarm_fmi_export::types::*;
use hydroarm_fmi_host::{static_functions, Fmu, Instance};
use hydroarm_model::plant::{self, PlantConfig, PlantInputs, PlantState};
use hydroarm_model::{params, Model, Vec7, N};
use std::sync::OnceLock;

/// The plant linked into this test, with its modelDescription.xml.
pub fn fmu() -> Fmu {
    static FMU: OnceLock<Fmu> = OnceLock::new();
    FMU.get_or_init(|| {
        let xml = hydroarm_plant::model_description().unwrap();
        Fmu::from_static(static_functions!(hydroarm_plant::fmi2_abi), &xml).unwrap()
    })
    .clone()
}

pub fn vr(name: &str) -> u32 {
    fmu().vr(name)
}

/// Instantiated ("plant", debug logging on), experiment set up (t = 0, no stop time), in
/// initialization mode.
pub fn init_mode() -> Instance {
    let f = fmu().instantiate("plant", true).unwrap();
    assert_eq!(f.setup_experiment(None, 0.0, None), fmi2OK);
    assert_eq!(f.enter_initialization_mode(), fmi2OK);
    f
}

/// Initialised with the defaults.
pub fn ready() -> Instance {
    let f = init_mode();
    f.exit_init();
    f
}

/// The test's reads and writes of plant variables by name (each one call, asserting fmi2OK
/// unless it returns the status; `put` for a set, as `Instance::set` is the harness's own).
pub trait PlantCalls {
    fn exit_init(&self);
    fn real(&self, name: &str) -> f64;
    /// `base[1]..base[7]`, one fmi2GetReal each.
    fn real7(&self, base: &str) -> Vec7;
    fn boolean(&self, name: &str) -> bool;
    fn put(&self, name: &str, v: f64) -> fmi2Status;
    fn put_ok(&self, name: &str, v: f64);
    /// `base[1]..base[7]`, one fmi2SetReal each.
    fn put7(&self, base: &str, v: &Vec7);
    fn put_bool(&self, name: &str, v: bool);
    /// The messages of status fmi2Warning (category logStatusWarning).
    fn warnings(&self) -> Vec<String>;
    /// The messages of the entries into an end stop, of status fmi2OK (category logEvents)
    /// unless `stop_warning` is set (then the warnings).
    fn stop_events(&self) -> Vec<String>;
    fn error(&self) -> String;
    fn q(&self) -> Vec7 {
        self.real7("q")
    }
    fn dq(&self) -> Vec7 {
        self.real7("dq")
    }
}

impl PlantCalls for Instance {
    fn exit_init(&self) {
        assert_eq!(self.exit_initialization_mode(), fmi2OK, "{:?}", self.messages());
    }
    fn real(&self, name: &str) -> f64 {
        let mut v = [f64::NAN];
        assert_eq!(self.get_real(&[vr(name)], &mut v), fmi2OK, "{name}: {:?}", self.messages());
        v[0]
    }
    fn real7(&self, base: &str) -> Vec7 {
        Vec7::from_fn(|i, _| self.real(&format!("{base}[{}]", i + 1)))
    }
    fn boolean(&self, name: &str) -> bool {
        let mut v = [-1];
        assert_eq!(self.get_boolean(&[vr(name)], &mut v), fmi2OK);
        v[0] != 0
    }
    fn put(&self, name: &str, v: f64) -> fmi2Status {
        self.set_real(&[vr(name)], &[v])
    }
    fn put_ok(&self, name: &str, v: f64) {
        assert_eq!(self.put(name, v), fmi2OK, "set {name} = {v}: {:?}", self.messages());
    }
    fn put7(&self, base: &str, v: &Vec7) {
        for i in 0..N {
            self.put_ok(&format!("{base}[{}]", i + 1), v[i]);
        }
    }
    fn put_bool(&self, name: &str, v: bool) {
        assert_eq!(self.set_boolean(&[vr(name)], &[fmi2Boolean::from(v)]), fmi2OK);
    }
    fn warnings(&self) -> Vec<String> {
        self.messages()
            .into_iter()
            .filter(|m| m.status == fmi2Warning)
            .inspect(|m| assert_eq!(m.category, "logStatusWarning"))
            .map(|m| m.message)
            .collect()
    }
    fn stop_events(&self) -> Vec<String> {
        self.messages()
            .into_iter()
            .filter(|m| m.status == fmi2OK && m.message.contains(" end stop at t = "))
            .inspect(|m| assert_eq!(m.category, "logEvents"))
            .map(|m| m.message)
            .collect()
    }
    fn error(&self) -> String {
        self.last_error().map(|m| m.message).unwrap_or_else(|| panic!("no error logged: {:?}", self.messages()))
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
