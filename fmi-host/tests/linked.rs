//! The harness over the example oscillator FMU linked into the test: the function table, the
//! model description, values by name and by value reference, the recorded log, the
//! communication point, FMU states, and the errors a master quotes.
use hydroarm_fmi_export::types::*;
use hydroarm_fmi_host::{static_functions, BaseType, Causality, Error, Fmi2Functions, Fmu, Instance, Variability};
use std::ffi::CStr;

fn oscillator() -> Fmu {
    let xml = hydroarm_oscillator::model_description().unwrap();
    Fmu::from_static(static_functions!(hydroarm_oscillator::fmi2_abi), &xml).unwrap()
}

fn ready(fmu: &Fmu) -> Instance {
    let f = fmu.instantiate("osc", false).unwrap();
    f.initialize(0.0, Some(10.0)).unwrap();
    f
}

#[test]
fn the_table_lists_the_34_functions_of_the_standard() {
    assert_eq!(Fmi2Functions::NAMES.len(), 34);
    assert_eq!(Fmi2Functions::NAMES[0], "fmi2GetTypesPlatform");
    assert_eq!(Fmi2Functions::NAMES[33], "fmi2GetStringStatus");
    let f = oscillator();
    // SAFETY: both return a static NUL-terminated string.
    let (version, platform) = unsafe {
        (CStr::from_ptr((f.functions().fmi2GetVersion)()), CStr::from_ptr((f.functions().fmi2GetTypesPlatform)()))
    };
    assert_eq!((version.to_str().unwrap(), platform.to_str().unwrap()), ("2.0", "default"));
}

#[test]
fn description_names_every_variable() {
    let fmu = oscillator();
    let md = fmu.description();
    assert_eq!(md.model_identifier().unwrap(), "hydroarm_oscillator");
    assert!(md.guid.starts_with('{'), "{}", md.guid);
    let x = md.variable("x").unwrap();
    assert_eq!((x.causality, x.base_type), (Causality::Output, BaseType::Real));
    let m = md.variable("method").unwrap();
    assert_eq!((m.base_type, m.variability), (BaseType::Enumeration, Variability::Tunable));
    assert_eq!(fmu.vr("x"), x.value_reference);
    assert_eq!(md.variables.iter().filter(|v| v.causality == Causality::Input).count(), 2);
}

#[test]
fn values_by_name_and_by_value_reference() {
    let fmu = oscillator();
    let f = fmu.instantiate("osc", false).unwrap();
    f.set("label", "hello").unwrap();
    f.set("method", hydroarm_oscillator::EULER).unwrap();
    f.set("damping_on", false).unwrap();
    f.set("m", 2.0).unwrap();
    f.initialize(0.0, None).unwrap();
    assert_eq!(f.get::<String>("label").unwrap(), "hello");
    assert_eq!(f.get::<i32>("method").unwrap(), hydroarm_oscillator::EULER);
    assert!(!f.get::<bool>("damping_on").unwrap());
    assert_eq!(f.get::<f64>("m").unwrap(), 2.0);
    // the same through the value references, several at once
    let vrs = [fmu.vr("m"), fmu.vr("k"), fmu.vr("x")];
    let mut v = [0.0; 3];
    assert_eq!(f.get_real(&vrs, &mut v), fmi2OK);
    assert_eq!(v, [2.0, 4.0, 1.0]);
    let mut s = [String::new()];
    assert_eq!(f.get_string(&[fmu.vr("label")], &mut s), fmi2OK);
    assert_eq!(s[0], "hello");
    // Names a master cannot use are errors before any call.
    let e = f.get::<f64>("no_such").unwrap_err();
    assert!(matches!(e, Error::Argument(_)) && e.to_string().contains("no_such"), "{e}");
    let e = f.get::<bool>("x").unwrap_err();
    assert!(e.to_string().contains("x is a Real, not a Boolean"), "{e}");
    assert!(f.set("label", "a\0b").is_err());
}

#[test]
fn a_failed_call_is_an_error_with_the_message_the_fmu_logged() {
    let fmu = oscillator();
    let f = ready(&fmu);
    // x is an output: setting it is refused by the FMU, whose message the error quotes.
    let e = f.set("x", 1.0).unwrap_err();
    assert_eq!(e.status(), Some(fmi2Error));
    let text = e.to_string();
    assert!(text.starts_with("osc: fmi2SetReal returned fmi2Error: fmi2SetReal: "), "{text}");
    assert!(text.contains("cannot be set in state StepComplete"), "{text}");
    let last = f.last_error().unwrap();
    assert_eq!((last.status, last.category.as_str()), (fmi2Error, "logStatusError"));
    assert_eq!(f.messages().len(), 1);
    assert!(f.check(fmi2Warning, "fmi2DoStep").is_ok());
    // an instance the FMU refuses: the messages of fmi2Instantiate
    let e = fmu.instantiate_with(Some(c"x"), fmi2CoSimulation, c"{wrong}", false).err().unwrap();
    assert_eq!(e.len(), 1);
    assert!(e[0].message.contains("GUID"), "{e:?}");
}

#[test]
fn the_communication_point_follows_successful_steps() {
    let fmu = oscillator();
    let f = ready(&fmu);
    assert_eq!(f.time(), 0.0);
    for _ in 0..3 {
        assert_eq!(f.step(0.1), fmi2OK);
    }
    assert_eq!(f.time(), 0.1 + 0.1 + 0.1);
    assert_eq!(f.step(100.0), fmi2Error); // past the stop time: the point stays
    assert_eq!(f.time(), 0.1 + 0.1 + 0.1);
    let g = ready(&fmu);
    assert_eq!(g.do_step(0.0, 0.25, true), fmi2OK);
    assert_eq!(g.time(), 0.25);
    // Debug logging on: the calls are logged as they happen.
    assert_eq!(g.set_debug_logging(true, &[]), fmi2OK);
    assert_eq!(g.step(0.25), fmi2OK);
    assert!(g.messages().iter().any(|m| m.category == "logCalls" && m.message.contains("fmi2DoStep")));
}

#[test]
fn fmu_states_restore_and_serialize_between_instances() {
    let fmu = oscillator();
    let f = ready(&fmu);
    let run = |f: &Instance| -> Vec<u64> {
        (0..20)
            .map(|k| {
                f.set("F", (k as f64 * 0.3).sin()).unwrap();
                assert_eq!(f.step(0.01), fmi2OK);
                f.get::<f64>("x").unwrap().to_bits()
            })
            .collect()
    };
    run(&f);
    let saved = f.get_fmu_state().unwrap();
    let t = f.time();
    let first = run(&f);
    assert_eq!(f.set_fmu_state(&saved), fmi2OK);
    f.set_time(t);
    assert_eq!(run(&f), first);
    let bytes = f.serialize_fmu_state(&saved).unwrap();
    assert!(!bytes.is_empty());
    let g = fmu.instantiate("other", false).unwrap();
    let restored = g.deserialize_fmu_state(&bytes).unwrap();
    assert_eq!(g.set_fmu_state(&restored), fmi2OK);
    g.set_time(t);
    assert_eq!(run(&g), first);
    assert_eq!(restored.free(), fmi2OK);
    let mut again = f.get_fmu_state().unwrap();
    assert_eq!(f.update_fmu_state(&mut again), fmi2OK);
    drop(again); // freed by the drop
    let e = g.deserialize_fmu_state(&bytes[..bytes.len() - 3]).err().unwrap();
    assert_eq!(e.status(), Some(fmi2Error));
    assert!(e.to_string().contains("truncated"), "{e}");
}

#[test]
#[should_panic(expected = "with the instance that made it")]
fn a_state_of_another_instance_is_refused() {
    let fmu = oscillator();
    let (f, g) = (ready(&fmu), ready(&fmu));
    let s = f.get_fmu_state().unwrap();
    g.set_fmu_state(&s);
}

#[test]
fn unsupported_calls_return_their_status() {
    let fmu = oscillator();
    let f = ready(&fmu);
    let (fv, av) = (fmu.vr("F"), fmu.vr("a"));
    let mut dz = [0.0];
    assert_eq!(f.get_directional_derivative(&[av], &[fv], &[1.0], &mut dz), fmi2Error);
    assert_eq!(f.set_real_input_derivatives(&[fv], &[1], &[1.0]), fmi2Error);
    assert_eq!(f.get_real_output_derivatives(&[av], &[1], &mut dz), fmi2Error);
    // The model ends the run: fmi2Discard, then the status calls say so.
    let g = ready(&fmu);
    g.set("stop", true).unwrap();
    assert_eq!(g.step(0.1), fmi2Discard);
    assert_eq!(g.time(), 0.0);
    let (mut s, mut b) = (fmi2OK, fmi2False);
    assert_eq!(g.get_status(fmi2DoStepStatus, &mut s), fmi2Discard);
    assert_eq!(g.get_boolean_status(fmi2Terminated, &mut b), fmi2OK);
    assert_eq!(b, fmi2True);
}
