//! The FMU state functions: get/set/free a copy of the instance, and its serialized form. An
//! fmi2FMUstate is the address of a copy the instance holds: the host's pointer is looked up
//! among them ([`Instance::fmu_state_index`](crate::instance::Instance)), never dereferenced.
#![allow(clippy::missing_safety_doc)]
use super::{slice, slice_mut, st, with};
use crate::model::FmuModel;
use crate::state::Call;
use crate::types::*;

pub unsafe fn get_fmu_state<M: FmuModel>(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status {
    unsafe {
        with::<M>(c, Call::GetFMUstate, |i| {
            if state.is_null() {
                return st(i.err(Call::GetFMUstate, "FMUstate is NULL"));
            }
            let old = *state;
            if old.is_null() {
                *state = i.keep_fmu_state(i.snapshot());
            } else {
                let Some(k) = i.fmu_state_index(old) else {
                    return st(i.err(Call::GetFMUstate, "*FMUstate is not NULL and not an FMU state of this instance"));
                };
                let mut s = i.take_fmu_state(k);
                i.snapshot_into(&mut s);
                i.put_fmu_state(s);
            }
            fmi2OK
        })
    }
}

pub unsafe fn set_fmu_state<M: FmuModel>(c: fmi2Component, state: fmi2FMUstate) -> fmi2Status {
    unsafe {
        with::<M>(c, Call::SetFMUstate, |i| {
            let Some(k) = i.fmu_state_index(state) else {
                return st(i.err(Call::SetFMUstate, "FMUstate is NULL or not an FMU state of this instance"));
            };
            let s = i.take_fmu_state(k);
            let restored = i.restore(&s);
            i.put_fmu_state(s);
            match restored {
                Ok(()) => fmi2OK,
                Err(m) => st(i.err(Call::SetFMUstate, m)),
            }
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
            match i.fmu_state_index(*state) {
                Some(k) => {
                    drop(i.take_fmu_state(k));
                    *state = std::ptr::null_mut();
                    fmi2OK
                }
                None => st(i.err(Call::FreeFMUstate, "*FMUstate is not an FMU state of this instance")),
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
            let Some(k) = i.fmu_state_index(state) else {
                return st(i.err(Call::SerializedFMUstateSize, "FMUstate is NULL or not an FMU state of this instance"));
            };
            if size.is_null() {
                return st(i.err(Call::SerializedFMUstateSize, "size is NULL"));
            }
            *size = i.serialize_fmu_state(k).len();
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
            let Some(k) = i.fmu_state_index(state) else {
                return st(i.err(Call::SerializeFMUstate, "FMUstate is NULL or not an FMU state of this instance"));
            };
            let data = i.serialize_fmu_state(k);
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
                *state = i.keep_fmu_state(snap);
            } else {
                match i.fmu_state_index(*state) {
                    Some(k) => *i.fmu_state(k) = snap,
                    None => return st(i.err(call, "*FMUstate is not NULL and not an FMU state of this instance")),
                }
            }
            fmi2OK
        })
    }
}
