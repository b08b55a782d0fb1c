//! The pointer-checking layer: one generic function per FMI 2.0 call, by concept:
//! [`lifecycle`] (instantiation, setup, initialisation, steps, termination, status),
//! [`model_exchange`] (the Model Exchange modes, time, states and derivatives),
//! [`values`] (fmi2Get*/fmi2Set*), [`snapshot`] (FMU state), [`derivatives`] (the optional
//! derivative capabilities, [`crate::derivatives`]) and [`export`] (the `export_fmi2!` macro that emits
//! the `extern "C"` shims). Each function checks the instance pointer and the state table,
//! turns C arrays into slices (nvr = 0 with NULL arrays is fine), runs the safe operation under
//! `catch_unwind`, logs, and returns the status. A call that returns fmi2Error leaves the
//! instance in the Error state (FMI 2.0, 2.1.3); from there fmi2SetFMUstate, fmi2Reset or
//! fmi2FreeInstance continue.
#![allow(clippy::missing_safety_doc, clippy::too_many_arguments)]
mod derivatives;
mod export;
mod lifecycle;
mod model_exchange;
mod snapshot;
mod values;

pub use derivatives::*;
pub use export::artifact;
pub use lifecycle::*;
pub use model_exchange::*;
pub use snapshot::*;
pub use values::*;

use crate::instance::{Instance, INSTANCE_MAGIC};
use crate::logging::Category;
use crate::model::FmuModel;
use crate::state::{Call, MachineState};
use crate::types::*;
use std::ffi::{c_char, CStr};
use std::panic::{catch_unwind, AssertUnwindSafe};

pub(crate) fn panic_text(p: &(dyn std::any::Any + Send)) -> String {
    p.downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| p.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown panic".into())
}

/// Run `f` on the instance behind `c` if `call` is allowed in its state. The per-call work of
/// every FMI function: NULL and magic check of the instance, one state check (a table lookup),
/// one test of the logCalls flag, `f` under `catch_unwind`; the paths that log are out of line.
#[inline]
pub(crate) unsafe fn with<M: FmuModel>(
    c: fmi2Component,
    call: Call,
    f: impl FnOnce(&mut Instance<M>) -> fmi2Status,
) -> fmi2Status {
    if c.is_null() {
        return fmi2Error; // no instance, no logger to tell
    }
    // SAFETY: non-null component pointers are those returned by fmi2Instantiate of this
    // library (the standard requires it); the magic number catches freed/foreign pointers
    // in most cases.
    let inst = unsafe { &mut *(c as *mut Instance<M>) };
    if inst.magic != INSTANCE_MAGIC {
        return fmi2Error;
    }
    if !call.allowed(inst.interface, inst.state) {
        return not_allowed(inst, call);
    }
    if inst.logger.is_enabled(Category::Calls) {
        log_call(inst, call);
    }
    let status = match catch_unwind(AssertUnwindSafe(|| f(&mut *inst))) {
        Ok(s) => s,
        Err(p) => panicked(inst, call, p),
    };
    if status == fmi2Error {
        inst.state = MachineState::Error;
    }
    status
}

#[cold]
#[inline(never)]
fn not_allowed<M: FmuModel>(inst: &mut Instance<M>, call: Call) -> fmi2Status {
    match call.interface() {
        Some(i) if i != inst.interface => inst.logger.error(&format!(
            "{}: a {} function, but this instance was instantiated for {}",
            call.name(),
            i.name(),
            inst.interface.name()
        )),
        _ => inst.logger.error(&format!("{}: not allowed in state {}", call.name(), inst.state.name())),
    }
    if inst.state != MachineState::Fatal {
        inst.state = MachineState::Error;
    }
    fmi2Error
}

#[cold]
#[inline(never)]
fn log_call<M: FmuModel>(inst: &Instance<M>, call: Call) {
    inst.logger.log(Category::Calls, &format!("{} (state {}, t = {} s)", call.name(), inst.state.name(), inst.time()));
}

#[cold]
#[inline(never)]
fn panicked<M: FmuModel>(inst: &Instance<M>, call: Call, p: Box<dyn std::any::Any + Send>) -> fmi2Status {
    inst.logger.error(&format!("{}: internal error (panic: {})", call.name(), panic_text(&*p)));
    fmi2Error
}

pub(crate) fn st(r: crate::instance::Res) -> fmi2Status {
    if r.is_ok() {
        fmi2OK
    } else {
        fmi2Error
    }
}

/// A slice from a C array; `None` if n > 0 and the pointer is NULL.
pub(crate) unsafe fn slice<'a, T>(p: *const T, n: usize) -> Option<&'a [T]> {
    if n == 0 {
        Some(&[])
    } else if p.is_null() {
        None
    } else {
        // SAFETY: the caller passes an array of n elements (FMI calling convention).
        Some(unsafe { std::slice::from_raw_parts(p, n) })
    }
}

pub(crate) unsafe fn slice_mut<'a, T>(p: *mut T, n: usize) -> Option<&'a mut [T]> {
    if n == 0 {
        Some(&mut [])
    } else if p.is_null() {
        None
    } else {
        // SAFETY: as `slice`, the host owns a writable array of n elements.
        Some(unsafe { std::slice::from_raw_parts_mut(p, n) })
    }
}

pub(crate) unsafe fn cstr<'a>(p: *const c_char) -> Option<&'a str> {
    if p.is_null() {
        None
    } else {
        // SAFETY: FMI strings are NUL-terminated.
        unsafe { CStr::from_ptr(p) }.to_str().ok()
    }
}

pub fn get_types_platform() -> *const c_char {
    TYPES_PLATFORM.as_ptr()
}

pub fn get_version() -> *const c_char {
    VERSION.as_ptr()
}
