//! The machinery driven through the real exported C functions of the example FMU (linked in,
//! called through `hydroarm-fmi-host`'s function table), with its recording logger:
//! lifecycle, state table, argument checks, logging, FMU state, threads. Variables are looked
//! up by name in the model description, as a master does.
use hydroarm_fmi_export::types::*;
use hydroarm_fmi_host::{static_functions, Fmu, Instance};
use std::ffi::CStr;
use std::ptr::{null, null_mut};
use std::sync::OnceLock;

/// The oscillator linked into this test, with its modelDescription.xml.
fn fmu() -> Fmu {
    static FMU: OnceLock<Fmu> = OnceLock::new();
    FMU.get_or_init(|| {
        let xml = hydroarm_oscillator::model_description().unwrap();
        Fmu::from_static(static_functions!(hydroarm_oscillator::fmi2_abi), &xml).unwrap()
    })
    .clone()
}

fn vr(name: &str) -> u32 {
    fmu().vr(name)
}

/// Instantiated as "osc", logging off.
fn new() -> Instance {
    fmu().instantiate("osc", false).unwrap()
}

/// Instantiated → initialised (StepComplete) at t = 0 with stop time 10 s.
fn ready() -> Instance {
    let f = new();
    assert_eq!(setup(&f), fmi2OK);
    assert_eq!(f.enter_initialization_mode(), fmi2OK);
    assert_eq!(f.exit_initialization_mode(), fmi2OK);
    f
}

fn setup(f: &Instance) -> fmi2Status {
    f.setup_experiment(None, 0.0, Some(10.0))
}

fn step(f: &Instance, t: f64, h: f64) -> fmi2Status {
    f.do_step(t, h, true)
}

fn get(f: &Instance, name: &str) -> f64 {
    let mut v = [f64::NAN];
    assert_eq!(f.get_real(&[vr(name)], &mut v), fmi2OK);
    v[0]
}

fn set(f: &Instance, name: &str, v: f64) -> fmi2Status {
    f.set_real(&[vr(name)], &[v])
}

fn get_int(f: &Instance, name: &str) -> i32 {
    let mut v = [-1];
    assert_eq!(f.get_integer(&[vr(name)], &mut v), fmi2OK);
    v[0]
}

fn last_error(f: &Instance) -> String {
    let e = f.last_error().unwrap_or_else(|| panic!("no error logged: {:?}", f.messages()));
    assert_eq!(e.category, "logStatusError");
    e.message
}

fn outputs(f: &Instance) -> [u64; 4] {
    let vrs = ["x", "v", "a", "time"].map(vr);
    let mut v = [0.0; 4];
    assert_eq!(f.get_real(&vrs, &mut v), fmi2OK);
    v.map(f64::to_bits)
}

#[test]
fn version_and_platform() {
    let fns = *fmu().functions();
    // SAFETY: both return a static NUL-terminated string.
    let (version, platform) =
        unsafe { (CStr::from_ptr((fns.fmi2GetVersion)()), CStr::from_ptr((fns.fmi2GetTypesPlatform)())) };
    assert_eq!(version.to_str().unwrap(), "2.0");
    assert_eq!(platform.to_str().unwrap(), "default");
}

#[test]
fn instantiate_rejects_bad_arguments_and_logs() {
    let g = std::ffi::CString::new(fmu().description().guid.clone()).unwrap();
    for (name, ty, guid, what) in [
        (Some(c"x"), fmi2CoSimulation, c"{wrong}".to_owned(), "GUID"),
        (Some(c"x"), fmi2ModelExchange, g.clone(), "fmuType"),
        (Some(c""), fmi2CoSimulation, g.clone(), "empty"),
        (None, fmi2CoSimulation, g.clone(), "NULL"),
    ] {
        let log =
            fmu().instantiate_with(name, ty, &guid, false).err().unwrap_or_else(|| panic!("{what}: instantiated"));
        assert_eq!(log.len(), 1, "{what}: {log:?}");
        assert_eq!(log[0].status, fmi2Error);
        assert!(
            log[0].message.contains("fmi2Instantiate") && log[0].message.contains(what),
            "{what}: {}",
            log[0].message
        );
    }
    // NULL functions, NULL logger: NULL, nothing to log to.
    let instantiate = fmu().functions().fmi2Instantiate;
    // SAFETY: valid strings; the FMU must reject the NULL callback struct.
    assert!(unsafe { instantiate(c"x".as_ptr(), fmi2CoSimulation, g.as_ptr(), null(), null(), 0, 0) }.is_null());
    let cb = fmi2CallbackFunctions {
        logger: None,
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: null_mut(),
    };
    // SAFETY: valid strings and callbacks (without logger, which the FMU must reject).
    assert!(unsafe { instantiate(c"x".as_ptr(), fmi2CoSimulation, g.as_ptr(), null(), &cb, 0, 0) }.is_null());
}

#[test]
fn lifecycle_matches_the_model_in_process() {
    let f = ready();
    assert_eq!(get(&f, "x"), 1.0);
    assert_eq!(get(&f, "a"), -4.0); // (0 - 4*1 - 0.4*0)/1
                                    // The same model stepped in process, without the C ABI.
    let lg = hydroarm_fmi_export::logging::Logger::new(None, null_mut(), "in-process", false);
    let mut m = hydroarm_fmi_export::instance::Instance::<hydroarm_oscillator::Oscillator>::in_process(lg).unwrap();
    m.enter_initialization().unwrap();
    m.exit_initialization().unwrap();
    let mut t = 0.0;
    for _ in 0..100 {
        assert_eq!(step(&f, t, 0.01), fmi2OK);
        assert_eq!(m.do_step(t, 0.01).unwrap(), fmi2OK);
        t += 0.01;
    }
    let mut x = [f64::NAN];
    m.get_real(&[vr("x")], &mut x).unwrap();
    assert_eq!(get(&f, "x").to_bits(), x[0].to_bits());
    let (x, v) = (get(&f, "x"), get(&f, "v"));
    // Damped oscillator, RK4 with 1 ms sub-steps: compare with the closed form.
    let (w0, z) = (2.0f64, 0.1f64); // sqrt(k/m), d/(2 sqrt(k m))
    let wd = w0 * (1.0 - z * z).sqrt();
    let tt = 1.0;
    let xe = (-z * w0 * tt).exp() * ((wd * tt).cos() + z * w0 / wd * (wd * tt).sin());
    assert!((x - xe).abs() < 1e-9, "x {x} vs {xe}");
    assert!(v.is_finite());
    assert!((get(&f, "time") - 1.0).abs() < 1e-12);
    assert_eq!(get_int(&f, "steps"), 100);
    assert_eq!(f.terminate(), fmi2OK);
    assert_eq!(get_int(&f, "steps"), 100); // Get allowed after terminate
}

#[test]
fn calls_out_of_order_are_errors_naming_call_and_state() {
    type Case = (&'static str, Box<dyn Fn(&Instance) -> fmi2Status>, &'static str);
    let cases: Vec<Case> = vec![
        ("instantiated", Box::new(|f: &Instance| step(f, 0.0, 0.1)), "fmi2DoStep: not allowed in state Instantiated"),
        (
            "instantiated",
            Box::new(|f: &Instance| f.exit_initialization_mode()),
            "fmi2ExitInitializationMode: not allowed in state Instantiated",
        ),
        ("instantiated", Box::new(|f: &Instance| f.terminate()), "fmi2Terminate: not allowed in state Instantiated"),
        (
            "instantiated",
            Box::new(|f: &Instance| f.get_real(&[vr("x")], &mut [0.0])),
            "fmi2GetReal: not allowed in state Instantiated",
        ),
        ("ready", Box::new(|f: &Instance| setup(f)), "fmi2SetupExperiment: not allowed in state StepComplete"),
        (
            "ready",
            Box::new(|f: &Instance| f.enter_initialization_mode()),
            "fmi2EnterInitializationMode: not allowed in state StepComplete",
        ),
        ("ready", Box::new(|f: &Instance| f.cancel_step()), "fmi2CancelStep: not allowed in state StepComplete"),
        ("terminated", Box::new(|f: &Instance| f.terminate()), "fmi2Terminate: not allowed in state Terminated"),
        ("terminated", Box::new(|f: &Instance| step(f, 0.0, 0.1)), "fmi2DoStep: not allowed in state Terminated"),
        ("terminated", Box::new(|f: &Instance| set(f, "F", 1.0)), "fmi2SetReal: not allowed in state Terminated"),
    ];
    for (start, call, msg) in cases {
        let f = if start == "instantiated" { new() } else { ready() };
        if start == "terminated" {
            assert_eq!(f.terminate(), fmi2OK);
        }
        assert_eq!(call(&f), fmi2Error, "{msg}");
        assert_eq!(last_error(&f), msg);
        // fmi2Error puts the instance in the Error state: only Get/Reset/Free/state calls remain.
        assert_eq!(step(&f, 0.0, 0.1), fmi2Error);
        assert!(last_error(&f).contains("state Error"));
    }
}

#[test]
fn rejected_sets_change_nothing() {
    let f = ready();
    assert_eq!(set(&f, "F", 2.0), fmi2OK);
    let (fv, k) = (vr("F"), vr("k"));
    for (vrs, vals, msg) in [
        (vec![fv, k], vec![3.0, f64::NAN], "not finite"),
        (vec![fv, k], vec![3.0, f64::INFINITY], "not finite"),
        (vec![fv, k], vec![3.0, -1.0], "outside"),
        (vec![fv, 999], vec![3.0, 1.0], "unknown value reference 999"),
        (vec![fv, vr("substeps")], vec![3.0, 1.0], "is a Integer, not a Real"),
        (
            vec![fv, vr("x")],
            vec![3.0, 1.0],
            "x (vr 7, causality output, variability continuous) cannot be set in state StepComplete",
        ),
        (
            vec![fv, vr("m")],
            vec![3.0, 1.0],
            "m (vr 1, causality parameter, variability fixed) cannot be set in state StepComplete",
        ),
        (vec![fv, vr("time")], vec![3.0, 1.0], "time (vr 0, causality independent"),
    ] {
        let f = ready();
        assert_eq!(set(&f, "F", 2.0), fmi2OK);
        assert_eq!(f.set_real(&vrs, &vals), fmi2Error, "{msg}");
        assert!(last_error(&f).contains(msg), "{msg}: {}", last_error(&f));
        assert!(last_error(&f).starts_with("fmi2SetReal: "));
        assert_eq!(get(&f, "F"), 2.0, "{msg}");
        assert_eq!(get(&f, "k"), 4.0, "{msg}");
    }
    // A tunable parameter and an input may change between steps; a fixed one may before init.
    assert_eq!(set(&f, "k", 9.0), fmi2OK);
    let g = new();
    assert_eq!(set(&g, "m", 2.0), fmi2OK);
}

#[test]
fn integer_boolean_string_enumeration() {
    let (label, method) = (vr("label"), vr("method"));
    let f = new();
    assert_eq!(f.set_string(&[label], &[c"hello"]), fmi2OK);
    let set_string = f.functions().fmi2SetString;
    // SAFETY: one value reference and one (NULL) string pointer, which the FMU must reject.
    assert_eq!(unsafe { set_string(f.raw(), &label, 1, &null()) }, fmi2Error);
    let f = new();
    assert_eq!(f.set_integer(&[method], &[3]), fmi2Error); // not an item
    assert!(last_error(&f).contains("not an item of enumeration Integrator"));
    let f = new();
    assert_eq!(f.set_integer(&[vr("substeps")], &[0]), fmi2Error); // min 1
    let f = new();
    assert_eq!(f.set_integer(&[method], &[hydroarm_oscillator::EULER]), fmi2OK);
    assert_eq!(f.set_boolean(&[vr("damping_on")], &[fmi2False]), fmi2OK);
    assert_eq!(f.set_string(&[label], &[c"hello"]), fmi2OK);
    assert_eq!(setup(&f), fmi2OK);
    assert_eq!(f.enter_initialization_mode(), fmi2OK);
    assert_eq!(f.exit_initialization_mode(), fmi2OK);
    assert_eq!(get_int(&f, "method"), hydroarm_oscillator::EULER);
    let mut b = [7];
    assert_eq!(f.get_boolean(&[vr("damping_on")], &mut b), fmi2OK);
    assert_eq!(b[0], fmi2False);
    let mut p = [String::new()];
    assert_eq!(f.get_string(&[label], &mut p), fmi2OK);
    assert_eq!(p[0], "hello");
    // wrong type through Integer, Boolean
    assert_eq!(f.get_integer(&[vr("x")], &mut [0]), fmi2Error);
}

#[test]
fn null_arrays_and_nvr_zero() {
    let fns = *fmu().functions();
    let x = vr("x");
    let f = ready();
    // SAFETY (this test): NULL arrays with nvr = 0 are valid by the standard; the other NULLs are
    // what the FMU must detect, never dereference.
    unsafe {
        assert_eq!((fns.fmi2GetReal)(f.raw(), null(), 0, null_mut()), fmi2OK);
        assert_eq!((fns.fmi2SetReal)(f.raw(), null(), 0, null()), fmi2OK);
        assert_eq!((fns.fmi2GetString)(f.raw(), null(), 0, null_mut()), fmi2OK);
        assert_eq!((fns.fmi2GetReal)(f.raw(), null(), 1, null_mut()), fmi2Error);
    }
    assert!(last_error(&f).contains("NULL"));
    let f = ready();
    let mut v = 0.0;
    // SAFETY: as above.
    unsafe {
        assert_eq!((fns.fmi2GetReal)(f.raw(), &x, 1, &mut v), fmi2OK);
        assert_eq!((fns.fmi2SetReal)(f.raw(), &vr("F"), 1, null()), fmi2Error);
        // NULL instance: error, no crash.
        assert_eq!((fns.fmi2DoStep)(null_mut(), 0.0, 0.1, 0), fmi2Error);
        assert_eq!((fns.fmi2GetReal)(null_mut(), &x, 1, &mut v), fmi2Error);
        (fns.fmi2FreeInstance)(null_mut());
    }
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
        (0.5, 0.1, "currentCommunicationPoint 0.5 does not match the instance time 0"),
        (0.0, 10.5, "goes past the stop time 10"),
    ] {
        let f = ready();
        assert_eq!(step(&f, t, h), fmi2Error, "{msg}");
        assert!(last_error(&f).contains(msg), "{msg}: {}", last_error(&f));
        assert_eq!(get(&f, "time"), 0.0);
    }
    // Slightly inexact times are accepted.
    let f = ready();
    assert_eq!(step(&f, 0.0, 0.1), fmi2OK);
    assert_eq!(step(&f, 0.1 + 1e-12, 0.1), fmi2OK);
    assert_eq!(step(&f, 0.2 - 1e-12, 9.8 + 1e-12), fmi2OK); // up to the stop time
}

#[test]
fn failed_step_keeps_state_and_reset_recovers() {
    let f = ready();
    assert_eq!(step(&f, 0.0, 0.1), fmi2OK);
    let before = outputs(&f);
    assert_eq!(set(&f, "x_max", 0.5), fmi2OK); // x is ~0.98 after the step
    assert_eq!(step(&f, 0.1, 0.1), fmi2Error);
    assert!(last_error(&f).contains("exceeds x_max"));
    assert_eq!(outputs(&f), before);
    assert_eq!(f.reset(), fmi2OK);
    assert_eq!(setup(&f), fmi2OK);
    assert_eq!(f.enter_initialization_mode(), fmi2OK);
    assert_eq!(f.exit_initialization_mode(), fmi2OK);
    assert_eq!(get(&f, "x_max"), 1e6);
    assert_eq!(step(&f, 0.0, 0.1), fmi2OK);
    assert_eq!(outputs(&f), before);
}

#[test]
fn panic_is_caught_logged_and_the_instance_errs() {
    let f = new();
    assert_eq!(f.set_string(&[vr("label")], &[c"panic"]), fmi2OK);
    setup(&f);
    f.enter_initialization_mode();
    f.exit_initialization_mode();
    assert_eq!(step(&f, 0.0, 0.1), fmi2Error);
    assert!(last_error(&f).contains("fmi2DoStep: internal error (panic: label is \"panic\""), "{}", last_error(&f));
    assert_eq!(get(&f, "x"), 1.0);
}

#[test]
fn model_termination_is_discard_with_status() {
    let stop = vr("stop");
    let f = ready();
    assert_eq!(step(&f, 0.0, 0.1), fmi2OK);
    assert_eq!(f.set_boolean(&[stop], &[fmi2True]), fmi2OK);
    assert_eq!(step(&f, 0.1, 0.1), fmi2Discard);
    let mut b = 0;
    assert_eq!(f.get_boolean_status(fmi2Terminated, &mut b), fmi2OK);
    assert_eq!(b, fmi2True);
    let mut t = 0.0;
    assert_eq!(f.get_real_status(fmi2LastSuccessfulTime, &mut t), fmi2OK);
    assert!((t - 0.1).abs() < 1e-15);
    let mut s = 0;
    assert_eq!(f.get_status(fmi2DoStepStatus, &mut s), fmi2Discard);
    assert_eq!(step(&f, 0.1, 0.1), fmi2Error); // StepFailed: no more steps
    let f = ready();
    f.set_boolean(&[stop], &[fmi2True]);
    assert_eq!(step(&f, 0.0, 0.1), fmi2Discard);
    assert_eq!(f.terminate(), fmi2OK);
}

#[test]
fn unsupported_capabilities_are_errors() {
    let (fv, a) = (vr("F"), vr("a"));
    let f = ready();
    let mut dz = [0.0];
    assert_eq!(f.get_directional_derivative(&[fv], &[a], &[1.0], &mut dz), fmi2Error);
    assert!(last_error(&f).contains("providesDirectionalDerivative = false"));
    let f = ready();
    assert_eq!(f.set_real_input_derivatives(&[fv], &[1], &[1.0]), fmi2Error);
    let f = ready();
    assert_eq!(f.get_real_output_derivatives(&[a], &[1], &mut dz), fmi2Error);
}

#[test]
fn direct_feedthrough_is_visible_before_the_step() {
    let f = ready();
    assert_eq!(get(&f, "a"), -4.0);
    assert_eq!(set(&f, "F", 10.0), fmi2OK);
    assert_eq!(get(&f, "a"), 6.0);
    // In initialization mode too.
    let g = new();
    setup(&g);
    g.enter_initialization_mode();
    assert_eq!(set(&g, "x0", 2.0), fmi2OK);
    assert_eq!(get(&g, "x"), 2.0);
    assert_eq!(get(&g, "a"), -8.0);
}

#[test]
fn logging_filter_and_categories() {
    let f = ready();
    assert!(f.messages().is_empty(), "logging off: {:?}", f.messages());
    assert_eq!(f.set_debug_logging(true, &[c"logEvents"]), fmi2OK);
    assert_eq!(f.terminate(), fmi2OK);
    let m = f.messages();
    assert!(
        m.iter().any(|m| m.status == fmi2OK && m.category == "logEvents" && m.message.contains("terminated")),
        "{m:?}"
    );
    assert!(!m.iter().any(|m| m.category == "logCalls"));
    // all categories on (no category named: NULL array)
    let g = new();
    assert_eq!(g.set_debug_logging(true, &[]), fmi2OK);
    setup(&g);
    assert!(g.messages().iter().any(|m| m.category == "logCalls" && m.message.contains("fmi2SetupExperiment")));
    // unknown category: error, logged even though the filter is off for errors
    let h = new();
    assert_eq!(h.set_debug_logging(true, &[c"logNothing"]), fmi2Error);
    assert!(last_error(&h).contains("unknown log category \"logNothing\""));
    let h = new();
    let set_debug_logging = h.functions().fmi2SetDebugLogging;
    // SAFETY: one category announced but a NULL array, which the FMU must reject.
    assert_eq!(unsafe { set_debug_logging(h.raw(), fmi2True, 1, null()) }, fmi2Error);
}

fn run(f: &Instance, t0: f64, n: usize) -> Vec<[u64; 4]> {
    let mut out = Vec::new();
    let mut t = t0;
    for k in 0..n {
        assert_eq!(set(f, "F", (k as f64 * 0.37).sin()), fmi2OK);
        assert_eq!(step(f, t, 0.01), fmi2OK);
        t += 0.01;
        out.push(outputs(f));
    }
    out
}

#[test]
fn fmu_state_round_trip_replays_bit_identically() {
    let fns = *fmu().functions();
    let f = ready();
    run(&f, 0.0, 50);
    let mut s = f.get_fmu_state().unwrap(); // fmi2OK and a state
    let first = run(&f, 0.5, 100);
    assert_eq!(f.set_fmu_state(&s), fmi2OK);
    let again = run(&f, 0.5, 100);
    assert_eq!(first, again);

    // Serialize, deserialize into another instance, replay there.
    let bytes = f.serialize_fmu_state(&s).unwrap(); // size, then the bytes: both fmi2OK
    let size = bytes.len();
    let g = new();
    let s2 = g.deserialize_fmu_state(&bytes).unwrap();
    assert_eq!(g.set_fmu_state(&s2), fmi2OK);
    assert_eq!(run(&g, 0.5, 100), first);
    // Overwriting an existing state object, then freeing both.
    assert_eq!(f.update_fmu_state(&mut s), fmi2OK);
    let (mut s, mut s2) = (s.into_raw(), s2.into_raw());
    // SAFETY (here and below): states of these instances, freed once; then NULL states, NULL
    // and corrupted data, which the FMU must handle.
    unsafe {
        assert_eq!((fns.fmi2FreeFMUstate)(f.raw(), &mut s), fmi2OK);
        assert!(s.is_null());
        assert_eq!((fns.fmi2FreeFMUstate)(g.raw(), &mut s2), fmi2OK);
        assert_eq!((fns.fmi2FreeFMUstate)(g.raw(), &mut s2), fmi2OK); // NULL state: nothing to do
    }

    // Corrupted data is refused with a message.
    let h = new();
    let mut s3: fmi2FMUstate = null_mut();
    let mut bad = bytes.clone();
    bad[0] ^= 0x7f;
    assert_eq!(unsafe { (fns.fmi2DeSerializeFMUstate)(h.raw(), bad.as_ptr().cast(), size, &mut s3) }, fmi2Error);
    assert!(last_error(&h).contains("bad magic"));
    let h = new();
    assert_eq!(unsafe { (fns.fmi2DeSerializeFMUstate)(h.raw(), bytes.as_ptr().cast(), size - 3, &mut s3) }, fmi2Error);
    assert!(last_error(&h).contains("truncated"), "{}", last_error(&h));
    let h = new();
    let mut out = vec![0u8; size];
    assert_eq!(unsafe { (fns.fmi2SerializeFMUstate)(h.raw(), null_mut(), out.as_mut_ptr().cast(), size) }, fmi2Error);
    assert!(s3.is_null());
}

#[test]
fn set_state_recovers_from_error() {
    let f = ready();
    run(&f, 0.0, 10);
    let s = f.get_fmu_state().unwrap();
    let expect = run(&f, 0.1, 10);
    assert_eq!(step(&f, 5.0, 0.1), fmi2Error); // wrong time: Error state
    assert_eq!(f.set_fmu_state(&s), fmi2OK);
    assert_eq!(run(&f, 0.1, 10), expect);
    s.free();
}

#[test]
fn eight_threads_match_one_alone() {
    let reference = {
        let f = ready();
        run(&f, 0.0, 500)
    };
    let results: Vec<_> = (0..8)
        .map(|_| {
            std::thread::spawn(|| {
                let f = ready();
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
    let a = ready();
    let b = ready();
    assert_eq!(set(&a, "F", 5.0), fmi2OK);
    step(&a, 0.0, 0.1);
    step(&b, 0.0, 0.1);
    assert_ne!(get(&a, "x"), get(&b, "x"));
    let c = ready();
    step(&c, 0.0, 0.1);
    assert_eq!(outputs(&b), outputs(&c));
}

/// An fmi2FMUstate is looked up among the instance's own states, never dereferenced: a state
/// of another instance and an address that is no state at all (unmapped: dereferenced, it
/// would crash this test) are fmi2Error for every state call, and the state is untouched;
/// states the host never frees are freed by fmi2FreeInstance (FMI 2.0, 2.1.5; the fuzz
/// targets' LeakSanitizer checks it).
#[test]
fn fmu_states_belong_to_their_instance() {
    let fns = *fmu().functions();
    let (f, g) = (ready(), ready());
    let s = f.get_fmu_state().unwrap().into_raw();
    let junk = 16usize as fmi2FMUstate;
    // SAFETY: valid instances; the state pointers are what is under test.
    unsafe {
        for p in [s, junk] {
            assert_eq!((fns.fmi2SetFMUstate)(g.raw(), p), fmi2Error);
            assert!(last_error(&g).contains("not an FMU state of this instance"), "{}", last_error(&g));
            let mut n = 0usize;
            assert_eq!((fns.fmi2SerializedFMUstateSize)(g.raw(), p, &mut n), fmi2Error);
            let mut b = [0u8; 8];
            assert_eq!((fns.fmi2SerializeFMUstate)(g.raw(), p, b.as_mut_ptr().cast(), 8), fmi2Error);
            let mut q = p;
            assert_eq!((fns.fmi2GetFMUstate)(g.raw(), &mut q), fmi2Error);
            assert_eq!((fns.fmi2FreeFMUstate)(g.raw(), &mut q), fmi2Error);
            assert_eq!(q, p, "a refused call changed the host's pointer");
        }
        assert_eq!((fns.fmi2SetFMUstate)(f.raw(), s), fmi2OK, "the state is still f's");
        let mut s2: fmi2FMUstate = null_mut();
        assert_eq!((fns.fmi2GetFMUstate)(f.raw(), &mut s2), fmi2OK);
    }
    drop(f); // fmi2FreeInstance frees s and s2
}
