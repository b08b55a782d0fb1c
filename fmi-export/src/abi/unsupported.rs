//! The optional capabilities this machinery does not provide (providesDirectionalDerivative,
//! canInterpolateInputs and maxOutputDerivativeOrder are false / 0): each call is refused
//! with a message that names the capability flag.
#![allow(clippy::missing_safety_doc)]
use super::{st, with};
use crate::model::FmuModel;
use crate::state::Call;
use crate::types::*;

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
            st(i.err(Call::GetDirectionalDerivative, "not provided (providesDirectionalDerivative = false)"))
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
            st(i.err(Call::SetRealInputDerivatives, "not supported (canInterpolateInputs = false)"))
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
            st(i.err(Call::GetRealOutputDerivatives, "not supported (maxOutputDerivativeOrder = 0)"))
        })
    }
}
