//! fmi2Instantiate .. fmi2FreeInstance: the life of an instance, its steps and status queries.
#![allow(clippy::missing_safety_doc, clippy::too_many_arguments)]
use super::{cstr, slice, st, with};
use crate::instance::{Instance, INSTANCE_MAGIC};
use crate::logging::{Category, Logger};
use crate::model::FmuModel;
use crate::state::{Call, Interface};
use crate::table::Shared;
use crate::types::*;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::Arc;

pub unsafe fn instantiate<M: FmuModel>(
    name: fmi2String,
    fmu_type: fmi2Type,
    fmu_guid: fmi2String,
    _resource_location: fmi2String,
    functions: *const fmi2CallbackFunctions,
    _visible: fmi2Boolean,
    logging_on: fmi2Boolean,
    shared: &Shared<M>,
) -> fmi2Component {
    let r = catch_unwind(AssertUnwindSafe(|| {
        if functions.is_null() {
            return std::ptr::null_mut();
        }
        // SAFETY: non-null, points to the host's callback struct.
        let f = unsafe { *functions };
        if f.logger.is_none() {
            return std::ptr::null_mut();
        }
        let name_s = unsafe { cstr(name) };
        let logger = Logger::new(f.logger, f.componentEnvironment, name_s.unwrap_or(""), logging_on != 0);
        let fail = |m: String| {
            logger.error(&format!("fmi2Instantiate: {m}"));
            std::ptr::null_mut()
        };
        match name_s {
            None if name.is_null() => return fail("instanceName is NULL".into()),
            None => return fail("instanceName is not valid UTF-8".into()),
            Some("") => return fail("instanceName is empty".into()),
            Some(_) => {}
        }
        let interface = if fmu_type == fmi2CoSimulation {
            Interface::CoSimulation
        } else if fmu_type == fmi2ModelExchange && M::info().model_exchange {
            Interface::ModelExchange
        } else if fmu_type == fmi2ModelExchange {
            return fail("fmuType fmi2ModelExchange (0): this FMU is Co-Simulation only (fmi2CoSimulation = 1)".into());
        } else {
            return fail(format!("fmuType {fmu_type} is neither fmi2ModelExchange (0) nor fmi2CoSimulation (1)"));
        };
        let (table, ours) = match shared.get() {
            Ok(built) => built,
            Err(e) => return fail(e.to_string()),
        };
        match unsafe { cstr(fmu_guid) } {
            Some(g) if g == ours => {}
            Some(g) => return fail(format!("GUID {g} does not match this FMU's {ours}")),
            None => return fail("fmuGUID is NULL".into()),
        }
        let model = match table.new_model() {
            Ok(m) => m,
            Err(e) => return fail(e.0),
        };
        let inst = Box::new(Instance::<M>::new(logger, ours.to_string(), Arc::clone(table), model, interface));
        inst.logger.log_args(Category::Events, format_args!("instantiated for {}", interface.name()));
        Box::into_raw(inst) as fmi2Component
    }));
    r.unwrap_or(std::ptr::null_mut())
}

pub unsafe fn free_instance<M: FmuModel>(c: fmi2Component) {
    if c.is_null() {
        return;
    }
    let _ = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: see `with`.
        let inst = unsafe { &mut *(c as *mut Instance<M>) };
        if inst.magic != INSTANCE_MAGIC {
            return;
        }
        inst.magic = 0;
        // SAFETY: created by Box::into_raw in `instantiate`; the host frees it once.
        drop(unsafe { Box::from_raw(c as *mut Instance<M>) });
    }));
}

pub unsafe fn set_debug_logging<M: FmuModel>(
    c: fmi2Component,
    on: fmi2Boolean,
    n: usize,
    cats: *const fmi2String,
) -> fmi2Status {
    unsafe {
        with::<M>(c, Call::SetDebugLogging, |i| {
            let call = Call::SetDebugLogging;
            let Some(cats) = slice(cats, n) else {
                return st(i.err(call, "categories is NULL with nCategories > 0"));
            };
            let mut names = Vec::with_capacity(n);
            for &p in cats {
                match cstr(p) {
                    Some(s) if crate::logging::CATEGORIES.iter().any(|(c, _)| *c == s) => names.push(s),
                    Some(s) => return st(i.err(call, format!("unknown log category \"{s}\""))),
                    None => return st(i.err(call, "a category is NULL")),
                }
            }
            if names.is_empty() {
                i.logger.set_all(on != 0);
            }
            for s in names {
                i.logger.set_category(s, on != 0);
            }
            fmi2OK
        })
    }
}

pub unsafe fn setup_experiment<M: FmuModel>(
    c: fmi2Component,
    tol_def: fmi2Boolean,
    tol: fmi2Real,
    start: fmi2Real,
    stop_def: fmi2Boolean,
    stop: fmi2Real,
) -> fmi2Status {
    unsafe {
        with::<M>(c, Call::SetupExperiment, |i| {
            st(i.setup_experiment((tol_def != 0).then_some(tol), start, (stop_def != 0).then_some(stop)))
        })
    }
}

pub unsafe fn enter_initialization_mode<M: FmuModel>(c: fmi2Component) -> fmi2Status {
    unsafe { with::<M>(c, Call::EnterInitializationMode, |i| st(i.enter_initialization())) }
}

pub unsafe fn exit_initialization_mode<M: FmuModel>(c: fmi2Component) -> fmi2Status {
    unsafe { with::<M>(c, Call::ExitInitializationMode, |i| st(i.exit_initialization())) }
}

pub unsafe fn terminate<M: FmuModel>(c: fmi2Component) -> fmi2Status {
    unsafe { with::<M>(c, Call::Terminate, |i| st(i.terminate())) }
}

pub unsafe fn reset<M: FmuModel>(c: fmi2Component) -> fmi2Status {
    unsafe { with::<M>(c, Call::Reset, |i| st(i.reset())) }
}

pub unsafe fn do_step<M: FmuModel>(
    c: fmi2Component,
    t: fmi2Real,
    h: fmi2Real,
    _no_set_prior: fmi2Boolean,
) -> fmi2Status {
    unsafe { with::<M>(c, Call::DoStep, |i| i.do_step(t, h).unwrap_or(fmi2Error)) }
}

pub unsafe fn cancel_step<M: FmuModel>(c: fmi2Component) -> fmi2Status {
    // Never allowed: doStep is synchronous, so there is no step in progress (table mask 0).
    unsafe { with::<M>(c, Call::CancelStep, |_| fmi2Error) }
}

unsafe fn status_common<M: FmuModel, T>(
    c: fmi2Component,
    call: Call,
    value: *mut T,
    f: impl FnOnce(&Instance<M>) -> Option<T>,
) -> fmi2Status {
    unsafe {
        with::<M>(c, call, |i| {
            if value.is_null() {
                return st(i.err(call, "value is NULL"));
            }
            match f(i) {
                Some(v) => {
                    *value = v;
                    fmi2OK
                }
                None => {
                    i.logger.log_args(
                        Category::StatusDiscard,
                        format_args!("{}: this status kind is not available (synchronous doStep)", call.name()),
                    );
                    fmi2Discard
                }
            }
        })
    }
}

pub unsafe fn get_status<M: FmuModel>(c: fmi2Component, _kind: fmi2StatusKind, value: *mut fmi2Status) -> fmi2Status {
    unsafe { status_common::<M, fmi2Status>(c, Call::GetStatus, value, |_| None) }
}

pub unsafe fn get_real_status<M: FmuModel>(c: fmi2Component, kind: fmi2StatusKind, value: *mut fmi2Real) -> fmi2Status {
    unsafe {
        status_common::<M, fmi2Real>(c, Call::GetRealStatus, value, |i| {
            (kind == fmi2LastSuccessfulTime).then(|| i.last_successful_time())
        })
    }
}

pub unsafe fn get_integer_status<M: FmuModel>(
    c: fmi2Component,
    _kind: fmi2StatusKind,
    value: *mut fmi2Integer,
) -> fmi2Status {
    unsafe { status_common::<M, fmi2Integer>(c, Call::GetIntegerStatus, value, |_| None) }
}

pub unsafe fn get_boolean_status<M: FmuModel>(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    unsafe {
        status_common::<M, fmi2Boolean>(c, Call::GetBooleanStatus, value, |i| {
            (kind == fmi2Terminated).then(|| i.terminated_by_model() as fmi2Boolean)
        })
    }
}

pub unsafe fn get_string_status<M: FmuModel>(
    c: fmi2Component,
    _kind: fmi2StatusKind,
    value: *mut fmi2String,
) -> fmi2Status {
    unsafe { status_common::<M, fmi2String>(c, Call::GetStringStatus, value, |_| None) }
}
