//! The machinery driven through the real exported C functions of the example FMU, with a
//! recording logger: lifecycle, state table, argument checks, logging, FMU state, threads.
#![allow(clippy::missing_safety_doc)]
use hydroarm_fmi_export::testing::{callbacks, Log};
use hydroarm_fmi_export::types::*;
use hydroarm_oscillator::fmi2_abi::*;
use hydroarm_oscillator::vr;
use std::ffi::{CStr, CString};
use std::ptr::{null, null_mut};

struct Fmu {
    c: fmi2Component,
    log: Box<Log>,
    _cb: Box<fmi2CallbackFunctions>,
}

fn guid() -> CString {
    CString::new(hydroarm_fmi_export::description::guid::<hydroarm_oscillator::Oscillator>().unwrap()).unwrap()
}

impl Fmu {
    fn try_new(
        name: Option<&str>,
        ty: fmi2Type,
        guid: &CStr,
        logging: bool,
    ) -> (fmi2Component, Box<Log>, Box<fmi2CallbackFunctions>) {
        let log: Box<Log> = Box::default();
        let cb = callbacks(&log);
        let name = name.map(|n| CString::new(n).unwrap());
        let c = unsafe {
            fmi2Instantiate(
                name.as_ref().map_or(null(), |n| n.as_ptr()),
                ty,
                guid.as_ptr(),
                null(),
                &*cb,
                0,
                logging as i32,
            )
        };
        (c, log, cb)
    }
    fn new() -> Fmu {
        let (c, log, cb) = Self::try_new(Some("osc"), fmi2CoSimulation, &guid(), false);
        assert!(!c.is_null());
        Fmu { c, log, _cb: cb }
    }
    /// Instantiated → initialised (StepComplete) at t = 0 with stop time 10 s.
    fn ready() -> Fmu {
        let f = Fmu::new();
        assert_eq!(f.setup(), fmi2OK);
        assert_eq!(unsafe { fmi2EnterInitializationMode(f.c) }, fmi2OK);
        assert_eq!(unsafe { fmi2ExitInitializationMode(f.c) }, fmi2OK);
        f
    }
    fn setup(&self) -> fmi2Status {
        unsafe { fmi2SetupExperiment(self.c, 0, 0.0, 0.0, 1, 10.0) }
    }
    fn step(&self, t: f64, h: f64) -> fmi2Status {
        unsafe { fmi2DoStep(self.c, t, h, 1) }
    }
    fn get(&self, r: u32) -> f64 {
        let mut v = f64::NAN;
        assert_eq!(unsafe { fmi2GetReal(self.c, &r, 1, &mut v) }, fmi2OK);
        v
    }
    fn set(&self, r: u32, v: f64) -> fmi2Status {
        unsafe { fmi2SetReal(self.c, &r, 1, &v) }
    }
    fn get_int(&self, r: u32) -> i32 {
        let mut v = -1;
        assert_eq!(unsafe { fmi2GetInteger(self.c, &r, 1, &mut v) }, fmi2OK);
        v
    }
    fn messages(&self) -> Vec<(fmi2Status, String, String)> {
        self.log.lock().unwrap().clone()
    }
    fn last_error(&self) -> String {
        let m = self.messages();
        let e = m.iter().rev().find(|(s, _, _)| *s == fmi2Error).unwrap_or_else(|| panic!("no error logged: {m:?}"));
        assert_eq!(e.1, "logStatusError");
        e.2.clone()
    }
    fn outputs(&self) -> [u64; 4] {
        let vrs = [vr::X, vr::V, vr::A, vr::TIME];
        let mut v = [0.0; 4];
        assert_eq!(unsafe { fmi2GetReal(self.c, vrs.as_ptr(), 4, v.as_mut_ptr()) }, fmi2OK);
        v.map(f64::to_bits)
    }
}

impl Drop for Fmu {
    fn drop(&mut self) {
        unsafe { fmi2FreeInstance(self.c) };
    }
}

#[test]
fn version_and_platform() {
    assert_eq!(unsafe { CStr::from_ptr(fmi2GetVersion()) }.to_str().unwrap(), "2.0");
    assert_eq!(
        unsafe { CStr::from_ptr(fmi2GetTypesPlatform()) }.to_str().unwrap(),
        "default"
    );
}

#[test]
fn instantiate_rejects_bad_arguments_and_logs() {
    let g = guid();
    for (name, ty, guid, what) in [
        (Some("x"), fmi2CoSimulation, c"{wrong}".to_owned(), "GUID"),
        (Some("x"), fmi2ModelExchange, g.clone(), "fmuType"),
        (Some(""), fmi2CoSimulation, g.clone(), "empty"),
        (None, fmi2CoSimulation, g.clone(), "NULL"),
    ] {
        let (c, log, _cb) = Fmu::try_new(name, ty, &guid, false);
        assert!(c.is_null(), "{what}");
        let log = log.lock().unwrap();
        assert_eq!(log.len(), 1, "{what}: {log:?}");
        assert_eq!(log[0].0, fmi2Error);
        assert!(
            log[0].2.contains("fmi2Instantiate") && log[0].2.contains(what),
            "{what}: {}",
            log[0].2
        );
    }
    // NULL functions, NULL logger: NULL, nothing to log to.
    assert!(unsafe { fmi2Instantiate(c"x".as_ptr(), fmi2CoSimulation, g.as_ptr(), null(), null(), 0, 0) }.is_null());
    let cb = fmi2CallbackFunctions {
        logger: None,
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: null_mut(),
    };
    assert!(unsafe { fmi2Instantiate(c"x".as_ptr(), fmi2CoSimulation, g.as_ptr(), null(), &cb, 0, 0) }.is_null());
}

#[test]
fn lifecycle_matches_the_model_in_process() {
    use hydroarm_fmi_export::FmuModel;
    let f = Fmu::ready();
    assert_eq!(f.get(vr::X), 1.0);
    assert_eq!(f.get(vr::A), -4.0); // (0 - 4*1 - 0.4*0)/1
                                    // The same model stepped directly through the trait, in process.
    let mut m = hydroarm_oscillator::Oscillator::new();
    let lg = hydroarm_fmi_export::logging::Logger::new(None, null_mut(), "in-process", false);
    let ctx = hydroarm_fmi_export::Context::new(&lg);
    m.exit_initialization(&ctx, 0.0).unwrap();
    let mut t = 0.0;
    for _ in 0..100 {
        assert_eq!(f.step(t, 0.01), fmi2OK);
        m.do_step(&ctx, t, 0.01).unwrap();
        t += 0.01;
    }
    assert_eq!(f.get(vr::X).to_bits(), m.get_real(vr::X).unwrap().to_bits());
    let (x, v) = (f.get(vr::X), f.get(vr::V));
    // Damped oscillator, RK4 with 1 ms sub-steps: compare with the closed form.
    let (w0, z) = (2.0f64, 0.1f64); // sqrt(k/m), d/(2 sqrt(k m))
    let wd = w0 * (1.0 - z * z).sqrt();
    let tt = 1.0;
    let xe = (-z * w0 * tt).exp() * ((wd * tt).cos() + z * w0 / wd * (wd * tt).sin());
    assert!((x - xe).abs() < 1e-9, "x {x} vs {xe}");
    assert!(v.is_finite());
    assert!((f.get(vr::TIME) - 1.0).abs() < 1e-12);
    assert_eq!(f.get_int(vr::STEPS), 100);
    assert_eq!(unsafe { fmi2Terminate(f.c) }, fmi2OK);
    assert_eq!(f.get_int(vr::STEPS), 100); // Get allowed after terminate
}

#[test]
fn calls_out_of_order_are_errors_naming_call_and_state() {
    type Case = (&'static str, Box<dyn Fn(&Fmu) -> fmi2Status>, &'static str);
    let cases: Vec<Case> = vec![
        (
            "instantiated",
            Box::new(|f: &Fmu| f.step(0.0, 0.1)),
            "fmi2DoStep: not allowed in state Instantiated",
        ),
        (
            "instantiated",
            Box::new(|f: &Fmu| unsafe { fmi2ExitInitializationMode(f.c) }),
            "fmi2ExitInitializationMode: not allowed in state Instantiated",
        ),
        (
            "instantiated",
            Box::new(|f: &Fmu| unsafe { fmi2Terminate(f.c) }),
            "fmi2Terminate: not allowed in state Instantiated",
        ),
        (
            "instantiated",
            Box::new(|f: &Fmu| {
                let mut v = 0.0;
                unsafe { fmi2GetReal(f.c, &vr::X, 1, &mut v) }
            }),
            "fmi2GetReal: not allowed in state Instantiated",
        ),
        (
            "ready",
            Box::new(|f: &Fmu| f.setup()),
            "fmi2SetupExperiment: not allowed in state StepComplete",
        ),
        (
            "ready",
            Box::new(|f: &Fmu| unsafe { fmi2EnterInitializationMode(f.c) }),
            "fmi2EnterInitializationMode: not allowed in state StepComplete",
        ),
        (
            "ready",
            Box::new(|f: &Fmu| unsafe { fmi2CancelStep(f.c) }),
            "fmi2CancelStep: not allowed in state StepComplete",
        ),
        (
            "terminated",
            Box::new(|f: &Fmu| unsafe { fmi2Terminate(f.c) }),
            "fmi2Terminate: not allowed in state Terminated",
        ),
        (
            "terminated",
            Box::new(|f: &Fmu| f.step(0.0, 0.1)),
            "fmi2DoStep: not allowed in state Terminated",
        ),
        (
            "terminated",
            Box::new(|f: &Fmu| f.set(vr::F, 1.0)),
            "fmi2SetReal: not allowed in state Terminated",
        ),
    ];
    for (start, call, msg) in cases {
        let f = if start == "instantiated" {
            Fmu::new()
        } else {
            Fmu::ready()
        };
        if start == "terminated" {
            assert_eq!(unsafe { fmi2Terminate(f.c) }, fmi2OK);
        }
        assert_eq!(call(&f), fmi2Error, "{msg}");
        assert_eq!(f.last_error(), msg);
        // fmi2Error puts the instance in the Error state: only Get/Reset/Free/state calls remain.
        assert_eq!(f.step(0.0, 0.1), fmi2Error);
        assert!(f.last_error().contains("state Error"));
    }
}

#[test]
fn rejected_sets_change_nothing() {
    let f = Fmu::ready();
    assert_eq!(f.set(vr::F, 2.0), fmi2OK);
    for (vrs, vals, msg) in [
        (vec![vr::F, vr::K], vec![3.0, f64::NAN], "not finite"),
        (vec![vr::F, vr::K], vec![3.0, f64::INFINITY], "not finite"),
        (vec![vr::F, vr::K], vec![3.0, -1.0], "outside"),
        (vec![vr::F, 999], vec![3.0, 1.0], "unknown value reference 999"),
        (vec![vr::F, vr::SUBSTEPS], vec![3.0, 1.0], "is a Integer, not a Real"),
        (
            vec![vr::F, vr::X],
            vec![3.0, 1.0],
            "x (vr 7, causality output, variability continuous) cannot be set in state StepComplete",
        ),
        (
            vec![vr::F, vr::M],
            vec![3.0, 1.0],
            "m (vr 1, causality parameter, variability fixed) cannot be set in state StepComplete",
        ),
        (
            vec![vr::F, vr::TIME],
            vec![3.0, 1.0],
            "time (vr 0, causality independent",
        ),
    ] {
        let f = Fmu::ready();
        assert_eq!(f.set(vr::F, 2.0), fmi2OK);
        assert_eq!(
            unsafe { fmi2SetReal(f.c, vrs.as_ptr(), vrs.len(), vals.as_ptr()) },
            fmi2Error,
            "{msg}"
        );
        assert!(f.last_error().contains(msg), "{msg}: {}", f.last_error());
        assert!(f.last_error().starts_with("fmi2SetReal: "));
        assert_eq!(f.get(vr::F), 2.0, "{msg}");
        assert_eq!(f.get(vr::K), 4.0, "{msg}");
    }
    // A tunable parameter and an input may change between steps; a fixed one may before init.
    assert_eq!(f.set(vr::K, 9.0), fmi2OK);
    let g = Fmu::new();
    assert_eq!(g.set(vr::M, 2.0), fmi2OK);
}

#[test]
fn integer_boolean_string_enumeration() {
    let f = Fmu::new();
    let s = c"hello".as_ptr();
    assert_eq!(unsafe { fmi2SetString(f.c, &vr::LABEL, 1, &s) }, fmi2OK);
    assert_eq!(unsafe { fmi2SetString(f.c, &vr::LABEL, 1, &null()) }, fmi2Error);
    let f = Fmu::new();
    assert_eq!(unsafe { fmi2SetInteger(f.c, &vr::METHOD, 1, &3) }, fmi2Error); // not an item
    assert!(f.last_error().contains("not an item of enumeration Integrator"));
    let f = Fmu::new();
    assert_eq!(unsafe { fmi2SetInteger(f.c, &vr::SUBSTEPS, 1, &0) }, fmi2Error); // min 1
    let f = Fmu::new();
    assert_eq!(
        unsafe { fmi2SetInteger(f.c, &vr::METHOD, 1, &hydroarm_oscillator::EULER) },
        fmi2OK
    );
    assert_eq!(unsafe { fmi2SetBoolean(f.c, &vr::DAMPING_ON, 1, &fmi2False) }, fmi2OK);
    assert_eq!(unsafe { fmi2SetString(f.c, &vr::LABEL, 1, &s) }, fmi2OK);
    assert_eq!(f.setup(), fmi2OK);
    assert_eq!(unsafe { fmi2EnterInitializationMode(f.c) }, fmi2OK);
    assert_eq!(unsafe { fmi2ExitInitializationMode(f.c) }, fmi2OK);
    assert_eq!(f.get_int(vr::METHOD), hydroarm_oscillator::EULER);
    let mut b = 7;
    assert_eq!(unsafe { fmi2GetBoolean(f.c, &vr::DAMPING_ON, 1, &mut b) }, fmi2OK);
    assert_eq!(b, fmi2False);
    let mut p: fmi2String = null();
    assert_eq!(unsafe { fmi2GetString(f.c, &vr::LABEL, 1, &mut p) }, fmi2OK);
    assert_eq!(unsafe { CStr::from_ptr(p) }.to_str().unwrap(), "hello");
    // wrong type through Integer, Boolean
    let mut i = 0;
    assert_eq!(unsafe { fmi2GetInteger(f.c, &vr::X, 1, &mut i) }, fmi2Error);
}

#[test]
fn null_arrays_and_nvr_zero() {
    let f = Fmu::ready();
    assert_eq!(unsafe { fmi2GetReal(f.c, null(), 0, null_mut()) }, fmi2OK);
    assert_eq!(unsafe { fmi2SetReal(f.c, null(), 0, null()) }, fmi2OK);
    assert_eq!(unsafe { fmi2GetString(f.c, null(), 0, null_mut()) }, fmi2OK);
    assert_eq!(unsafe { fmi2GetReal(f.c, null(), 1, null_mut()) }, fmi2Error);
    assert!(f.last_error().contains("NULL"));
    let f = Fmu::ready();
    let mut v = 0.0;
    assert_eq!(unsafe { fmi2GetReal(f.c, &vr::X, 1, &mut v) }, fmi2OK);
    assert_eq!(unsafe { fmi2SetReal(f.c, &vr::F, 1, null()) }, fmi2Error);
    // NULL instance: error, no crash.
    assert_eq!(unsafe { fmi2DoStep(null_mut(), 0.0, 0.1, 0) }, fmi2Error);
    assert_eq!(unsafe { fmi2GetReal(null_mut(), &vr::X, 1, &mut v) }, fmi2Error);
    unsafe { fmi2FreeInstance(null_mut()) };
}

#[test]
fn do_step_argument_checks() {
    for (t, h, msg) in [
        (0.0, 0.0, "communicationStepSize 0 must be finite and > 0"),
        (0.0, -0.1, "must be finite and > 0"),
        (0.0, f64::NAN, "must be finite and > 0"),
        (0.0, f64::INFINITY, "communicationStepSize inf must be finite and > 0"),
        (0.0, f64::NEG_INFINITY, "must be finite and > 0"),
        (0.0, -0.0, "must be finite and > 0"),
        (0.0, -f64::MIN_POSITIVE, "must be finite and > 0"),
        (f64::NAN, 0.1, "currentCommunicationPoint NaN does not match"),
        (f64::INFINITY, 0.1, "currentCommunicationPoint inf does not match"),
        (
            0.5,
            0.1,
            "currentCommunicationPoint 0.5 does not match the instance time 0",
        ),
        (0.0, 10.5, "goes past the stop time 10"),
    ] {
        let f = Fmu::ready();
        assert_eq!(f.step(t, h), fmi2Error, "{msg}");
        assert!(f.last_error().contains(msg), "{msg}: {}", f.last_error());
        assert_eq!(f.get(vr::TIME), 0.0);
    }
    // Slightly inexact times are accepted.
    let f = Fmu::ready();
    assert_eq!(f.step(0.0, 0.1), fmi2OK);
    assert_eq!(f.step(0.1 + 1e-12, 0.1), fmi2OK);
    assert_eq!(f.step(0.2 - 1e-12, 9.8 + 1e-12), fmi2OK); // up to the stop time
}

#[test]
fn failed_step_keeps_state_and_reset_recovers() {
    let f = Fmu::ready();
    assert_eq!(f.step(0.0, 0.1), fmi2OK);
    let before = f.outputs();
    assert_eq!(f.set(vr::X_MAX, 0.5), fmi2OK); // x is ~0.98 after the step
    assert_eq!(f.step(0.1, 0.1), fmi2Error);
    assert!(f.last_error().contains("exceeds x_max"));
    assert_eq!(f.outputs(), before);
    assert_eq!(unsafe { fmi2Reset(f.c) }, fmi2OK);
    assert_eq!(f.setup(), fmi2OK);
    assert_eq!(unsafe { fmi2EnterInitializationMode(f.c) }, fmi2OK);
    assert_eq!(unsafe { fmi2ExitInitializationMode(f.c) }, fmi2OK);
    assert_eq!(f.get(vr::X_MAX), 1e6);
    assert_eq!(f.step(0.0, 0.1), fmi2OK);
    assert_eq!(f.outputs(), before);
}

#[test]
fn panic_is_caught_logged_and_the_instance_errs() {
    let f = Fmu::new();
    let s = c"panic".as_ptr();
    assert_eq!(unsafe { fmi2SetString(f.c, &vr::LABEL, 1, &s) }, fmi2OK);
    f.setup();
    unsafe { fmi2EnterInitializationMode(f.c) };
    unsafe { fmi2ExitInitializationMode(f.c) };
    assert_eq!(f.step(0.0, 0.1), fmi2Error);
    assert!(
        f.last_error().contains("fmi2DoStep: internal error (panic: label is \"panic\""),
        "{}",
        f.last_error()
    );
    assert_eq!(f.get(vr::X), 1.0);
}

#[test]
fn model_termination_is_discard_with_status() {
    let f = Fmu::ready();
    assert_eq!(f.step(0.0, 0.1), fmi2OK);
    assert_eq!(unsafe { fmi2SetBoolean(f.c, &vr::STOP, 1, &fmi2True) }, fmi2OK);
    assert_eq!(f.step(0.1, 0.1), fmi2Discard);
    let mut b = 0;
    assert_eq!(unsafe { fmi2GetBooleanStatus(f.c, fmi2Terminated, &mut b) }, fmi2OK);
    assert_eq!(b, fmi2True);
    let mut t = 0.0;
    assert_eq!(
        unsafe { fmi2GetRealStatus(f.c, fmi2LastSuccessfulTime, &mut t) },
        fmi2OK
    );
    assert!((t - 0.1).abs() < 1e-15);
    let mut s = 0;
    assert_eq!(unsafe { fmi2GetStatus(f.c, fmi2DoStepStatus, &mut s) }, fmi2Discard);
    assert_eq!(f.step(0.1, 0.1), fmi2Error); // StepFailed: no more steps
    let f = Fmu::ready();
    unsafe { fmi2SetBoolean(f.c, &vr::STOP, 1, &fmi2True) };
    assert_eq!(f.step(0.0, 0.1), fmi2Discard);
    assert_eq!(unsafe { fmi2Terminate(f.c) }, fmi2OK);
}

#[test]
fn unsupported_capabilities_are_errors() {
    let f = Fmu::ready();
    let mut dz = 0.0;
    assert_eq!(
        unsafe { fmi2GetDirectionalDerivative(f.c, &vr::F, 1, &vr::A, 1, &1.0, &mut dz) },
        fmi2Error
    );
    assert!(f.last_error().contains("providesDirectionalDerivative = false"));
    let f = Fmu::ready();
    assert_eq!(
        unsafe { fmi2SetRealInputDerivatives(f.c, &vr::F, 1, &1, &1.0) },
        fmi2Error
    );
    let f = Fmu::ready();
    assert_eq!(
        unsafe { fmi2GetRealOutputDerivatives(f.c, &vr::A, 1, &1, &mut dz) },
        fmi2Error
    );
}

#[test]
fn direct_feedthrough_is_visible_before_the_step() {
    let f = Fmu::ready();
    assert_eq!(f.get(vr::A), -4.0);
    assert_eq!(f.set(vr::F, 10.0), fmi2OK);
    assert_eq!(f.get(vr::A), 6.0);
    // In initialization mode too.
    let g = Fmu::new();
    g.setup();
    unsafe { fmi2EnterInitializationMode(g.c) };
    assert_eq!(g.set(vr::X0, 2.0), fmi2OK);
    assert_eq!(g.get(vr::X), 2.0);
    assert_eq!(g.get(vr::A), -8.0);
}

#[test]
fn logging_filter_and_categories() {
    let f = Fmu::ready();
    assert!(f.messages().is_empty(), "logging off: {:?}", f.messages());
    let cats = [c"logEvents".as_ptr()];
    assert_eq!(unsafe { fmi2SetDebugLogging(f.c, fmi2True, 1, cats.as_ptr()) }, fmi2OK);
    assert_eq!(unsafe { fmi2Terminate(f.c) }, fmi2OK);
    let m = f.messages();
    assert!(
        m.iter().any(|(s, c, msg)| *s == fmi2OK && c == "logEvents" && msg.contains("terminated")),
        "{m:?}"
    );
    assert!(!m.iter().any(|(_, c, _)| c == "logCalls"));
    // all categories on
    let g = Fmu::new();
    assert_eq!(unsafe { fmi2SetDebugLogging(g.c, fmi2True, 0, null()) }, fmi2OK);
    g.setup();
    assert!(g.messages().iter().any(|(_, c, msg)| c == "logCalls" && msg.contains("fmi2SetupExperiment")));
    // unknown category: error, logged even though the filter is off for errors
    let h = Fmu::new();
    let bad = [c"logNothing".as_ptr()];
    assert_eq!(
        unsafe { fmi2SetDebugLogging(h.c, fmi2True, 1, bad.as_ptr()) },
        fmi2Error
    );
    assert!(h.last_error().contains("unknown log category \"logNothing\""));
    let h = Fmu::new();
    assert_eq!(unsafe { fmi2SetDebugLogging(h.c, fmi2True, 1, null()) }, fmi2Error);
}

fn run(f: &Fmu, t0: f64, n: usize) -> Vec<[u64; 4]> {
    let mut out = Vec::new();
    let mut t = t0;
    for k in 0..n {
        assert_eq!(f.set(vr::F, (k as f64 * 0.37).sin()), fmi2OK);
        assert_eq!(f.step(t, 0.01), fmi2OK);
        t += 0.01;
        out.push(f.outputs());
    }
    out
}

#[test]
fn fmu_state_round_trip_replays_bit_identically() {
    let f = Fmu::ready();
    run(&f, 0.0, 50);
    let mut s: fmi2FMUstate = null_mut();
    assert_eq!(unsafe { fmi2GetFMUstate(f.c, &mut s) }, fmi2OK);
    assert!(!s.is_null());
    let first = run(&f, 0.5, 100);
    assert_eq!(unsafe { fmi2SetFMUstate(f.c, s) }, fmi2OK);
    let again = run(&f, 0.5, 100);
    assert_eq!(first, again);

    // Serialize, deserialize into another instance, replay there.
    let mut size = 0usize;
    assert_eq!(unsafe { fmi2SerializedFMUstateSize(f.c, s, &mut size) }, fmi2OK);
    let mut bytes = vec![0 as fmi2Byte; size];
    assert_eq!(
        unsafe { fmi2SerializeFMUstate(f.c, s, bytes.as_mut_ptr(), size) },
        fmi2OK
    );
    let g = Fmu::new();
    let mut s2: fmi2FMUstate = null_mut();
    assert_eq!(
        unsafe { fmi2DeSerializeFMUstate(g.c, bytes.as_ptr(), size, &mut s2) },
        fmi2OK
    );
    assert_eq!(unsafe { fmi2SetFMUstate(g.c, s2) }, fmi2OK);
    assert_eq!(run(&g, 0.5, 100), first);
    // Overwriting an existing state object, then freeing both.
    assert_eq!(unsafe { fmi2GetFMUstate(f.c, &mut s) }, fmi2OK);
    assert_eq!(unsafe { fmi2FreeFMUstate(f.c, &mut s) }, fmi2OK);
    assert!(s.is_null());
    assert_eq!(unsafe { fmi2FreeFMUstate(g.c, &mut s2) }, fmi2OK);
    assert_eq!(unsafe { fmi2FreeFMUstate(g.c, &mut s2) }, fmi2OK); // NULL state: nothing to do

    // Corrupted data is refused with a message.
    let h = Fmu::new();
    let mut s3: fmi2FMUstate = null_mut();
    let mut bad = bytes.clone();
    bad[0] ^= 0x7f;
    assert_eq!(
        unsafe { fmi2DeSerializeFMUstate(h.c, bad.as_ptr(), size, &mut s3) },
        fmi2Error
    );
    assert!(h.last_error().contains("bad magic"));
    let h = Fmu::new();
    assert_eq!(
        unsafe { fmi2DeSerializeFMUstate(h.c, bytes.as_ptr(), size - 3, &mut s3) },
        fmi2Error
    );
    assert!(h.last_error().contains("truncated"), "{}", h.last_error());
    let h = Fmu::new();
    assert_eq!(
        unsafe { fmi2SerializeFMUstate(h.c, null_mut(), bytes.as_mut_ptr(), size) },
        fmi2Error
    );
    assert!(s3.is_null());
}

#[test]
fn set_state_recovers_from_error() {
    let f = Fmu::ready();
    run(&f, 0.0, 10);
    let mut s: fmi2FMUstate = null_mut();
    unsafe { fmi2GetFMUstate(f.c, &mut s) };
    let expect = run(&f, 0.1, 10);
    assert_eq!(f.step(5.0, 0.1), fmi2Error); // wrong time: Error state
    assert_eq!(unsafe { fmi2SetFMUstate(f.c, s) }, fmi2OK);
    assert_eq!(run(&f, 0.1, 10), expect);
    unsafe { fmi2FreeFMUstate(f.c, &mut s) };
}

#[test]
fn eight_threads_match_one_alone() {
    let reference = {
        let f = Fmu::ready();
        run(&f, 0.0, 500)
    };
    let results: Vec<_> = (0..8)
        .map(|_| {
            std::thread::spawn(|| {
                let f = Fmu::ready();
                run(&f, 0.0, 500)
            })
        })
        .collect::<Vec<_>>()
        .into_iter()
        .map(|h| h.join().unwrap())
        .collect();
    for r in results {
        assert_eq!(r, reference);
    }
}

#[test]
fn two_instances_are_independent() {
    let a = Fmu::ready();
    let b = Fmu::ready();
    assert_eq!(a.set(vr::F, 5.0), fmi2OK);
    a.step(0.0, 0.1);
    b.step(0.0, 0.1);
    assert_ne!(a.get(vr::X), b.get(vr::X));
    let c = Fmu::ready();
    c.step(0.0, 0.1);
    assert_eq!(b.outputs(), c.outputs());
}
