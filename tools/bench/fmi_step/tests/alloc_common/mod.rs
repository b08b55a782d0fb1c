//! Shared by the allocation tests: a global allocator that counts the allocations made on the
//! current thread while counting is on, and a quiet FMI logger.
#![allow(dead_code)]
use hydroarm_fmi_export::types::*;
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::ffi::{c_char, c_void};

pub struct Counting;

thread_local! {
    static ON: Cell<bool> = const { Cell::new(false) };
    static COUNT: Cell<usize> = const { Cell::new(0) };
}

fn note() {
    // try_with: the allocator may run while thread-locals are being torn down.
    let _ = ON.try_with(|on| {
        if on.get() {
            let _ = COUNT.try_with(|c| c.set(c.get() + 1));
        }
    });
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        note();
        unsafe { System.alloc(l) }
    }
    unsafe fn alloc_zeroed(&self, l: Layout) -> *mut u8 {
        note();
        unsafe { System.alloc_zeroed(l) }
    }
    unsafe fn realloc(&self, p: *mut u8, l: Layout, n: usize) -> *mut u8 {
        note();
        unsafe { System.realloc(p, l, n) }
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        unsafe { System.dealloc(p, l) }
    }
}

/// Allocations (alloc, alloc_zeroed, realloc) made on this thread by `f`.
pub fn allocations<R>(f: impl FnOnce() -> R) -> (usize, R) {
    COUNT.with(|c| c.set(0));
    ON.with(|o| o.set(true));
    let r = f();
    ON.with(|o| o.set(false));
    (COUNT.with(|c| c.get()), r)
}

unsafe extern "C" fn quiet(
    _env: *mut c_void,
    _name: fmi2String,
    status: fmi2Status,
    _cat: fmi2String,
    _fmt: fmi2String,
    msg: *const c_char,
) {
    if status >= fmi2Warning {
        eprintln!("FMU: {}", unsafe { std::ffi::CStr::from_ptr(msg) }.to_string_lossy());
    }
}

pub fn callbacks() -> Box<fmi2CallbackFunctions> {
    type Fixed = unsafe extern "C" fn(*mut c_void, fmi2String, fmi2Status, fmi2String, fmi2String, *const c_char);
    // SAFETY: the FMUs call the logger as (env, name, status, category, "%s", msg): the leading
    // fixed arguments pass identically to a non-variadic callee on x86-64 and aarch64.
    let logger = Some(unsafe {
        std::mem::transmute::<
            Fixed,
            unsafe extern "C" fn(*mut c_void, fmi2String, fmi2Status, fmi2String, fmi2String, ...),
        >(quiet)
    });
    Box::new(fmi2CallbackFunctions {
        logger,
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: std::ptr::null_mut(),
    })
}
