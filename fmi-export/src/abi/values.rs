//! fmi2Get* / fmi2Set*: the C arrays as slices, then the checked operations of the instance.
#![allow(clippy::missing_safety_doc)]
use super::{cstr, slice, slice_mut, st, with};
use crate::logging::to_cstring;
use crate::model::FmuModel;
use crate::state::Call;
use crate::types::*;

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
