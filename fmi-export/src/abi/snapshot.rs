//! The FMU state functions: get/set/free a copy of the instance, and its serialized form.
#![allow(clippy::missing_safety_doc)]
use super::{slice, slice_mut, st, with};
use crate::instance::{Snapshot, SNAPSHOT_MAGIC};
use crate::model::FmuModel;
use crate::state::Call;
use crate::types::*;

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
                        return st(i.err(Call::GetFMUstate, "*FMUstate is not NULL and not an FMU state of this FMU"))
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
            Some(s) => match i.restore(s) {
                Ok(()) => fmi2OK,
                Err(m) => st(i.err(Call::SetFMUstate, m)),
            },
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
