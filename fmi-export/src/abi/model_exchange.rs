//! The Model Exchange functions (fmi2Functions.h, FMI 2.0 section 3.2): the C arrays as
//! slices (NULL with a nonzero length refused, the length checked against nx / ni by the
//! instance), then the checked operations of the instance ([`crate::instance`]).
#![allow(clippy::missing_safety_doc)]
use super::{slice, slice_mut, st, with};
use crate::model::FmuModel;
use crate::state::Call;
use crate::types::*;

fn b(x: bool) -> fmi2Boolean {
    if x {
        fmi2True
    } else {
        fmi2False
    }
}

pub unsafe fn enter_event_mode<M: FmuModel>(c: fmi2Component) -> fmi2Status {
    unsafe { with::<M>(c, Call::EnterEventMode, |i| st(i.enter_event_mode())) }
}

pub unsafe fn new_discrete_states<M: FmuModel>(c: fmi2Component, info: *mut fmi2EventInfo) -> fmi2Status {
    unsafe {
        with::<M>(c, Call::NewDiscreteStates, |i| {
            if info.is_null() {
                return st(i.err(Call::NewDiscreteStates, "fmi2eventInfo is NULL"));
            }
            match i.new_discrete_states() {
                Ok(e) => {
                    *info = fmi2EventInfo {
                        newDiscreteStatesNeeded: b(e.new_discrete_states_needed),
                        terminateSimulation: b(e.terminate_simulation),
                        nominalsOfContinuousStatesChanged: b(e.nominals_of_continuous_states_changed),
                        valuesOfContinuousStatesChanged: b(e.values_of_continuous_states_changed),
                        nextEventTimeDefined: b(e.next_event_time.is_some()),
                        nextEventTime: e.next_event_time.unwrap_or(0.0),
                    };
                    fmi2OK
                }
                Err(_) => fmi2Error,
            }
        })
    }
}

pub unsafe fn enter_continuous_time_mode<M: FmuModel>(c: fmi2Component) -> fmi2Status {
    unsafe { with::<M>(c, Call::EnterContinuousTimeMode, |i| st(i.enter_continuous_time_mode())) }
}

pub unsafe fn completed_integrator_step<M: FmuModel>(
    c: fmi2Component,
    _no_set_fmu_state_prior: fmi2Boolean,
    enter_event_mode: *mut fmi2Boolean,
    terminate_simulation: *mut fmi2Boolean,
) -> fmi2Status {
    unsafe {
        with::<M>(c, Call::CompletedIntegratorStep, |i| {
            if enter_event_mode.is_null() || terminate_simulation.is_null() {
                return st(i.err(Call::CompletedIntegratorStep, "enterEventMode or terminateSimulation is NULL"));
            }
            match i.completed_integrator_step() {
                Ok((event, terminate)) => {
                    *enter_event_mode = b(event);
                    *terminate_simulation = b(terminate);
                    fmi2OK
                }
                Err(_) => fmi2Error,
            }
        })
    }
}

pub unsafe fn set_time<M: FmuModel>(c: fmi2Component, time: fmi2Real) -> fmi2Status {
    unsafe { with::<M>(c, Call::SetTime, |i| st(i.set_time(time))) }
}

pub unsafe fn set_continuous_states<M: FmuModel>(c: fmi2Component, x: *const fmi2Real, nx: usize) -> fmi2Status {
    unsafe {
        with::<M>(c, Call::SetContinuousStates, |i| match slice(x, nx) {
            Some(x) => st(i.set_continuous_states(x)),
            None => st(i.err(Call::SetContinuousStates, "x is NULL with nx > 0")),
        })
    }
}

/// The functions that fill an array of nx (or ni) Reals.
macro_rules! get_array {
    ($fname:ident, $call:expr, $method:ident, $what:literal) => {
        pub unsafe fn $fname<M: FmuModel>(c: fmi2Component, out: *mut fmi2Real, n: usize) -> fmi2Status {
            unsafe {
                with::<M>(c, $call, |i| match slice_mut(out, n) {
                    Some(out) => st(i.$method(out)),
                    None => st(i.err($call, $what)),
                })
            }
        }
    };
}

get_array!(get_derivatives, Call::GetDerivatives, get_derivatives, "derivatives is NULL with nx > 0");
get_array!(get_event_indicators, Call::GetEventIndicators, get_event_indicators, "eventIndicators is NULL with ni > 0");
get_array!(get_continuous_states, Call::GetContinuousStates, get_continuous_states, "x is NULL with nx > 0");
get_array!(
    get_nominals_of_continuous_states,
    Call::GetNominalsOfContinuousStates,
    get_nominals,
    "x_nominal is NULL with nx > 0"
);
