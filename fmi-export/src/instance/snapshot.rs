//! The FMU state: a full copy of the instance (fmi2GetFMUstate / fmi2SetFMUstate) and its
//! serialized form. The model's part of the bytes is every stored variable, in table order,
//! followed by what [`FmuModel::serialize_state`] adds; reading it back checks every
//! parameter and input as fmi2Set* would.
use super::values::{integer_check, real_check};
use super::Instance;
use crate::bytes::{ByteReader, ByteWriter};
use crate::declare::Typed;
use crate::logging::Category;
use crate::model::{FmuError, FmuModel};
use crate::state::{Call, MachineState};
use crate::variable::Causality;

const SERIAL_MAGIC: &[u8; 8] = b"HYDROFMU";
/// 3: the model's bytes are its stored variables in table order, then its own state; the
/// last accepted time of Model Exchange follows the time.
const SERIAL_VERSION: u32 = 3;

/// Everything that fmi2GetFMUstate saves.
#[derive(Clone)]
pub struct Snapshot<M> {
    model: M,
    state: MachineState,
    time: f64,
    accepted_time: f64,
    start_time: f64,
    stop_time: Option<f64>,
    terminated_by_model: bool,
    dirty: bool,
}

impl<M> Snapshot<M> {
    /// The model as it was saved.
    pub fn model(&self) -> &M {
        &self.model
    }
}

impl<M: FmuModel> Instance<M> {
    // The FMU states the instance holds for the host, by the address it handed out.

    /// Keep `s` and return the address that is its fmi2FMUstate.
    pub(crate) fn keep_fmu_state(&mut self, s: Snapshot<M>) -> *mut std::ffi::c_void {
        let b = Box::new(s);
        let p = &*b as *const Snapshot<M> as *mut std::ffi::c_void;
        self.fmu_states.push(b);
        p
    }

    /// The index of the FMU state at address `p`, if it is one this instance holds.
    pub(crate) fn fmu_state_index(&self, p: *const std::ffi::c_void) -> Option<usize> {
        self.fmu_states.iter().position(|b| std::ptr::eq(&**b as *const Snapshot<M> as *const std::ffi::c_void, p))
    }

    /// The FMU state of index `k` (of [`Instance::fmu_state_index`]).
    pub(crate) fn fmu_state(&mut self, k: usize) -> &mut Snapshot<M> {
        &mut self.fmu_states[k]
    }

    /// Take the FMU state of index `k` out (to free it, or to use it with `&mut self` and put
    /// it back with [`Instance::put_fmu_state`]; its address does not change).
    pub(crate) fn take_fmu_state(&mut self, k: usize) -> Box<Snapshot<M>> {
        self.fmu_states.swap_remove(k)
    }

    pub(crate) fn put_fmu_state(&mut self, b: Box<Snapshot<M>>) {
        self.fmu_states.push(b)
    }

    /// [`Instance::serialize`] of the FMU state of index `k`.
    pub(crate) fn serialize_fmu_state(&self, k: usize) -> Vec<u8> {
        self.serialize(&self.fmu_states[k])
    }

    pub fn snapshot(&self) -> Snapshot<M> {
        Snapshot {
            model: self.model.clone(),
            state: self.state,
            time: self.time,
            accepted_time: self.accepted_time,
            start_time: self.start_time,
            stop_time: self.stop_time,
            terminated_by_model: self.terminated_by_model,
            dirty: self.dirty,
        }
    }

    pub fn snapshot_into(&self, s: &mut Snapshot<M>) {
        s.model.clone_from(&self.model);
        s.state = self.state;
        s.time = self.time;
        s.accepted_time = self.accepted_time;
        s.start_time = self.start_time;
        s.stop_time = self.stop_time;
        s.terminated_by_model = self.terminated_by_model;
        s.dirty = self.dirty;
    }

    /// fmi2SetFMUstate: refused (`Err` with the message) if the state is one of the other
    /// interface's machine (a Co-Simulation state set into a Model Exchange instance).
    pub fn restore(&mut self, s: &Snapshot<M>) -> Result<(), String> {
        if !s.state.occurs_in(self.interface) {
            return Err(format!(
                "the FMU state is in state {}, which a {} instance has not",
                s.state.name(),
                self.interface.name()
            ));
        }
        self.model.clone_from(&s.model);
        self.state = s.state;
        self.time = s.time;
        self.accepted_time = s.accepted_time;
        self.start_time = s.start_time;
        self.stop_time = s.stop_time;
        self.terminated_by_model = s.terminated_by_model;
        self.dirty = s.dirty;
        self.logger.log_args(Category::Events, format_args!("FMU state restored (t = {} s)", self.time));
        Ok(())
    }

    /// The serialized form: magic, format version, GUID, machine state and time, model bytes.
    pub fn serialize(&self, s: &Snapshot<M>) -> Vec<u8> {
        let mut w = ByteWriter::default();
        w.buf.extend_from_slice(SERIAL_MAGIC);
        w.u32(SERIAL_VERSION);
        w.str(&self.guid);
        w.u8(s.state.to_u8());
        w.f64(s.time);
        w.f64(s.accepted_time);
        w.f64(s.start_time);
        w.bool(s.stop_time.is_some());
        w.f64(s.stop_time.unwrap_or(0.0));
        w.bool(s.terminated_by_model);
        w.bool(s.dirty);
        w.bytes(&self.model_bytes(&s.model));
        w.buf
    }

    /// Every stored variable of `m` in table order, then the model's own state.
    pub(crate) fn model_bytes(&self, m: &M) -> Vec<u8> {
        let mut w = ByteWriter::default();
        for (&(d, k), _) in self.table.places.iter().zip(&self.table.vars) {
            let k = k as usize;
            match &self.table.decls[d as usize].typed {
                Typed::Time => {}
                Typed::Real { access, .. } => access.stored(m, k).into_iter().for_each(|x| w.f64(x)),
                Typed::Integer { access, .. } | Typed::Enumeration { access, .. } => {
                    access.stored(m, k).into_iter().for_each(|x| w.i32(x))
                }
                Typed::Boolean { access } => access.stored(m, k).into_iter().for_each(|x| w.bool(x)),
                Typed::String { access } => access.stored(m, k).into_iter().for_each(|x| w.str(&x)),
            }
        }
        m.serialize_state(&mut w);
        w.buf
    }

    /// The model of [`Instance::model_bytes`], every parameter and input checked as fmi2Set*
    /// checks it, then [`FmuModel::parameters_changed`] and [`FmuModel::deserialize_state`].
    fn model_from_bytes(&self, bytes: &[u8]) -> Result<M, FmuError> {
        let mut m = self.table.new_model()?;
        let mut r = ByteReader::new(bytes);
        for (&(d, k), v) in self.table.places.iter().zip(&self.table.vars) {
            let k = k as usize;
            let known = matches!(v.causality, Causality::Parameter | Causality::Input);
            let bad = |e: String| FmuError::new(format!("serialized FMU state: {}: {e}", v.name));
            match &self.table.decls[d as usize].typed {
                Typed::Time => {}
                Typed::Real { access, .. } if access.is_stored() => {
                    let x = r.f64()?;
                    if known {
                        real_check(v, x).map_err(bad)?;
                    }
                    access.write(&mut m, k, x).map_err(|e| bad(e.0))?;
                }
                Typed::Integer { access, .. } | Typed::Enumeration { access, .. } if access.is_stored() => {
                    let x = r.i32()?;
                    if known {
                        integer_check(self, v, x).map_err(bad)?;
                    }
                    access.write(&mut m, k, x).map_err(|e| bad(e.0))?;
                }
                Typed::Boolean { access } if access.is_stored() => {
                    access.write(&mut m, k, r.bool()?).map_err(|e| bad(e.0))?
                }
                Typed::String { access } if access.is_stored() => {
                    access.write(&mut m, k, r.string()?).map_err(|e| bad(e.0))?
                }
                _ => {}
            }
        }
        m.parameters_changed();
        m.deserialize_state(&mut r)?;
        if !r.is_empty() {
            return Err(FmuError::new("serialized model state has trailing bytes"));
        }
        Ok(m)
    }

    pub fn deserialize(&self, bytes: &[u8]) -> Result<Snapshot<M>, FmuError> {
        let mut r = ByteReader::new(bytes);
        let magic = bytes.get(..8).ok_or_else(|| FmuError::new("serialized FMU state is truncated"))?;
        if magic != SERIAL_MAGIC {
            return Err(FmuError::new("not a serialized FMU state of this FMU (bad magic)"));
        }
        r.u64()?;
        let version = r.u32()?;
        if version != SERIAL_VERSION {
            return Err(FmuError::new(format!("serialized FMU state format {version}, expected {SERIAL_VERSION}")));
        }
        let guid = r.string()?;
        if guid != self.guid {
            return Err(FmuError::new(format!("serialized FMU state is of GUID {guid}, this FMU is {}", self.guid)));
        }
        let st = r.u8()?;
        let state = MachineState::from_u8(st).ok_or_else(|| FmuError::new(format!("invalid machine state {st}")))?;
        // Only a state in which fmi2GetFMUstate is allowed can have been saved: a state of the
        // other interface, or Fatal (which refuses every call, fmi2FreeFMUstate included, so its
        // FMU states could not be freed), comes from forged bytes (fuzz_controller found it).
        if !state.occurs_in(self.interface) || !Call::GetFMUstate.allowed_in(state) {
            return Err(FmuError::new(format!(
                "serialized FMU state is in state {}, in which no FMU state of a {} instance is taken",
                state.name(),
                self.interface.name()
            )));
        }
        let time = r.f64()?;
        let accepted_time = r.f64()?;
        let start_time = r.f64()?;
        let has_stop = r.bool()?;
        let stop = r.f64()?;
        let terminated_by_model = r.bool()?;
        let dirty = r.bool()?;
        if !time.is_finite() || !accepted_time.is_finite() || !start_time.is_finite() || !stop.is_finite() {
            return Err(FmuError::new("serialized FMU state holds a non-finite time"));
        }
        let model_bytes = r.bytes()?;
        if !r.is_empty() {
            return Err(FmuError::new("serialized FMU state has trailing bytes"));
        }
        let model = self.model_from_bytes(model_bytes)?;
        Ok(Snapshot {
            model,
            state,
            time,
            accepted_time,
            start_time,
            stop_time: has_stop.then_some(stop),
            terminated_by_model,
            dirty,
        })
    }
}
