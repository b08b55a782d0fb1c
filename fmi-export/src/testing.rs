//! Test support of the unit tests: a recording logger behind the host's callback.
use crate::types::*;
use std::ffi::{c_char, c_void, CStr};
use std::sync::Mutex;

/// Every message the FMU logged: (status, category, message).
pub type Log = Mutex<Vec<(fmi2Status, String, String)>>;

/// Non-variadic logger with the leading arguments of fmi2CallbackLogger. The machinery always
/// calls the logger as `(env, name, status, category, "%s", msg)`; for pointer and integer
/// arguments the x86-64 and aarch64 C ABIs pass that identically to a non-variadic callee.
/// Asserts that the format is `"%s"` (a message must never be used as a format string).
unsafe extern "C" fn record(
    env: *mut c_void,
    _name: fmi2String,
    status: fmi2Status,
    cat: fmi2String,
    fmt: fmi2String,
    msg: *const c_char,
) {
    // SAFETY: `env` is the `&Log` given to `callbacks`, alive as long as the instance; the FMU
    // passes NUL-terminated strings.
    let log = unsafe { &*(env as *const Log) };
    let fmt = unsafe { CStr::from_ptr(fmt) }.to_string_lossy().into_owned();
    assert_eq!(fmt, "%s", "the message must never be the format");
    let cat = unsafe { CStr::from_ptr(cat) }.to_string_lossy().into_owned();
    let msg = unsafe { CStr::from_ptr(msg) }.to_string_lossy().into_owned();
    log.lock().unwrap().push((status, cat, msg));
}

/// The recording logger as an `fmi2CallbackLogger`.
pub fn logger() -> fmi2CallbackLogger {
    type Fixed = unsafe extern "C" fn(*mut c_void, fmi2String, fmi2Status, fmi2String, fmi2String, *const c_char);
    type Variadic = unsafe extern "C" fn(*mut c_void, fmi2String, fmi2Status, fmi2String, fmi2String, ...);
    // SAFETY: see `record`.
    Some(unsafe { std::mem::transmute::<Fixed, Variadic>(record) })
}
