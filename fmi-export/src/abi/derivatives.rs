//! fmi2GetDirectionalDerivative, fmi2SetRealInputDerivatives, fmi2GetRealOutputDerivatives:
//! the C arrays as slices (NULL with a count > 0 refused), then the checked operations of the
//! instance ([`crate::derivatives`]). A model that does not declare the capability gets each
//! call refused with a message naming its flag.
#![allow(clippy::missing_safety_doc)]
use super::{slice, slice_mut, st, with};
use crate::model::FmuModel;
use crate::state::Call;
use crate::types::*;

pub unsafe fn get_directional_derivative<M: FmuModel>(
    c: fmi2Component,
    unknown: *const fmi2ValueReference,
    n_unknown: usize,
    known: *const fmi2ValueReference,
    n_known: usize,
    dv_known: *const fmi2Real,
    dv_unknown: *mut fmi2Real,
) -> fmi2Status {
    let call = Call::GetDirectionalDerivative;
    unsafe {
        with::<M>(c, call, |i| {
            let (Some(u), Some(out)) = (slice(unknown, n_unknown), slice_mut(dv_unknown, n_unknown)) else {
                return st(i.err(call, "vUnknown_ref or dvUnknown is NULL with nUnknown > 0"));
            };
            let (Some(k), Some(seed)) = (slice(known, n_known), slice(dv_known, n_known)) else {
                return st(i.err(call, "vKnown_ref or dvKnown is NULL with nKnown > 0"));
            };
            st(i.get_directional_derivative(u, k, seed, out))
        })
    }
}

pub unsafe fn set_real_input_derivatives<M: FmuModel>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    order: *const fmi2Integer,
    value: *const fmi2Real,
) -> fmi2Status {
    let call = Call::SetRealInputDerivatives;
    unsafe {
        with::<M>(c, call, |i| {
            let (Some(vrs), Some(orders), Some(vals)) = (slice(vr, nvr), slice(order, nvr), slice(value, nvr)) else {
                return st(i.err(call, "vr, order or value is NULL with nvr > 0"));
            };
            st(i.set_real_input_derivatives(vrs, orders, vals))
        })
    }
}

pub unsafe fn get_real_output_derivatives<M: FmuModel>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    order: *const fmi2Integer,
    value: *mut fmi2Real,
) -> fmi2Status {
    let call = Call::GetRealOutputDerivatives;
    unsafe {
        with::<M>(c, call, |i| {
            let (Some(vrs), Some(orders), Some(out)) = (slice(vr, nvr), slice(order, nvr), slice_mut(value, nvr))
            else {
                return st(i.err(call, "vr, order or value is NULL with nvr > 0"));
            };
            st(i.get_real_output_derivatives(vrs, orders, out))
        })
    }
}
