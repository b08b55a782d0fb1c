//! The FMU fuzz targets' shared part: an input's bytes decode into FMI calls ([`ops`]), which
//! [`run`] makes through the exported C functions of one FMU (its [`Fmi2Functions`], linked
//! in) on up to two instances, checking after every call the invariants of issue 20:
//!
//! - every status is one the standard allows for that call in the state the instance is in
//!   ([`machine`], tracked from the answers); a call with a NULL component is fmi2Error;
//! - every Real returned with fmi2OK is finite; every String returned with fmi2OK is readable;
//! - no call takes longer than [`CALL_LIMIT`] (the decoder's steps are bounded by the FMU's
//!   own bound, which the driver lowers through the target's [`Target::work_cap`]);
//! - fmi2Instantiate returns an instance exactly when its arguments are valid;
//! - every instance and FMU state is freed at the end (after an error too), so a leak or a use
//!   after free is AddressSanitizer's / LeakSanitizer's report. A panic is a crash: libFuzzer
//!   aborts on it, and the FMUs must not panic even where they would catch it.
#![allow(clippy::missing_safety_doc)]
pub mod machine;
pub mod ops;

use hydroarm_fmi_export::types::*;
use hydroarm_fmi_host::{
    allocate_memory, as_callback_logger, free_memory, BaseType, Causality, Fmi2Functions, ModelDescription, Variability,
};
use machine::{after, Call, State, States};
use ops::{Bytes, Len, MeArray, Op, Str, Time, Ty, Value, Vr};
use std::cell::Cell;
use std::ffi::{c_char, c_void, CStr, CString};
use std::ptr::{null, null_mut};
use std::time::{Duration, Instant};

/// The longest any one call may take (s): far above what the bounded work of a call costs
/// under AddressSanitizer, far below a hang.
pub const CALL_LIMIT: Duration = Duration::from_secs(1);
/// Calls per input at most.
pub const MAX_CALLS: usize = 64;

/// The value references of one base type: all, the inputs, the tunable parameters.
#[derive(Debug, Default, Clone)]
struct Vrs {
    all: Vec<u32>,
    inputs: Vec<u32>,
    tunable: Vec<u32>,
}

/// The ten Model Exchange functions of an FMU that declares it (fmi2Functions.h; fmi-host's
/// [`Fmi2Functions`] holds the common and Co-Simulation ones).
#[allow(non_snake_case)]
#[derive(Clone, Copy)]
pub struct MeFunctions {
    pub fmi2EnterEventMode: unsafe extern "C" fn(fmi2Component) -> fmi2Status,
    pub fmi2NewDiscreteStates: unsafe extern "C" fn(fmi2Component, *mut fmi2EventInfo) -> fmi2Status,
    pub fmi2EnterContinuousTimeMode: unsafe extern "C" fn(fmi2Component) -> fmi2Status,
    pub fmi2CompletedIntegratorStep:
        unsafe extern "C" fn(fmi2Component, fmi2Boolean, *mut fmi2Boolean, *mut fmi2Boolean) -> fmi2Status,
    pub fmi2SetTime: unsafe extern "C" fn(fmi2Component, fmi2Real) -> fmi2Status,
    pub fmi2SetContinuousStates: unsafe extern "C" fn(fmi2Component, *const fmi2Real, usize) -> fmi2Status,
    pub fmi2GetDerivatives: MeArrayFn,
    pub fmi2GetEventIndicators: MeArrayFn,
    pub fmi2GetContinuousStates: MeArrayFn,
    pub fmi2GetNominalsOfContinuousStates: MeArrayFn,
}
pub type MeArrayFn = unsafe extern "C" fn(fmi2Component, *mut fmi2Real, usize) -> fmi2Status;

/// The [`MeFunctions`] of the module that holds an FMU crate's Model Exchange symbols.
#[macro_export]
macro_rules! me_functions {
    ($($module:ident)::+) => {
        $crate::MeFunctions {
            fmi2EnterEventMode: $($module)::+::fmi2EnterEventMode,
            fmi2NewDiscreteStates: $($module)::+::fmi2NewDiscreteStates,
            fmi2EnterContinuousTimeMode: $($module)::+::fmi2EnterContinuousTimeMode,
            fmi2CompletedIntegratorStep: $($module)::+::fmi2CompletedIntegratorStep,
            fmi2SetTime: $($module)::+::fmi2SetTime,
            fmi2SetContinuousStates: $($module)::+::fmi2SetContinuousStates,
            fmi2GetDerivatives: $($module)::+::fmi2GetDerivatives,
            fmi2GetEventIndicators: $($module)::+::fmi2GetEventIndicators,
            fmi2GetContinuousStates: $($module)::+::fmi2GetContinuousStates,
            fmi2GetNominalsOfContinuousStates: $($module)::+::fmi2GetNominalsOfContinuousStates,
        }
    };
}

/// One FMU as the fuzzer sees it: its functions, GUID, variables and log categories.
pub struct Target {
    f: Fmi2Functions,
    /// Its Model Exchange functions (`None`: it exports none, and the decoder's ME calls are
    /// skipped; fmi2Instantiate of fmi2ModelExchange must then fail).
    me: Option<MeFunctions>,
    guid: CString,
    real: Vrs,
    integer: Vrs,
    boolean: Vrs,
    string: Vrs,
    categories: Vec<CString>,
    /// An Integer parameter that bounds a step's work and the largest value the driver leaves
    /// in it before a doStep (the plant's `max_substeps`): the fuzzer may pass any step size,
    /// the FMU's bound keeps the call short.
    work_cap: Option<(u32, i32)>,
    /// The FMU declares Model Exchange (fmi2Instantiate must accept fmi2ModelExchange).
    model_exchange: bool,
    /// Model Exchange: the number of continuous states (nx) and of event indicators (ni).
    nx: usize,
    ni: usize,
}

/// nx (the `Unknown`s of `Derivatives`) and ni (`numberOfEventIndicators`) of a
/// modelDescription.xml (fmi-host's description reads the CoSimulation part only).
fn me_sizes(xml: &str) -> (usize, usize) {
    let nx = xml
        .split_once("<Derivatives>")
        .and_then(|(_, rest)| rest.split_once("</Derivatives>"))
        .map_or(0, |(d, _)| d.matches("<Unknown ").count());
    let ni = xml
        .split_once("numberOfEventIndicators=\"")
        .and_then(|(_, rest)| rest.split('"').next())
        .map_or(0, |n| n.parse().expect("numberOfEventIndicators is a number"));
    (nx, ni)
}

impl Target {
    /// From the FMU's functions and modelDescription.xml; `work_cap`: (variable name, cap).
    pub fn new(f: Fmi2Functions, xml: &str, work_cap: Option<(&str, i32)>) -> Target {
        let md = ModelDescription::parse(xml).expect("the FMU's own modelDescription parses");
        let of = |t: BaseType| {
            let vars = md
                .variables
                .iter()
                .filter(|v| v.base_type == t || (t == BaseType::Integer && v.base_type == BaseType::Enumeration));
            let mut r = Vrs::default();
            for v in vars {
                r.all.push(v.value_reference);
                if v.causality == Causality::Input {
                    r.inputs.push(v.value_reference);
                }
                if v.causality == Causality::Parameter && v.variability == Variability::Tunable {
                    r.tunable.push(v.value_reference);
                }
            }
            r
        };
        let categories =
            hydroarm_fmi_export::logging::CATEGORIES.iter().map(|(c, _)| CString::new(*c).unwrap()).collect();
        let cap = work_cap.map(|(name, cap)| {
            let v = md.variables.iter().find(|v| v.name == name).expect("the work-cap variable exists");
            (v.value_reference, cap)
        });
        Target {
            f,
            me: None,
            guid: CString::new(md.guid.clone()).unwrap(),
            real: of(BaseType::Real),
            integer: of(BaseType::Integer),
            boolean: of(BaseType::Boolean),
            string: of(BaseType::String),
            categories,
            work_cap: cap,
            // (fmi-host's description reads the CoSimulation element only.)
            model_exchange: xml.contains("<ModelExchange "),
            nx: me_sizes(xml).0,
            ni: me_sizes(xml).1,
        }
    }

    /// With the FMU's Model Exchange functions (an FMU whose modelDescription declares it).
    pub fn with_model_exchange(mut self, me: MeFunctions) -> Target {
        assert!(self.model_exchange, "Model Exchange functions for an FMU that does not declare it");
        self.me = Some(me);
        self
    }

    fn vrs(&self, ty: Ty) -> &Vrs {
        match ty {
            Ty::Real => &self.real,
            Ty::Integer => &self.integer,
            Ty::Boolean => &self.boolean,
            Ty::String => &self.string,
        }
    }

    /// The value reference `v` stands for among the variables of `ty`.
    fn resolve(&self, ty: Ty, v: Vr) -> u32 {
        let l = self.vrs(ty);
        let pick = |list: &Vec<u32>, i: u8| {
            let list = if list.is_empty() { &l.all } else { list };
            if list.is_empty() {
                u32::MAX
            } else {
                list[i as usize % list.len()]
            }
        };
        match v {
            Vr::Any(i) => pick(&l.all, i),
            Vr::Input(i) => pick(&l.inputs, i),
            Vr::Tunable(i) => pick(&l.tunable, i),
            Vr::Raw(x) => x,
        }
    }
}

/// What the logger of an instance counts (its componentEnvironment).
#[derive(Default)]
struct Env {
    messages: Cell<usize>,
}

/// The host's logger, called by the FMU as `(env, name, status, category, "%s", message)`:
/// reads every string it is given (so a dangling one is AddressSanitizer's report) and counts
/// the messages, printing them under [`trace`]; [`hydroarm_fmi_host::as_callback_logger`]
/// makes it an `fmi2CallbackLogger`.
unsafe extern "C" fn record(
    env: fmi2ComponentEnvironment,
    name: fmi2String,
    status: fmi2Status,
    category: fmi2String,
    format: fmi2String,
    first: *const c_char,
) {
    let text = |p: *const c_char| {
        if p.is_null() {
            "(NULL)".into()
        } else {
            unsafe { CStr::from_ptr(p) }.to_string_lossy()
        }
    };
    let (name, category) = (text(name), text(category));
    let message = if !format.is_null() && unsafe { CStr::from_ptr(format) }.to_bytes() == b"%s" {
        text(first)
    } else {
        text(format)
    };
    if trace() {
        eprintln!("  log {name} [{category}] {status}: {message}");
    }
    if !env.is_null() {
        let e = unsafe { &*(env as *const Env) };
        e.messages.set(e.messages.get() + 1);
    }
}

/// A saved FMU state and what the driver knows of it.
#[derive(Clone, Copy)]
struct Saved {
    ptr: fmi2FMUstate,
    /// The machine states it restores.
    restores: States,
    time: f64,
}

/// One instance slot: the component, its logger's environment, its FMU states, the states
/// the machine may be in, the time the next doStep starts at.
struct Slot {
    c: fmi2Component,
    /// The logger's environment (the instance points to it until it is freed).
    _env: Box<Env>,
    _callbacks: Box<fmi2CallbackFunctions>,
    states: [Option<Saved>; 4],
    machine: States,
    time: f64,
    /// Instantiated for Model Exchange (the machine is that interface's).
    me: bool,
}

/// A C string argument (NULL, or owned bytes with their NUL).
fn c_string(s: Str) -> Option<CString> {
    s.bytes().map(|b| CString::new(b).unwrap())
}

fn ptr_of(s: &Option<CString>) -> *const c_char {
    s.as_ref().map_or(null(), |s| s.as_ptr())
}

/// The time a call took, checked against [`CALL_LIMIT`].
macro_rules! timed {
    ($what:expr, $e:expr) => {{
        let t0 = Instant::now();
        let r = $e;
        let took = t0.elapsed();
        assert!(took <= CALL_LIMIT, "{:?} took {took:?} (limit {CALL_LIMIT:?})", $what);
        r
    }};
}

/// `HYDROARM_FUZZ_TRACE=1`: every call's answer and every message the FMU logs, on stderr
/// (to read what an input does: the target binary with the input file as its argument).
fn trace() -> bool {
    static ON: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
    *ON.get_or_init(|| std::env::var_os("HYDROARM_FUZZ_TRACE").is_some_and(|v| v == "1"))
}

/// A fuzz run on one target.
pub struct Run<'a> {
    t: &'a Target,
    slots: [Option<Slot>; 2],
}

impl<'a> Run<'a> {
    pub fn new(t: &'a Target) -> Self {
        Run { t, slots: [None, None] }
    }

    fn component(&self, slot: u8) -> fmi2Component {
        self.slots[slot as usize].as_ref().map_or(null_mut(), |s| s.c)
    }

    /// Check `status` of `call` on `slot` against the machine and advance it; `restored`:
    /// the states a successful fmi2SetFMUstate restores.
    fn answer(&mut self, slot: u8, call: Call, status: fmi2Status, restored: States) {
        if trace() {
            eprintln!("slot {slot}: {call:?} -> {status}");
        }
        let Some(s) = self.slots[slot as usize].as_mut() else {
            assert_eq!(status, fmi2Error, "{call:?} with a NULL component answered {status}");
            return;
        };
        let next = after(call, s.machine, status as i32, restored, s.me);
        assert!(
            !next.is_empty(),
            "{call:?} answered {status} in a state of {:?}",
            s.machine.iter().collect::<Vec<_>>()
        );
        s.machine = next;
    }

    /// Run the calls of `bytes`, then free everything.
    pub fn input(t: &'a Target, bytes: &[u8]) {
        let mut run = Run::new(t);
        for op in ops::decode(bytes, MAX_CALLS) {
            run.op(&op);
        }
        run.free_all();
    }

    fn free_all(&mut self) {
        for slot in 0..2 {
            self.free_instance(slot);
        }
    }

    /// Free the FMU states of `slot` (as a host must before freeing the instance), then it.
    fn free_instance(&mut self, slot: u8) {
        for k in 0..4 {
            self.free_state(slot, k, false);
        }
        if let Some(s) = self.slots[slot as usize].take() {
            timed!("fmi2FreeInstance", unsafe { (self.t.f.fmi2FreeInstance)(s.c) });
            drop(s);
        } else {
            timed!("fmi2FreeInstance(NULL)", unsafe { (self.t.f.fmi2FreeInstance)(null_mut()) });
        }
    }

    fn free_state(&mut self, slot: u8, k: u8, null: bool) {
        let c = self.component(slot);
        let f = self.t.f.fmi2FreeFMUstate;
        if null {
            let st = timed!("fmi2FreeFMUstate(NULL)", unsafe { f(c, null_mut()) });
            self.answer(slot, Call::FreeFMUstate, st, States::ANY);
            return;
        }
        let Some(s) = self.slots[slot as usize].as_mut() else { return };
        let Some(saved) = s.states[k as usize] else { return };
        let mut p = saved.ptr;
        let st = timed!("fmi2FreeFMUstate", unsafe { f(c, &mut p) });
        self.answer(slot, Call::FreeFMUstate, st, States::ANY);
        if st == fmi2OK {
            assert!(p.is_null(), "fmi2FreeFMUstate returned fmi2OK without setting the state to NULL");
            self.slots[slot as usize].as_mut().unwrap().states[k as usize] = None;
        }
    }

    /// fmi2SerializedFMUstateSize + fmi2SerializeFMUstate of state `k` (bytes on fmi2OK).
    fn serialize(&mut self, slot: u8, k: Option<u8>, delta: i8, null_size: bool, null_bytes: bool) -> Option<Vec<u8>> {
        let c = self.component(slot);
        let ptr = self.saved(slot, k).map_or(null_mut(), |s| s.ptr);
        let mut size = usize::MAX;
        let p_size: *mut usize = if null_size { null_mut() } else { &mut size };
        let st = timed!("fmi2SerializedFMUstateSize", unsafe { (self.t.f.fmi2SerializedFMUstateSize)(c, ptr, p_size) });
        self.answer(slot, Call::SerializedFMUstateSize, st, States::ANY);
        if st != fmi2OK {
            return None;
        }
        assert!(!null_size && size < 1 << 24, "fmi2SerializedFMUstateSize: fmi2OK with size {size}");
        let n = (size as isize + delta as isize).max(0) as usize;
        let mut buf = vec![0u8; n];
        let p_buf = if null_bytes { null_mut() } else { buf.as_mut_ptr() as *mut fmi2Byte };
        let st = timed!("fmi2SerializeFMUstate", unsafe { (self.t.f.fmi2SerializeFMUstate)(c, ptr, p_buf, n) });
        self.answer(slot, Call::SerializeFMUstate, st, States::ANY);
        if st == fmi2OK {
            assert!(
                n == size && !null_bytes,
                "fmi2SerializeFMUstate: fmi2OK for {n} bytes into {p_buf:?} (size {size})"
            );
            return Some(buf);
        }
        None
    }

    fn saved(&self, slot: u8, k: Option<u8>) -> Option<Saved> {
        self.slots[slot as usize].as_ref().and_then(|s| s.states[k? as usize])
    }

    /// Lower the target's work-bounding parameter to its cap if the instance may step.
    fn cap_work(&mut self, slot: u8) {
        let Some((vr, cap)) = self.t.work_cap else { return };
        if !self.slots[slot as usize].as_ref().is_some_and(|s| s.machine.has(State::StepComplete)) {
            return;
        }
        let c = self.component(slot);
        let mut v = [0i32];
        let st = timed!("fmi2GetInteger (cap)", unsafe { (self.t.f.fmi2GetInteger)(c, &vr, 1, v.as_mut_ptr()) });
        self.answer(slot, Call::Get, st, States::ANY);
        if st == fmi2OK && v[0] > cap {
            let st = timed!("fmi2SetInteger (cap)", unsafe { (self.t.f.fmi2SetInteger)(c, &vr, 1, &cap) });
            self.answer(slot, Call::SetDiscrete, st, States::ANY);
        }
    }

    /// One call and its checks.
    pub fn op(&mut self, op: &Op) {
        let f = self.t.f;
        let me = self.t.me;
        match op {
            Op::Instantiate { slot, name, fmu_type, guid, callbacks, logging } => {
                self.free_instance(*slot);
                let name_s = c_string(*name);
                let guid_s = match guid {
                    Str::Text => Some(self.t.guid.clone()),
                    g => c_string(*g),
                };
                let env = Box::new(Env::default());
                let cb = Box::new(fmi2CallbackFunctions {
                    logger: if *callbacks == 2 { None } else { as_callback_logger(record) },
                    allocateMemory: Some(allocate_memory),
                    freeMemory: Some(free_memory),
                    stepFinished: None,
                    componentEnvironment: if *callbacks == 3 { null_mut() } else { &*env as *const Env as *mut c_void },
                });
                let p_cb: *const fmi2CallbackFunctions = if *callbacks == 1 { null() } else { &*cb };
                let c = timed!("fmi2Instantiate", unsafe {
                    (f.fmi2Instantiate)(
                        ptr_of(&name_s),
                        *fmu_type as fmi2Type,
                        ptr_of(&guid_s),
                        c"file:///tmp/hydroarm-fuzz".as_ptr(),
                        p_cb,
                        0,
                        *logging as fmi2Boolean,
                    )
                });
                let name_ok = matches!(name, Str::Text | Str::Long);
                // fmi2ModelExchange (0) where the FMU declares it, fmi2CoSimulation (1).
                let me = *fmu_type == 0 && self.t.me.is_some();
                let type_ok = *fmu_type == 1 || me;
                let valid = name_ok && type_ok && *guid == Str::Text && matches!(callbacks, 0 | 3);
                let forbidden = !type_ok || *guid != Str::Text || *callbacks == 1 || *callbacks == 2;
                if c.is_null() {
                    assert!(!valid, "fmi2Instantiate refused valid arguments");
                } else {
                    assert!(!forbidden, "fmi2Instantiate accepted {op:?}");
                    self.slots[*slot as usize] = Some(Slot {
                        c,
                        _env: env,
                        _callbacks: cb,
                        states: [None; 4],
                        machine: States::one(State::Instantiated),
                        time: 0.0,
                        me,
                    });
                }
            }
            Op::FreeInstance { slot } => self.free_instance(*slot),
            Op::SetupExperiment { slot, tolerance, start, stop } => {
                let c = self.component(*slot);
                let st = timed!(op, unsafe {
                    (f.fmi2SetupExperiment)(
                        c,
                        tolerance.is_some() as fmi2Boolean,
                        tolerance.unwrap_or(0.0),
                        *start,
                        stop.is_some() as fmi2Boolean,
                        stop.unwrap_or(0.0),
                    )
                });
                self.answer(*slot, Call::SetupExperiment, st, States::ANY);
                if st == fmi2OK {
                    self.slots[*slot as usize].as_mut().unwrap().time = *start;
                }
            }
            Op::EnterInitializationMode { slot } => {
                let st = timed!(op, unsafe { (f.fmi2EnterInitializationMode)(self.component(*slot)) });
                self.answer(*slot, Call::EnterInitializationMode, st, States::ANY);
            }
            Op::ExitInitializationMode { slot } => {
                let st = timed!(op, unsafe { (f.fmi2ExitInitializationMode)(self.component(*slot)) });
                self.answer(*slot, Call::ExitInitializationMode, st, States::ANY);
            }
            Op::Terminate { slot } => {
                let st = timed!(op, unsafe { (f.fmi2Terminate)(self.component(*slot)) });
                self.answer(*slot, Call::Terminate, st, States::ANY);
            }
            Op::Reset { slot } => {
                let st = timed!(op, unsafe { (f.fmi2Reset)(self.component(*slot)) });
                self.answer(*slot, Call::Reset, st, States::ANY);
                if st == fmi2OK {
                    self.slots[*slot as usize].as_mut().unwrap().time = 0.0;
                }
            }
            Op::CancelStep { slot } => {
                let st = timed!(op, unsafe { (f.fmi2CancelStep)(self.component(*slot)) });
                self.answer(*slot, Call::CancelStep, st, States::ANY);
            }
            Op::Get { slot, ty, vrs, null_vrs, null_values } => self.get(*slot, *ty, vrs, *null_vrs, *null_values),
            Op::Set { slot, ty, vrs, values, null_vrs, null_values } => {
                self.set(*slot, *ty, vrs, values, *null_vrs, *null_values)
            }
            Op::DoStep { slot, time, h, no_prior } => {
                self.cap_work(*slot);
                let now = self.slots[*slot as usize].as_ref().map_or(0.0, |s| s.time);
                let t = match time {
                    Time::Current => now,
                    Time::Offset(dt) => now + dt,
                };
                let st = timed!(op, unsafe { (f.fmi2DoStep)(self.component(*slot), t, *h, *no_prior as fmi2Boolean) });
                self.answer(*slot, Call::DoStep, st, States::ANY);
                if st == fmi2OK || st == fmi2Warning {
                    self.slots[*slot as usize].as_mut().unwrap().time = t + h;
                }
            }
            Op::Status { slot, which, kind, null_value } => self.status(*slot, *which, *kind, *null_value),
            Op::GetFMUstate { slot, state, null } => {
                let c = self.component(*slot);
                let mut p = self.saved(*slot, Some(*state)).map_or(null_mut(), |s| s.ptr);
                let pp: *mut fmi2FMUstate = if *null { null_mut() } else { &mut p };
                let st = timed!(op, unsafe { (f.fmi2GetFMUstate)(c, pp) });
                let before = self.slots[*slot as usize].as_ref().map(|s| (s.machine, s.time));
                self.answer(*slot, Call::GetFMUstate, st, States::ANY);
                if st == fmi2OK {
                    assert!(!p.is_null(), "fmi2GetFMUstate: fmi2OK without a state");
                    let (restores, time) = before.unwrap();
                    self.slots[*slot as usize].as_mut().unwrap().states[*state as usize] =
                        Some(Saved { ptr: p, restores, time });
                }
            }
            Op::SetFMUstate { slot, state } => {
                let saved = self.saved(*slot, *state);
                let p = saved.map_or(null_mut(), |s| s.ptr);
                let st = timed!(op, unsafe { (f.fmi2SetFMUstate)(self.component(*slot), p) });
                if p.is_null() {
                    assert_ne!(st, fmi2OK, "fmi2SetFMUstate(NULL) answered fmi2OK");
                }
                self.answer(*slot, Call::SetFMUstate, st, saved.map_or(States::ANY, |s| s.restores));
                if st == fmi2OK {
                    self.slots[*slot as usize].as_mut().unwrap().time = saved.unwrap().time;
                }
            }
            Op::FreeFMUstate { slot, state, null } => self.free_state(*slot, *state, *null),
            Op::Serialize { slot, state, delta, null_size, null_bytes } => {
                self.serialize(*slot, *state, *delta, *null_size, *null_bytes);
            }
            Op::DeSerialize { slot, state, bytes, null_bytes, null_state } => {
                let (data, restores, time) = match bytes {
                    Bytes::Raw(b) => (b.clone(), States::ANY, None),
                    Bytes::Mutated { state: from, flips, keep } => {
                        let genuine = self.serialize(*slot, Some(*from), 0, false, false).unwrap_or_default();
                        let mut b = genuine.clone();
                        for &(at, x) in flips {
                            if !b.is_empty() {
                                let n = b.len();
                                b[at as usize % n] ^= x;
                            }
                        }
                        b.truncate(*keep as usize);
                        let saved = self.saved(*slot, Some(*from));
                        match saved {
                            Some(s) if b == genuine => (b, s.restores, Some(s.time)),
                            _ => (b, States::ANY, None),
                        }
                    }
                };
                let c = self.component(*slot);
                let mut p = self.saved(*slot, Some(*state)).map_or(null_mut(), |s| s.ptr);
                let pp: *mut fmi2FMUstate = if *null_state { null_mut() } else { &mut p };
                let bp = if *null_bytes { null() } else { data.as_ptr() as *const fmi2Byte };
                let st =
                    timed!("fmi2DeSerializeFMUstate", unsafe { (f.fmi2DeSerializeFMUstate)(c, bp, data.len(), pp) });
                self.answer(*slot, Call::DeSerializeFMUstate, st, States::ANY);
                if st == fmi2OK {
                    assert!(!p.is_null(), "fmi2DeSerializeFMUstate: fmi2OK without a state");
                    let s = self.slots[*slot as usize].as_mut().unwrap();
                    let time = time.unwrap_or(s.time);
                    s.states[*state as usize] = Some(Saved { ptr: p, restores, time });
                }
            }
            Op::SetDebugLogging { slot, on, categories, null: no_array } => {
                let names: Vec<CString> = categories
                    .iter()
                    .map(|&i| self.t.categories.get(i as usize).cloned().unwrap_or_else(|| c"logNothing".into()))
                    .collect();
                let ptrs: Vec<fmi2String> = names.iter().map(|s| s.as_ptr()).collect();
                let p = if *no_array { null() } else { ptrs.as_ptr() };
                let st = timed!(op, unsafe {
                    (f.fmi2SetDebugLogging)(self.component(*slot), *on as fmi2Boolean, ptrs.len(), p)
                });
                self.answer(*slot, Call::SetDebugLogging, st, States::ANY);
            }
            Op::DirectionalDerivative { slot, unknowns, knowns, seed } => {
                let u: Vec<u32> = unknowns.iter().map(|&v| self.t.resolve(Ty::Real, v)).collect();
                let k: Vec<u32> = knowns.iter().map(|&v| self.t.resolve(Ty::Real, v)).collect();
                let mut out = vec![f64::NAN; u.len()];
                let st = timed!(op, unsafe {
                    (f.fmi2GetDirectionalDerivative)(
                        self.component(*slot),
                        u.as_ptr(),
                        u.len(),
                        k.as_ptr(),
                        k.len(),
                        seed.as_ptr(),
                        out.as_mut_ptr(),
                    )
                });
                self.answer(*slot, Call::GetDirectionalDerivative, st, States::ANY);
                if st == fmi2OK {
                    assert!(out.iter().all(|x| x.is_finite()), "{op:?}: fmi2OK with {out:?}");
                }
            }
            Op::SetRealInputDerivatives { slot, vrs, orders, values } => {
                let v: Vec<u32> = vrs.iter().map(|&v| self.t.resolve(Ty::Real, v)).collect();
                let st = timed!(op, unsafe {
                    (f.fmi2SetRealInputDerivatives)(
                        self.component(*slot),
                        v.as_ptr(),
                        v.len(),
                        orders.as_ptr(),
                        values.as_ptr(),
                    )
                });
                self.answer(*slot, Call::SetRealInputDerivatives, st, States::ANY);
            }
            Op::GetRealOutputDerivatives { slot, vrs, orders } => {
                let v: Vec<u32> = vrs.iter().map(|&v| self.t.resolve(Ty::Real, v)).collect();
                let mut out = vec![f64::NAN; v.len()];
                let st = timed!(op, unsafe {
                    (f.fmi2GetRealOutputDerivatives)(
                        self.component(*slot),
                        v.as_ptr(),
                        v.len(),
                        orders.as_ptr(),
                        out.as_mut_ptr(),
                    )
                });
                self.answer(*slot, Call::GetRealOutputDerivatives, st, States::ANY);
                if st == fmi2OK {
                    assert!(out.iter().all(|x| x.is_finite()), "{op:?}: fmi2OK with {out:?}");
                }
            }
            _ if op.is_model_exchange() && self.t.me.is_none() => {}
            Op::SetTime { slot, time } => {
                self.set_time(*slot, *time);
            }
            Op::SetContinuousStates { slot, len, edits, null } => {
                let mut x = self.me_array(*slot, MeArray::ContinuousStates, *len, false).unwrap_or_default();
                x.resize(len.of(self.t.nx), 0.0);
                for &(at, v) in edits {
                    if !x.is_empty() {
                        let n = x.len();
                        x[at as usize % n] = v;
                    }
                }
                self.set_states(*slot, &x, *null);
            }
            Op::EnterEventMode { slot } => {
                let me = me.unwrap();
                let st = timed!(op, unsafe { (me.fmi2EnterEventMode)(self.component(*slot)) });
                self.answer(*slot, Call::EnterEventMode, st, States::ANY);
            }
            Op::NewDiscreteStates { slot, null } => {
                let mut info = fmi2EventInfo {
                    newDiscreteStatesNeeded: 7,
                    terminateSimulation: 7,
                    nominalsOfContinuousStatesChanged: 7,
                    valuesOfContinuousStatesChanged: 7,
                    nextEventTimeDefined: 7,
                    nextEventTime: f64::NAN,
                };
                let p: *mut fmi2EventInfo = if *null { null_mut() } else { &mut info };
                let me = me.unwrap();
                let st = timed!(op, unsafe { (me.fmi2NewDiscreteStates)(self.component(*slot), p) });
                self.answer(*slot, Call::NewDiscreteStates, st, States::ANY);
                if st == fmi2OK {
                    assert!(!*null, "fmi2NewDiscreteStates: fmi2OK with a NULL fmi2EventInfo");
                    let flags = [
                        info.newDiscreteStatesNeeded,
                        info.terminateSimulation,
                        info.nominalsOfContinuousStatesChanged,
                        info.valuesOfContinuousStatesChanged,
                        info.nextEventTimeDefined,
                    ];
                    assert!(flags.iter().all(|&b| b == 0 || b == 1), "fmi2NewDiscreteStates: flags {flags:?}");
                    assert!(
                        info.nextEventTimeDefined == 0 || info.nextEventTime.is_finite(),
                        "fmi2NewDiscreteStates: next event at {}",
                        info.nextEventTime
                    );
                }
            }
            Op::EnterContinuousTimeMode { slot } => {
                let me = me.unwrap();
                let st = timed!(op, unsafe { (me.fmi2EnterContinuousTimeMode)(self.component(*slot)) });
                self.answer(*slot, Call::EnterContinuousTimeMode, st, States::ANY);
            }
            Op::CompletedIntegratorStep { slot, no_prior, null } => self.completed(*slot, *no_prior, *null),
            Op::GetArray { slot, which, len, null } => {
                self.me_array(*slot, *which, *len, *null);
            }
            Op::EulerStep { slot, h } => {
                let x = self.me_array(*slot, MeArray::ContinuousStates, Len::Exact, false);
                let dx = self.me_array(*slot, MeArray::Derivatives, Len::Exact, false);
                if !self.set_time(*slot, Time::Offset(*h)) {
                    return;
                }
                if let (Some(x), Some(dx)) = (x, dx) {
                    let next: Vec<f64> = x.iter().zip(&dx).map(|(x, dx)| x + h * dx).collect();
                    if self.set_states(*slot, &next, false) {
                        self.completed(*slot, true, false);
                    }
                }
            }
            Op::VersionAndPlatform => {
                let (v, p) = unsafe { ((f.fmi2GetVersion)(), (f.fmi2GetTypesPlatform)()) };
                assert_eq!(unsafe { CStr::from_ptr(v) }, c"2.0");
                assert_eq!(unsafe { CStr::from_ptr(p) }, c"default");
            }
        }
    }

    /// The FMU's Model Exchange functions (only called for an ME call, which is skipped without).
    fn me(&self) -> MeFunctions {
        self.t.me.expect("an FMU with Model Exchange functions")
    }

    /// fmi2SetTime at the instance's time (or offset from it); true on fmi2OK.
    fn set_time(&mut self, slot: u8, time: Time) -> bool {
        let now = self.slots[slot as usize].as_ref().map_or(0.0, |s| s.time);
        let t = match time {
            Time::Current => now,
            Time::Offset(dt) => now + dt,
        };
        let st = timed!("fmi2SetTime", unsafe { (self.me().fmi2SetTime)(self.component(slot), t) });
        self.answer(slot, Call::SetTime, st, States::ANY);
        if st == fmi2OK {
            assert!(t.is_finite(), "fmi2SetTime({t}) answered fmi2OK");
            self.slots[slot as usize].as_mut().unwrap().time = t;
        }
        st == fmi2OK
    }

    /// fmi2SetContinuousStates of `x` (NULL if `null`); true on fmi2OK.
    fn set_states(&mut self, slot: u8, x: &[f64], null_x: bool) -> bool {
        let p = if null_x { null() } else { x.as_ptr() };
        let st = timed!("fmi2SetContinuousStates", unsafe {
            (self.me().fmi2SetContinuousStates)(self.component(slot), p, x.len())
        });
        self.answer(slot, Call::SetContinuousStates, st, States::ANY);
        if st == fmi2OK {
            assert!(x.len() == self.t.nx && (!null_x || x.is_empty()), "fmi2SetContinuousStates: fmi2OK for {x:?}");
        }
        st == fmi2OK
    }

    fn completed(&mut self, slot: u8, no_prior: bool, null: bool) {
        let (mut event, mut terminate) = (7, 7);
        let (pe, pt): (*mut fmi2Boolean, *mut fmi2Boolean) =
            if null { (null_mut(), null_mut()) } else { (&mut event, &mut terminate) };
        let st = timed!("fmi2CompletedIntegratorStep", unsafe {
            (self.me().fmi2CompletedIntegratorStep)(self.component(slot), no_prior as fmi2Boolean, pe, pt)
        });
        self.answer(slot, Call::CompletedIntegratorStep, st, States::ANY);
        if st == fmi2OK {
            assert!(!null, "fmi2CompletedIntegratorStep: fmi2OK with NULL flags");
            assert!(
                [event, terminate].iter().all(|&b| b == 0 || b == 1),
                "fmi2CompletedIntegratorStep: {event}, {terminate}"
            );
        }
    }

    /// One of the Model Exchange arrays, of `len` values (NULL if `null`); the values on fmi2OK.
    fn me_array(&mut self, slot: u8, which: MeArray, len: Len, null: bool) -> Option<Vec<f64>> {
        let f = self.me();
        let (get, call, exact) = match which {
            MeArray::Derivatives => (f.fmi2GetDerivatives, Call::GetDerivatives, self.t.nx),
            MeArray::EventIndicators => (f.fmi2GetEventIndicators, Call::GetEventIndicators, self.t.ni),
            MeArray::ContinuousStates => (f.fmi2GetContinuousStates, Call::GetContinuousStates, self.t.nx),
            MeArray::Nominals => (f.fmi2GetNominalsOfContinuousStates, Call::GetNominalsOfContinuousStates, self.t.nx),
        };
        let mut out = vec![f64::NAN; len.of(exact)];
        let p = if null { null_mut() } else { out.as_mut_ptr() };
        let st = timed!(call, unsafe { get(self.component(slot), p, out.len()) });
        self.answer(slot, call, st, States::ANY);
        if st != fmi2OK {
            return None;
        }
        assert!(
            out.len() == exact && (!null || out.is_empty()),
            "{call:?}: fmi2OK for {} values (null {null})",
            out.len()
        );
        assert!(out.iter().all(|x| x.is_finite()), "{call:?}: fmi2OK with {out:?}");
        if which == MeArray::Nominals {
            assert!(out.iter().all(|&x| x > 0.0), "{call:?}: nominals {out:?}");
        }
        Some(out)
    }

    fn get(&mut self, slot: u8, ty: Ty, vrs: &[Vr], null_vrs: bool, null_values: bool) {
        let f = self.t.f;
        let c = self.component(slot);
        let v: Vec<u32> = vrs.iter().map(|&x| self.t.resolve(ty, x)).collect();
        let n = v.len();
        let pv = if null_vrs { null() } else { v.as_ptr() };
        let what = ("fmi2Get", ty, &v);
        let st = match ty {
            Ty::Real => {
                let mut out = vec![f64::NAN; n];
                let po = if null_values { null_mut() } else { out.as_mut_ptr() };
                let st = timed!(what, unsafe { (f.fmi2GetReal)(c, pv, n, po) });
                if st == fmi2OK {
                    assert!(out.iter().all(|x| x.is_finite()), "fmi2GetReal {v:?}: fmi2OK with {out:?}");
                }
                st
            }
            Ty::Integer | Ty::Boolean => {
                let mut out = vec![0i32; n];
                let po = if null_values { null_mut() } else { out.as_mut_ptr() };
                let g = if ty == Ty::Integer { f.fmi2GetInteger } else { f.fmi2GetBoolean };
                timed!(what, unsafe { g(c, pv, n, po) })
            }
            Ty::String => {
                let mut out = vec![null::<c_char>(); n];
                let po = if null_values { null_mut() } else { out.as_mut_ptr() };
                let st = timed!(what, unsafe { (f.fmi2GetString)(c, pv, n, po) });
                if st == fmi2OK {
                    for p in &out {
                        assert!(!p.is_null(), "fmi2GetString {v:?}: fmi2OK with a NULL string");
                        let _ = unsafe { CStr::from_ptr(*p) }.to_bytes().len();
                    }
                }
                st
            }
        };
        if st == fmi2OK {
            assert!(n == 0 || (!null_vrs && !null_values), "fmi2Get {ty:?}: fmi2OK with NULL arrays");
        }
        self.answer(slot, Call::Get, st, States::ANY);
    }

    fn set(&mut self, slot: u8, ty: Ty, vrs: &[Vr], values: &[Value], null_vrs: bool, null_values: bool) {
        let f = self.t.f;
        let c = self.component(slot);
        let v: Vec<u32> = vrs.iter().map(|&x| self.t.resolve(ty, x)).collect();
        let n = v.len();
        let pv = if null_vrs { null() } else { v.as_ptr() };
        let what = ("fmi2Set", ty, &v);
        let real = |x: &Value| match *x {
            Value::Real(r) => r,
            Value::Integer(i) => i as f64,
            Value::Str(_) => 0.0,
        };
        let int = |x: &Value| match *x {
            Value::Integer(i) => i,
            Value::Real(r) => r as i32,
            Value::Str(_) => 0,
        };
        let st = match ty {
            Ty::Real => {
                let x: Vec<f64> = values.iter().map(real).collect();
                let px = if null_values { null() } else { x.as_ptr() };
                timed!(what, unsafe { (f.fmi2SetReal)(c, pv, n, px) })
            }
            Ty::Integer | Ty::Boolean => {
                let x: Vec<i32> = values.iter().map(int).collect();
                let px = if null_values { null() } else { x.as_ptr() };
                let s = if ty == Ty::Integer { f.fmi2SetInteger } else { f.fmi2SetBoolean };
                timed!(what, unsafe { s(c, pv, n, px) })
            }
            Ty::String => {
                let owned: Vec<Option<CString>> = values
                    .iter()
                    .map(|x| match *x {
                        Value::Str(s) => c_string(s),
                        _ => c_string(Str::Text),
                    })
                    .collect();
                let x: Vec<fmi2String> = owned.iter().map(ptr_of).collect();
                let px = if null_values { null() } else { x.as_ptr() };
                timed!(what, unsafe { (f.fmi2SetString)(c, pv, n, px) })
            }
        };
        if st == fmi2OK {
            assert!(n == 0 || (!null_vrs && !null_values), "fmi2Set {ty:?}: fmi2OK with NULL arrays");
        }
        self.answer(slot, if ty == Ty::Real { Call::Set } else { Call::SetDiscrete }, st, States::ANY);
    }

    fn status(&mut self, slot: u8, which: u8, kind: i32, null_value: bool) {
        let f = self.t.f;
        let c = self.component(slot);
        let kind = kind as fmi2StatusKind;
        let st = match which {
            0 => {
                let mut v: fmi2Status = 99;
                let p: *mut fmi2Status = if null_value { null_mut() } else { &mut v };
                timed!("fmi2GetStatus", unsafe { (f.fmi2GetStatus)(c, kind, p) })
            }
            1 => {
                let mut v = f64::NAN;
                let p: *mut f64 = if null_value { null_mut() } else { &mut v };
                let st = timed!("fmi2GetRealStatus", unsafe { (f.fmi2GetRealStatus)(c, kind, p) });
                if st == fmi2OK {
                    assert!(v.is_finite(), "fmi2GetRealStatus({kind}): fmi2OK with {v}");
                }
                st
            }
            2 => {
                let mut v = 0;
                let p: *mut i32 = if null_value { null_mut() } else { &mut v };
                timed!("fmi2GetIntegerStatus", unsafe { (f.fmi2GetIntegerStatus)(c, kind, p) })
            }
            3 => {
                let mut v = 0;
                let p: *mut i32 = if null_value { null_mut() } else { &mut v };
                timed!("fmi2GetBooleanStatus", unsafe { (f.fmi2GetBooleanStatus)(c, kind, p) })
            }
            _ => {
                let mut v: fmi2String = null();
                let p: *mut fmi2String = if null_value { null_mut() } else { &mut v };
                let st = timed!("fmi2GetStringStatus", unsafe { (f.fmi2GetStringStatus)(c, kind, p) });
                if st == fmi2OK {
                    assert!(!v.is_null(), "fmi2GetStringStatus: fmi2OK with NULL");
                }
                st
            }
        };
        if null_value {
            assert_ne!(st, fmi2OK, "a status query with a NULL value answered fmi2OK");
        }
        self.answer(slot, Call::Status, st, States::ANY);
    }
}

/// The fuzz target's body: one input's calls on `t`.
pub fn fuzz_one(t: &Target, bytes: &[u8]) {
    Run::input(t, bytes);
}
