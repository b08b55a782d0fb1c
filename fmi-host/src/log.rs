//! The host's logger: every message an instance logs is recorded, for a test to read or for a
//! master to quote in its error.
//!
//! `fmi2CallbackLogger` is a C variadic function, which stable Rust cannot define. The logger is
//! therefore a function of the fixed arguments plus one more pointer, called through the
//! variadic type: on x86-64 (System V) and aarch64 Linux (AAPCS64) pointer and integer
//! arguments are passed to a variadic callee exactly as to a non-variadic one, so the extra
//! pointer is the first variadic argument when there is one. It is read only when the format
//! is `"%s"` (what every FMU of this workspace passes); another format is recorded as written,
//! without its arguments.
use hydroarm_fmi_export::types::*;
use std::ffi::{c_char, c_void, CStr};
use std::sync::Mutex;

/// One message: its status, category and text.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Message {
    pub status: fmi2Status,
    pub category: String,
    pub message: String,
}

/// The messages of one instance, in the order logged (the FMU may log from any thread).
#[derive(Debug, Default)]
pub struct Log(Mutex<Vec<Message>>);

impl Log {
    pub fn messages(&self) -> Vec<Message> {
        self.0.lock().unwrap_or_else(|e| e.into_inner()).clone()
    }
    /// The last message of status fmi2Error or fmi2Fatal.
    pub fn last_error(&self) -> Option<Message> {
        let m = self.0.lock().unwrap_or_else(|e| e.into_inner());
        m.iter().rev().find(|m| m.status >= fmi2Error).cloned()
    }
    fn push(&self, m: Message) {
        self.0.lock().unwrap_or_else(|e| e.into_inner()).push(m);
    }
}

/// # Safety
/// `text` is NULL or a NUL-terminated string.
unsafe fn text(p: *const c_char) -> String {
    if p.is_null() {
        return String::new();
    }
    // SAFETY: non-NULL and NUL-terminated (the caller's contract).
    unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
}

/// The recording logger, with the leading arguments of `fmi2CallbackLogger` and its first
/// variadic argument (see the module docs).
unsafe extern "C" fn record(
    env: fmi2ComponentEnvironment,
    _instance: fmi2String,
    status: fmi2Status,
    category: fmi2String,
    format: fmi2String,
    first: *const c_char,
) {
    if env.is_null() {
        return;
    }
    // SAFETY: the FMU passes NUL-terminated strings (or NULL) for the category and the format.
    let (category, format) = unsafe { (text(category), text(format)) };
    let message = if format == "%s" {
        // SAFETY: with the format "%s" the first variadic argument is the message string.
        unsafe { text(first) }
    } else {
        format.replace("%%", "%")
    };
    // SAFETY: `env` is the `Log` the instance owns (boxed, so at a fixed address), which lives
    // until after fmi2FreeInstance returns: the FMU calls the logger only while the instance is.
    let log = unsafe { &*(env as *const Log) };
    log.push(Message { status, category, message });
}

/// [`record`] as an `fmi2CallbackLogger`.
pub(crate) fn logger() -> fmi2CallbackLogger {
    as_callback_logger(record)
}

/// A logger of the leading arguments of `fmi2CallbackLogger` plus its first variadic one
/// (see the module docs), the way [`record`] is written.
pub type FixedLogger =
    unsafe extern "C" fn(fmi2ComponentEnvironment, fmi2String, fmi2Status, fmi2String, fmi2String, *const c_char);

/// `f` as an `fmi2CallbackLogger` (a C variadic function pointer), for a host of its own
/// (the fuzz targets count and read messages without recording them). `f` may read its last
/// argument only when the format is `"%s"`: otherwise it was not passed.
pub fn as_callback_logger(f: FixedLogger) -> fmi2CallbackLogger {
    type Variadic = unsafe extern "C" fn(fmi2ComponentEnvironment, fmi2String, fmi2Status, fmi2String, fmi2String, ...);
    // SAFETY: a function pointer cast between two C signatures whose calls pass the arguments
    // the same way on the supported targets (module docs); the logger reads the extra one only
    // when it was passed.
    Some(unsafe { std::mem::transmute::<FixedLogger, Variadic>(f) })
}

unsafe extern "C" {
    fn calloc(count: usize, size: usize) -> *mut c_void;
    fn free(p: *mut c_void);
}

/// `allocateMemory` of the callbacks: the C library's `calloc`, as the standard asks.
///
/// # Safety
/// None beyond calloc's: any sizes; NULL when it cannot allocate.
pub unsafe extern "C" fn allocate_memory(count: usize, size: usize) -> *mut c_void {
    // SAFETY: calloc accepts any sizes; NULL when it cannot allocate.
    unsafe { calloc(count, size) }
}

/// `freeMemory` of the callbacks: the C library's `free`.
///
/// # Safety
/// `p` is NULL or a pointer [`allocate_memory`] returned and not yet freed.
pub unsafe extern "C" fn free_memory(p: *mut c_void) {
    // SAFETY: the FMU frees only what allocate_memory returned (or NULL).
    unsafe { free(p) }
}
