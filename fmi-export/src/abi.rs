//! The pointer-checking layer: one generic function per FMI 2.0 call. Each checks the
//! instance pointer and the state table, turns C arrays into slices (nvr = 0 with NULL arrays
//! is fine), runs the safe operation under `catch_unwind`, logs, and returns the status.
//! A call that returns fmi2Error leaves the instance in the Error state (FMI 2.0, 2.1.3);
//! from there fmi2SetFMUstate, fmi2Reset or fmi2FreeInstance continue.
//! [`export_fmi2!`](crate::export_fmi2) emits the `extern "C"` shims that call these.
#![allow(clippy::missing_safety_doc, clippy::too_many_arguments)]
use crate::description::{check_table, guid};
use crate::instance::{Instance, Snapshot, INSTANCE_MAGIC, SNAPSHOT_MAGIC};
use crate::logging::{to_cstring, Category, Logger};
use crate::model::FmuModel;
use crate::state::{Call, MachineState};
use crate::types::*;
use std::ffi::{c_char, CStr};
use std::panic::{catch_unwind, AssertUnwindSafe};

fn panic_text(p: &(dyn std::any::Any + Send)) -> String {
    p.downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| p.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown panic".into())
}

/// Run `f` on the instance behind `c` if `call` is allowed in its state. The per-call work of
/// every FMI function: NULL and magic check of the instance, one state check (a table lookup),
/// one test of the logCalls flag, `f` under `catch_unwind`; the paths that log are out of line.
#[inline]
unsafe fn with<M: FmuModel>(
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
    if !call.allowed_in(inst.state) {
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
    inst.logger
        .error(&format!("{}: not allowed in state {}", call.name(), inst.state.name()));
    if inst.state != MachineState::Fatal {
        inst.state = MachineState::Error;
    }
    fmi2Error
}

#[cold]
#[inline(never)]
fn log_call<M: FmuModel>(inst: &Instance<M>, call: Call) {
    inst.logger.log(
        Category::Calls,
        &format!("{} (state {}, t = {} s)", call.name(), inst.state.name(), inst.time()),
    );
}

#[cold]
#[inline(never)]
fn panicked<M: FmuModel>(inst: &Instance<M>, call: Call, p: Box<dyn std::any::Any + Send>) -> fmi2Status {
    inst.logger
        .error(&format!("{}: internal error (panic: {})", call.name(), panic_text(&*p)));
    fmi2Error
}

fn st(r: crate::instance::Res) -> fmi2Status {
    if r.is_ok() {
        fmi2OK
    } else {
        fmi2Error
    }
}

/// A slice from a C array; `None` if n > 0 and the pointer is NULL.
unsafe fn slice<'a, T>(p: *const T, n: usize) -> Option<&'a [T]> {
    if n == 0 {
        Some(&[])
    } else if p.is_null() {
        None
    } else {
        // SAFETY: the caller passes an array of n elements (FMI calling convention).
        Some(unsafe { std::slice::from_raw_parts(p, n) })
    }
}

unsafe fn slice_mut<'a, T>(p: *mut T, n: usize) -> Option<&'a mut [T]> {
    if n == 0 {
        Some(&mut [])
    } else if p.is_null() {
        None
    } else {
        // SAFETY: as `slice`, the host owns a writable array of n elements.
        Some(unsafe { std::slice::from_raw_parts_mut(p, n) })
    }
}

unsafe fn cstr<'a>(p: *const c_char) -> Option<&'a str> {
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

pub unsafe fn instantiate<M: FmuModel>(
    name: fmi2String,
    fmu_type: fmi2Type,
    fmu_guid: fmi2String,
    _resource_location: fmi2String,
    functions: *const fmi2CallbackFunctions,
    _visible: fmi2Boolean,
    logging_on: fmi2Boolean,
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
        if fmu_type != fmi2CoSimulation {
            return fail(format!(
                "fmuType {fmu_type} is not supported: this FMU is Co-Simulation only (fmi2CoSimulation = 1)"
            ));
        }
        let errs = check_table(&M::info(), &M::variables());
        if !errs.is_empty() {
            return fail(format!("invalid variable table: {}", errs.join("; ")));
        }
        let ours = match guid::<M>() {
            Ok(g) => g,
            Err(e) => return fail(format!("cannot compute GUID: {e}")),
        };
        match unsafe { cstr(fmu_guid) } {
            Some(g) if g == ours => {}
            Some(g) => return fail(format!("GUID {g} does not match this FMU's {ours}")),
            None => return fail("fmuGUID is NULL".into()),
        }
        let inst = Box::new(Instance::<M>::new(logger, ours));
        inst.logger.log(Category::Events, "instantiated");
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
    unsafe {
        with::<M>(c, Call::Reset, |i| {
            i.reset();
            fmi2OK
        })
    }
}

/// fmi2GetReal / fmi2GetInteger: the C array is written directly (no allocation).
macro_rules! get_direct {
    ($fname:ident, $call:expr, $cty:ty, $method:ident) => {
        pub unsafe fn $fname<M: FmuModel>(
            c: fmi2Component,
            vr: *const fmi2ValueReference,
            nvr: usize,
            value: *mut $cty,
        ) -> fmi2Status {
            unsafe {
                with::<M>(c, $call, |i| {
                    let (Some(vrs), Some(out)) = (slice(vr, nvr), slice_mut(value, nvr)) else {
                        return st(i.err($call, "vr or value is NULL with nvr > 0"));
                    };
                    st(i.$method(vrs, out))
                })
            }
        }
    };
}

get_direct!(get_real, Call::GetReal, fmi2Real, get_real);
get_direct!(get_integer, Call::GetInteger, fmi2Integer, get_integer);

pub unsafe fn get_boolean<M: FmuModel>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    unsafe {
        with::<M>(c, Call::GetBoolean, |i| {
            let (Some(vrs), Some(out)) = (slice(vr, nvr), slice_mut(value, nvr)) else {
                return st(i.err(Call::GetBoolean, "vr or value is NULL with nvr > 0"));
            };
            let mut tmp = vec![false; nvr];
            if i.get_boolean(vrs, &mut tmp).is_err() {
                return fmi2Error;
            }
            for (o, t) in out.iter_mut().zip(tmp) {
                *o = t as fmi2Boolean;
            }
            fmi2OK
        })
    }
}

pub unsafe fn get_string<M: FmuModel>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2String,
) -> fmi2Status {
    unsafe {
        with::<M>(c, Call::GetString, |i| {
            let (Some(vrs), Some(out)) = (slice(vr, nvr), slice_mut(value, nvr)) else {
                return st(i.err(Call::GetString, "vr or value is NULL with nvr > 0"));
            };
            let mut tmp = vec![String::new(); nvr];
            if i.get_string(vrs, &mut tmp).is_err() {
                return fmi2Error;
            }
            // The returned pointers stay valid until the next call on this instance.
            i.strings = tmp.iter().map(|s| to_cstring(s)).collect();
            for (o, s) in out.iter_mut().zip(&i.strings) {
                *o = s.as_ptr();
            }
            fmi2OK
        })
    }
}

/// fmi2SetReal / fmi2SetInteger: the C array is read directly (no allocation).
macro_rules! set_direct {
    ($fname:ident, $call:expr, $cty:ty, $method:ident) => {
        pub unsafe fn $fname<M: FmuModel>(
            c: fmi2Component,
            vr: *const fmi2ValueReference,
            nvr: usize,
            value: *const $cty,
        ) -> fmi2Status {
            unsafe {
                with::<M>(c, $call, |i| {
                    let (Some(vrs), Some(vals)) = (slice(vr, nvr), slice(value, nvr)) else {
                        return st(i.err($call, "vr or value is NULL with nvr > 0"));
                    };
                    st(i.$method(vrs, vals))
                })
            }
        }
    };
}

set_direct!(set_real, Call::SetReal, fmi2Real, set_real);
set_direct!(set_integer, Call::SetInteger, fmi2Integer, set_integer);

pub unsafe fn set_boolean<M: FmuModel>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Boolean,
) -> fmi2Status {
    unsafe {
        with::<M>(c, Call::SetBoolean, |i| {
            let (Some(vrs), Some(vals)) = (slice(vr, nvr), slice(value, nvr)) else {
                return st(i.err(Call::SetBoolean, "vr or value is NULL with nvr > 0"));
            };
            let vals: Vec<bool> = vals.iter().map(|&x| x != 0).collect();
            st(i.set_boolean(vrs, &vals))
        })
    }
}

pub unsafe fn set_string<M: FmuModel>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2String,
) -> fmi2Status {
    unsafe {
        with::<M>(c, Call::SetString, |i| {
            let (Some(vrs), Some(ptrs)) = (slice(vr, nvr), slice(value, nvr)) else {
                return st(i.err(Call::SetString, "vr or value is NULL with nvr > 0"));
            };
            let mut vals = Vec::with_capacity(nvr);
            for (k, &p) in ptrs.iter().enumerate() {
                match cstr(p) {
                    Some(s) => vals.push(s),
                    None => return st(i.err(Call::SetString, format!("value[{k}] is NULL or not UTF-8"))),
                }
            }
            st(i.set_string(vrs, &vals))
        })
    }
}

unsafe fn snapshot_ref<'a, M: FmuModel>(p: fmi2FMUstate) -> Option<&'a mut Snapshot<M>> {
    if p.is_null() {
        return None;
    }
    // SAFETY: FMU states are pointers this library created with Box::into_raw.
    let s = unsafe { &mut *(p as *mut Snapshot<M>) };
    (s.magic == SNAPSHOT_MAGIC).then_some(s)
}

pub unsafe fn get_fmu_state<M: FmuModel>(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status {
    unsafe {
        with::<M>(c, Call::GetFMUstate, |i| {
            if state.is_null() {
                return st(i.err(Call::GetFMUstate, "FMUstate is NULL"));
            }
            let old = *state;
            if old.is_null() {
                *state = Box::into_raw(Box::new(i.snapshot())) as fmi2FMUstate;
            } else {
                match snapshot_ref::<M>(old) {
                    Some(s) => i.snapshot_into(s),
                    None => {
                        return st(i.err(
                            Call::GetFMUstate,
                            "*FMUstate is not NULL and not an FMU state of this FMU",
                        ))
                    }
                }
            }
            fmi2OK
        })
    }
}

pub unsafe fn set_fmu_state<M: FmuModel>(c: fmi2Component, state: fmi2FMUstate) -> fmi2Status {
    unsafe {
        with::<M>(c, Call::SetFMUstate, |i| match snapshot_ref::<M>(state) {
            Some(s) => {
                i.restore(s);
                i.logger.log_args(
                    Category::Events,
                    format_args!("FMU state restored (t = {} s)", i.time()),
                );
                fmi2OK
            }
            None => st(i.err(Call::SetFMUstate, "FMUstate is NULL or not an FMU state of this FMU")),
        })
    }
}

pub unsafe fn free_fmu_state<M: FmuModel>(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status {
    unsafe {
        with::<M>(c, Call::FreeFMUstate, |i| {
            if state.is_null() {
                return st(i.err(Call::FreeFMUstate, "FMUstate is NULL"));
            }
            if (*state).is_null() {
                return fmi2OK;
            }
            match snapshot_ref::<M>(*state) {
                Some(s) => {
                    s.magic = 0;
                    drop(Box::from_raw(*state as *mut Snapshot<M>));
                    *state = std::ptr::null_mut();
                    fmi2OK
                }
                None => st(i.err(Call::FreeFMUstate, "*FMUstate is not an FMU state of this FMU")),
            }
        })
    }
}

pub unsafe fn serialized_fmu_state_size<M: FmuModel>(
    c: fmi2Component,
    state: fmi2FMUstate,
    size: *mut usize,
) -> fmi2Status {
    unsafe {
        with::<M>(c, Call::SerializedFMUstateSize, |i| {
            let Some(s) = snapshot_ref::<M>(state) else {
                return st(i.err(Call::SerializedFMUstateSize, "FMUstate is NULL or foreign"));
            };
            if size.is_null() {
                return st(i.err(Call::SerializedFMUstateSize, "size is NULL"));
            }
            *size = i.serialize(s).len();
            fmi2OK
        })
    }
}

pub unsafe fn serialize_fmu_state<M: FmuModel>(
    c: fmi2Component,
    state: fmi2FMUstate,
    bytes: *mut fmi2Byte,
    size: usize,
) -> fmi2Status {
    unsafe {
        with::<M>(c, Call::SerializeFMUstate, |i| {
            let Some(s) = snapshot_ref::<M>(state) else {
                return st(i.err(Call::SerializeFMUstate, "FMUstate is NULL or foreign"));
            };
            let data = i.serialize(s);
            if data.len() != size {
                return st(i.err(
                    Call::SerializeFMUstate,
                    format!("size {size} differs from fmi2SerializedFMUstateSize {}", data.len()),
                ));
            }
            let Some(out) = slice_mut(bytes as *mut u8, size) else {
                return st(i.err(Call::SerializeFMUstate, "serializedState is NULL"));
            };
            out.copy_from_slice(&data);
            fmi2OK
        })
    }
}

pub unsafe fn deserialize_fmu_state<M: FmuModel>(
    c: fmi2Component,
    bytes: *const fmi2Byte,
    size: usize,
    state: *mut fmi2FMUstate,
) -> fmi2Status {
    unsafe {
        with::<M>(c, Call::DeSerializeFMUstate, |i| {
            let call = Call::DeSerializeFMUstate;
            let Some(data) = slice(bytes as *const u8, size) else {
                return st(i.err(call, "serializedState is NULL"));
            };
            if state.is_null() {
                return st(i.err(call, "FMUstate is NULL"));
            }
            let snap = match i.deserialize(data) {
                Ok(s) => s,
                Err(e) => return st(i.err(call, e.0)),
            };
            if (*state).is_null() {
                *state = Box::into_raw(Box::new(snap)) as fmi2FMUstate;
            } else {
                match snapshot_ref::<M>(*state) {
                    Some(s) => *s = snap,
                    None => return st(i.err(call, "*FMUstate is not NULL and not an FMU state of this FMU")),
                }
            }
            fmi2OK
        })
    }
}

pub unsafe fn get_directional_derivative<M: FmuModel>(
    c: fmi2Component,
    _u: *const fmi2ValueReference,
    _nu: usize,
    _z: *const fmi2ValueReference,
    _nz: usize,
    _dv: *const fmi2Real,
    _dz: *mut fmi2Real,
) -> fmi2Status {
    unsafe {
        with::<M>(c, Call::GetDirectionalDerivative, |i| {
            st(i.err(
                Call::GetDirectionalDerivative,
                "not provided (providesDirectionalDerivative = false)",
            ))
        })
    }
}

pub unsafe fn set_real_input_derivatives<M: FmuModel>(
    c: fmi2Component,
    _vr: *const fmi2ValueReference,
    _nvr: usize,
    _order: *const fmi2Integer,
    _v: *const fmi2Real,
) -> fmi2Status {
    unsafe {
        with::<M>(c, Call::SetRealInputDerivatives, |i| {
            st(i.err(
                Call::SetRealInputDerivatives,
                "not supported (canInterpolateInputs = false)",
            ))
        })
    }
}

pub unsafe fn get_real_output_derivatives<M: FmuModel>(
    c: fmi2Component,
    _vr: *const fmi2ValueReference,
    _nvr: usize,
    _order: *const fmi2Integer,
    _v: *mut fmi2Real,
) -> fmi2Status {
    unsafe {
        with::<M>(c, Call::GetRealOutputDerivatives, |i| {
            st(i.err(
                Call::GetRealOutputDerivatives,
                "not supported (maxOutputDerivativeOrder = 0)",
            ))
        })
    }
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
                        format_args!(
                            "{}: this status kind is not available (synchronous doStep)",
                            call.name()
                        ),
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

/// Artifact `kind` of model `M` as text: 0 = modelDescription.xml, 1 = documentation/index.html;
/// a generation failure gives `"ERROR: <message>"`. Copies at most `len - 1` bytes and a NUL
/// into `buf` (if non-NULL, `len > 0`) and returns the full length in bytes (without NUL).
/// Exported by [`export_fmi2!`] as `hydroarm_fmi_artifact` so the packager reads the text from
/// the very library it packages (two FMU rlibs cannot be linked into one binary: their
/// unprefixed `fmi2*` symbols would clash).
pub unsafe fn artifact<M: FmuModel>(kind: std::ffi::c_int, buf: *mut c_char, len: usize) -> usize {
    let text = catch_unwind(|| {
        let r = match kind {
            0 => crate::description::model_description_xml::<M>(),
            1 => crate::description::documentation_html::<M>(),
            k => Err(format!("unknown artifact kind {k}")),
        };
        r.unwrap_or_else(|e| format!("ERROR: {e}"))
    })
    .unwrap_or_else(|p| format!("ERROR: panic: {}", panic_text(&*p)));
    if let Some(out) = unsafe { slice_mut(buf as *mut u8, len) } {
        if !out.is_empty() {
            let n = text.len().min(out.len() - 1);
            out[..n].copy_from_slice(&text.as_bytes()[..n]);
            out[n] = 0;
        }
    }
    text.len()
}

/// Emit the 34 FMI 2.0 common + Co-Simulation functions for `$model` (a type implementing
/// [`FmuModel`]) as `#[no_mangle] extern "C"` symbols, plus `model_description()`,
/// `documentation_html()` and `MODEL_IDENTIFIER`-style accessors for the packager.
/// Invoke once, at the root of the FMU crate (a `cdylib` + `rlib`).
#[macro_export]
macro_rules! export_fmi2 {
    ($model:ty) => {
        /// modelDescription.xml of this FMU, generated from its variable table.
        pub fn model_description() -> ::std::result::Result<::std::string::String, ::std::string::String> {
            $crate::description::model_description_xml::<$model>()
        }
        /// documentation/index.html of this FMU.
        pub fn documentation_html() -> ::std::result::Result<::std::string::String, ::std::string::String> {
            $crate::description::documentation_html::<$model>()
        }
        /// The model identifier (= shared library name).
        pub fn model_identifier() -> &'static str {
            <$model as $crate::FmuModel>::info().model_identifier
        }

        #[allow(non_snake_case, clippy::missing_safety_doc)]
        pub mod fmi2_abi {
            use super::*;
            use $crate::abi as a;
            use $crate::types::*;
            type M = $model;

            /// modelDescription.xml (kind 0) / documentation (kind 1) for the packager.
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn hydroarm_fmi_artifact(
                kind: ::std::ffi::c_int,
                buf: *mut fmi2Char,
                len: usize,
            ) -> usize {
                unsafe { a::artifact::<M>(kind, buf, len) }
            }
            #[unsafe(no_mangle)]
            pub extern "C" fn fmi2GetTypesPlatform() -> *const fmi2Char {
                a::get_types_platform()
            }
            #[unsafe(no_mangle)]
            pub extern "C" fn fmi2GetVersion() -> *const fmi2Char {
                a::get_version()
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetDebugLogging(
                c: fmi2Component,
                on: fmi2Boolean,
                n: usize,
                cats: *const fmi2String,
            ) -> fmi2Status {
                unsafe { a::set_debug_logging::<M>(c, on, n, cats) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2Instantiate(
                name: fmi2String,
                ty: fmi2Type,
                guid: fmi2String,
                res: fmi2String,
                f: *const fmi2CallbackFunctions,
                visible: fmi2Boolean,
                log: fmi2Boolean,
            ) -> fmi2Component {
                unsafe { a::instantiate::<M>(name, ty, guid, res, f, visible, log) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2FreeInstance(c: fmi2Component) {
                unsafe { a::free_instance::<M>(c) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetupExperiment(
                c: fmi2Component,
                tol_def: fmi2Boolean,
                tol: fmi2Real,
                start: fmi2Real,
                stop_def: fmi2Boolean,
                stop: fmi2Real,
            ) -> fmi2Status {
                unsafe { a::setup_experiment::<M>(c, tol_def, tol, start, stop_def, stop) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2EnterInitializationMode(c: fmi2Component) -> fmi2Status {
                unsafe { a::enter_initialization_mode::<M>(c) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2ExitInitializationMode(c: fmi2Component) -> fmi2Status {
                unsafe { a::exit_initialization_mode::<M>(c) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2Terminate(c: fmi2Component) -> fmi2Status {
                unsafe { a::terminate::<M>(c) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2Reset(c: fmi2Component) -> fmi2Status {
                unsafe { a::reset::<M>(c) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetReal(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                n: usize,
                v: *mut fmi2Real,
            ) -> fmi2Status {
                unsafe { a::get_real::<M>(c, vr, n, v) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetInteger(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                n: usize,
                v: *mut fmi2Integer,
            ) -> fmi2Status {
                unsafe { a::get_integer::<M>(c, vr, n, v) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetBoolean(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                n: usize,
                v: *mut fmi2Boolean,
            ) -> fmi2Status {
                unsafe { a::get_boolean::<M>(c, vr, n, v) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetString(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                n: usize,
                v: *mut fmi2String,
            ) -> fmi2Status {
                unsafe { a::get_string::<M>(c, vr, n, v) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetReal(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                n: usize,
                v: *const fmi2Real,
            ) -> fmi2Status {
                unsafe { a::set_real::<M>(c, vr, n, v) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetInteger(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                n: usize,
                v: *const fmi2Integer,
            ) -> fmi2Status {
                unsafe { a::set_integer::<M>(c, vr, n, v) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetBoolean(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                n: usize,
                v: *const fmi2Boolean,
            ) -> fmi2Status {
                unsafe { a::set_boolean::<M>(c, vr, n, v) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetString(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                n: usize,
                v: *const fmi2String,
            ) -> fmi2Status {
                unsafe { a::set_string::<M>(c, vr, n, v) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetFMUstate(c: fmi2Component, s: *mut fmi2FMUstate) -> fmi2Status {
                unsafe { a::get_fmu_state::<M>(c, s) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetFMUstate(c: fmi2Component, s: fmi2FMUstate) -> fmi2Status {
                unsafe { a::set_fmu_state::<M>(c, s) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2FreeFMUstate(c: fmi2Component, s: *mut fmi2FMUstate) -> fmi2Status {
                unsafe { a::free_fmu_state::<M>(c, s) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
                c: fmi2Component,
                s: fmi2FMUstate,
                size: *mut usize,
            ) -> fmi2Status {
                unsafe { a::serialized_fmu_state_size::<M>(c, s, size) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SerializeFMUstate(
                c: fmi2Component,
                s: fmi2FMUstate,
                b: *mut fmi2Byte,
                size: usize,
            ) -> fmi2Status {
                unsafe { a::serialize_fmu_state::<M>(c, s, b, size) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
                c: fmi2Component,
                b: *const fmi2Byte,
                size: usize,
                s: *mut fmi2FMUstate,
            ) -> fmi2Status {
                unsafe { a::deserialize_fmu_state::<M>(c, b, size, s) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
                c: fmi2Component,
                u: *const fmi2ValueReference,
                nu: usize,
                z: *const fmi2ValueReference,
                nz: usize,
                dv: *const fmi2Real,
                dz: *mut fmi2Real,
            ) -> fmi2Status {
                unsafe { a::get_directional_derivative::<M>(c, u, nu, z, nz, dv, dz) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                n: usize,
                o: *const fmi2Integer,
                v: *const fmi2Real,
            ) -> fmi2Status {
                unsafe { a::set_real_input_derivatives::<M>(c, vr, n, o, v) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                n: usize,
                o: *const fmi2Integer,
                v: *mut fmi2Real,
            ) -> fmi2Status {
                unsafe { a::get_real_output_derivatives::<M>(c, vr, n, o, v) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2DoStep(
                c: fmi2Component,
                t: fmi2Real,
                h: fmi2Real,
                no_prior: fmi2Boolean,
            ) -> fmi2Status {
                unsafe { a::do_step::<M>(c, t, h, no_prior) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2CancelStep(c: fmi2Component) -> fmi2Status {
                unsafe { a::cancel_step::<M>(c) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetStatus(
                c: fmi2Component,
                k: fmi2StatusKind,
                v: *mut fmi2Status,
            ) -> fmi2Status {
                unsafe { a::get_status::<M>(c, k, v) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetRealStatus(
                c: fmi2Component,
                k: fmi2StatusKind,
                v: *mut fmi2Real,
            ) -> fmi2Status {
                unsafe { a::get_real_status::<M>(c, k, v) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetIntegerStatus(
                c: fmi2Component,
                k: fmi2StatusKind,
                v: *mut fmi2Integer,
            ) -> fmi2Status {
                unsafe { a::get_integer_status::<M>(c, k, v) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetBooleanStatus(
                c: fmi2Component,
                k: fmi2StatusKind,
                v: *mut fmi2Boolean,
            ) -> fmi2Status {
                unsafe { a::get_boolean_status::<M>(c, k, v) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetStringStatus(
                c: fmi2Component,
                k: fmi2StatusKind,
                v: *mut fmi2String,
            ) -> fmi2Status {
                unsafe { a::get_string_status::<M>(c, k, v) }
            }
        }
    };
}
