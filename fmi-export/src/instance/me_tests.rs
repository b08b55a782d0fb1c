//! The Model Exchange operations on the test model [`Spring`] (states x, v): the modes, the
//! state vector and derivatives through the declarations, the checks of nx / ni / values /
//! time, the FMU state; and through the C ABI the refusal of the other interface's calls.
use super::test_model::{Spring, Sum};
use super::*;
use crate::testing::Log;
use crate::types::*;

fn logger(log: &Log) -> Logger {
    Logger::new(crate::testing::logger(), log as *const Log as *mut std::ffi::c_void, "t", false)
}

/// An ME instance of `Spring` in ContinuousTimeMode at t = 0.
fn continuous(log: &Log) -> Instance<Spring> {
    let mut i = Instance::<Spring>::in_process_as(logger(log), Interface::ModelExchange).unwrap();
    i.setup_experiment(None, 0.0, None).unwrap();
    i.enter_initialization().unwrap();
    i.exit_initialization().unwrap();
    assert_eq!(i.state(), MachineState::EventMode);
    assert_eq!(i.new_discrete_states().unwrap(), model_exchange::EventInfo::default());
    i.enter_continuous_time_mode().unwrap();
    i
}

fn last(log: &Log) -> String {
    log.lock().unwrap().last().map(|m| m.2.clone()).unwrap_or_default()
}

#[test]
fn states_and_derivatives_follow_the_declarations() {
    let log = Log::default();
    let mut i = continuous(&log);
    assert_eq!((i.continuous_states(), i.event_indicators()), (2, 0));
    let mut x = [f64::NAN; 2];
    i.get_continuous_states(&mut x).unwrap();
    assert_eq!(x, [1.0, 0.0]);
    i.set_real(&[1], &[0.5]).unwrap(); // u, a continuous input: settable in ContinuousTimeMode
    i.set_time(0.25).unwrap();
    i.set_continuous_states(&[0.75, -2.0]).unwrap();
    let mut dx = [f64::NAN; 2];
    i.get_derivatives(&mut dx).unwrap();
    assert_eq!(dx, [-2.0, 0.5 - 4.0 * 0.75]);
    let mut y = [0.0; 3];
    i.get_real(&[2, 3, 4], &mut y).unwrap(); // x, v, a as outputs
    assert_eq!(y, [0.75, -2.0, dx[1]]);
    assert_eq!(i.time(), 0.25);
    assert_eq!(i.completed_integrator_step().unwrap(), (false, false));
    assert_eq!(i.model().completed, 1);
    let mut nominal = [0.0; 2];
    i.get_nominals(&mut nominal).unwrap();
    assert_eq!(nominal, [1.0, 1.0]);
    i.get_event_indicators(&mut []).unwrap();
    // The tunable stiffness only in EventMode.
    assert!(i.set_real(&[5], &[2.0]).is_err());
    i.enter_event_mode().unwrap();
    i.set_real(&[5], &[2.0]).unwrap();
    i.enter_continuous_time_mode().unwrap();
    i.get_derivatives(&mut dx).unwrap();
    assert_eq!(dx, [-2.0, 0.5 - 2.0 * 0.75]);
    i.terminate().unwrap();
    assert_eq!(i.state(), MachineState::Terminated);
}

/// nx and ni other than the model's, a non-finite state, time backwards before the last
/// accepted point (but forward of it after going back within a step is fine): refused with
/// a message, and nothing changed.
#[test]
fn lengths_values_and_time_are_checked() {
    let log = Log::default();
    let mut i = continuous(&log);
    let mut three = [0.0; 3];
    assert!(i.get_derivatives(&mut three).is_err());
    assert_eq!(last(&log), "fmi2GetDerivatives: nx = 3, but this FMU has 2");
    assert!(i.get_continuous_states(&mut three[..1]).is_err());
    assert!(i.get_nominals(&mut []).is_err());
    assert!(i.set_continuous_states(&[1.0]).is_err());
    assert_eq!(last(&log), "fmi2SetContinuousStates: nx = 1, but this FMU has 2");
    assert!(i.get_event_indicators(&mut three[..1]).is_err());
    assert_eq!(last(&log), "fmi2GetEventIndicators: ni = 1, but this FMU has 0");
    for bad in [f64::NAN, f64::INFINITY] {
        assert!(i.set_continuous_states(&[0.5, bad]).is_err());
        assert!(last(&log).starts_with("fmi2SetContinuousStates: x[1] (v) = "), "{}", last(&log));
    }
    assert_eq!((i.model().x, i.model().v), (1.0, 0.0));
    assert!(i.set_time(f64::NAN).is_err());
    i.set_time(0.5).unwrap();
    i.set_time(0.3).unwrap(); // back within the step not yet completed
    i.completed_integrator_step().unwrap();
    assert!(i.set_time(0.2).is_err());
    assert!(last(&log).contains("before the last accepted time 0.3 s"), "{}", last(&log));
    assert_eq!(i.time(), 0.3);
}

/// The FMU state of an ME instance: restored and serialized with its mode and time; a CS
/// instance's state is refused by an ME instance (its StepComplete is not an ME state).
#[test]
fn fmu_state_keeps_the_mode_and_refuses_the_other_interface() {
    let log = Log::default();
    let mut i = continuous(&log);
    i.set_time(0.5).unwrap();
    i.set_continuous_states(&[0.25, 1.5]).unwrap();
    i.completed_integrator_step().unwrap();
    let snap = i.snapshot();
    let bytes = i.serialize(&snap);
    i.set_time(0.75).unwrap();
    i.set_continuous_states(&[0.0, 0.0]).unwrap();
    i.restore(&snap).unwrap();
    let mut x = [0.0; 2];
    i.get_continuous_states(&mut x).unwrap();
    assert_eq!((x, i.time(), i.state()), ([0.25, 1.5], 0.5, MachineState::ContinuousTimeMode));
    let s = i.deserialize(&bytes).unwrap();
    assert_eq!((s.model().x, s.model().v), (0.25, 1.5));
    // A Co-Simulation instance's state.
    let mut cs = Instance::<Spring>::in_process(logger(&log)).unwrap();
    cs.enter_initialization().unwrap();
    cs.exit_initialization().unwrap();
    let cs_bytes = cs.serialize(&cs.snapshot());
    let e = i.restore(&cs.snapshot()).unwrap_err();
    assert_eq!(e, "the FMU state is in state StepComplete, which a Model Exchange instance has not");
    assert!(i.deserialize(&cs_bytes).err().is_some_and(|e| e.0.contains("StepComplete")));
    // And a CS-only model has no ME instance.
    assert!(Instance::<Sum>::in_process_as(logger(&log), Interface::ModelExchange).is_err());
}

/// Through the C ABI: an ME call on a CS instance and a CS call on an ME instance are errors
/// naming both interfaces; a wrong fmuType is refused at fmi2Instantiate.
#[test]
fn the_other_interface_is_refused() {
    let log = Log::default();
    let cs = Instance::<Spring>::in_process(logger(&log)).unwrap();
    let me = Instance::<Spring>::in_process_as(logger(&log), Interface::ModelExchange).unwrap();
    let (cs, me) = (Box::into_raw(Box::new(cs)) as fmi2Component, Box::into_raw(Box::new(me)) as fmi2Component);
    let mut x = [0.0; 2];
    // SAFETY: live instances of this library made above, freed below.
    unsafe {
        assert_eq!(crate::abi::get_nominals_of_continuous_states::<Spring>(cs, x.as_mut_ptr(), 2), fmi2Error);
        assert_eq!(
            last(&log),
            "fmi2GetNominalsOfContinuousStates: a Model Exchange function, but this instance was instantiated for Co-Simulation"
        );
        assert_eq!(crate::abi::get_nominals_of_continuous_states::<Spring>(me, x.as_mut_ptr(), 2), fmi2OK);
        assert_eq!(crate::abi::get_nominals_of_continuous_states::<Spring>(me, std::ptr::null_mut(), 2), fmi2Error);
        assert_eq!(last(&log), "fmi2GetNominalsOfContinuousStates: x_nominal is NULL with nx > 0");
        crate::abi::reset::<Spring>(me);
        let mut v = 0;
        assert_eq!(crate::abi::get_status::<Spring>(me, fmi2DoStepStatus, &mut v), fmi2Error);
        assert_eq!(
            last(&log),
            "fmi2GetStatus: a Co-Simulation function, but this instance was instantiated for Model Exchange"
        );
        crate::abi::free_instance::<Spring>(cs);
        crate::abi::free_instance::<Spring>(me);
    }
}
