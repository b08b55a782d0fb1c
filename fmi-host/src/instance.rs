//! One Co-Simulation instance of an [`Fmu`]: every FMI 2.0 call on it as a safe method that
//! returns the call's raw `fmi2Status` (a test checks statuses; [`Instance::check`] turns one
//! into a `Result`), plus scalar get/set by variable name. The messages it logs are recorded.
//! The get/set/doStep calls by value reference allocate nothing: a master calls them at every
//! communication step.
use crate::description::BaseType;
use crate::log::{allocate_memory, free_memory, logger, Log, Message};
use crate::{Error, Fmi2Functions, Fmu};
use hydroarm_fmi_export::types::*;
use std::cell::Cell;
use std::ffi::{c_char, c_void, CStr, CString};
use std::ptr::{null, null_mut};

/// An instance, freed (fmi2FreeInstance) on drop. Not `Send`: FMI 2.0 calls on one instance
/// must not run concurrently, and the wrapper does not move between threads.
pub struct Instance {
    /// Non-NULL: what fmi2Instantiate returned.
    component: fmi2Component,
    /// A copy of the FMU's table, so that a call loads its pointer from here.
    functions: Fmi2Functions,
    name: String,
    /// The communication point: setupExperiment's start time, then the end of the last
    /// doStep that returned fmi2OK or fmi2Warning.
    time: Cell<f64>,
    // Alive until after fmi2FreeInstance: the FMU holds their addresses.
    log: Box<Log>,
    _callbacks: Box<fmi2CallbackFunctions>,
    fmu: Fmu,
}

fn c_string(what: &str, s: &str) -> Result<CString, Error> {
    CString::new(s).map_err(|_| Error::Argument(format!("{what} {s:?} contains a NUL byte")))
}

impl Fmu {
    /// A Co-Simulation instance named `name`, with the model description's GUID, not visible,
    /// with debug logging `logging_on`.
    pub fn instantiate(&self, name: &str, logging_on: bool) -> Result<Instance, Error> {
        let c_name = c_string("instance name", name)?;
        let guid = c_string("GUID", &self.description().guid)?;
        self.instantiate_with(Some(&c_name), fmi2CoSimulation, &guid, logging_on)
            .map_err(|log| Error::Instantiate { instance: name.to_string(), log })
    }

    /// fmi2Instantiate with the arguments as given (`name` None: NULL), for a test of its
    /// checks; on NULL, the messages logged.
    pub fn instantiate_with(
        &self,
        name: Option<&CStr>,
        fmu_type: fmi2Type,
        guid: &CStr,
        logging_on: bool,
    ) -> Result<Instance, Vec<Message>> {
        let log: Box<Log> = Box::default();
        let callbacks = Box::new(fmi2CallbackFunctions {
            logger: logger(),
            allocateMemory: Some(allocate_memory),
            freeMemory: Some(free_memory),
            stepFinished: None,
            componentEnvironment: &*log as *const Log as *mut c_void,
        });
        let functions = *self.functions();
        // SAFETY: NUL-terminated strings (or NULL for the name, which the FMU must reject) and
        // callbacks that live in the returned instance until after fmi2FreeInstance.
        let component = unsafe {
            (functions.fmi2Instantiate)(
                name.map_or(null(), CStr::as_ptr),
                fmu_type,
                guid.as_ptr(),
                self.resource_location().map_or(null(), |r| r.as_ptr()),
                &*callbacks,
                fmi2False,
                fmi2Boolean::from(logging_on),
            )
        };
        if component.is_null() {
            return Err(log.messages());
        }
        Ok(Instance {
            component,
            functions,
            name: name.map_or_else(String::new, |n| n.to_string_lossy().into_owned()),
            time: Cell::new(0.0),
            log,
            _callbacks: callbacks,
            fmu: self.clone(),
        })
    }
}

/// An FMU state of one instance (fmi2GetFMUstate or fmi2DeSerializeFMUstate), freed with
/// fmi2FreeFMUstate when dropped.
pub struct FmuState<'a> {
    owner: &'a Instance,
    /// Non-NULL.
    state: fmi2FMUstate,
}

impl FmuState<'_> {
    /// fmi2FreeFMUstate now, with its status.
    pub fn free(self) -> fmi2Status {
        let (component, functions) = (self.owner.component, self.owner.functions);
        let mut state = self.into_raw();
        // SAFETY: a state of this instance, not freed yet (`into_raw` gave up the ownership).
        unsafe { (functions.fmi2FreeFMUstate)(component, &mut state) }
    }

    /// The raw state, which the caller now owns: free it with fmi2FreeFMUstate of the instance
    /// that made it (a test of the C ABI's own pointer handling).
    pub fn into_raw(self) -> fmi2FMUstate {
        let state = self.state;
        std::mem::forget(self);
        state
    }
}

impl Drop for FmuState<'_> {
    fn drop(&mut self) {
        // SAFETY: a state of this instance (which outlives it), freed only here.
        unsafe { (self.owner.functions.fmi2FreeFMUstate)(self.owner.component, &mut self.state) };
    }
}

impl Instance {
    // ---------------------------------------------------------------- identity and log

    /// The component pointer, for a test of the C ABI itself (NULL arguments and the like,
    /// through [`Instance::functions`]).
    pub fn raw(&self) -> fmi2Component {
        self.component
    }
    pub fn functions(&self) -> &Fmi2Functions {
        &self.functions
    }
    pub fn fmu(&self) -> &Fmu {
        &self.fmu
    }
    pub fn name(&self) -> &str {
        &self.name
    }
    /// See [`Fmu::vr`].
    pub fn vr(&self, name: &str) -> u32 {
        self.fmu.vr(name)
    }
    /// See [`Fmu::vrs`].
    pub fn vrs<const N: usize>(&self, base: &str) -> [u32; N] {
        self.fmu.vrs(base)
    }
    /// Every message logged so far.
    pub fn messages(&self) -> Vec<Message> {
        self.log.messages()
    }
    /// The last message of status fmi2Error or fmi2Fatal.
    pub fn last_error(&self) -> Option<Message> {
        self.log.last_error()
    }

    /// `Ok(status)` for fmi2OK and fmi2Warning, else the error naming the instance, `call`,
    /// the status and the last error the instance logged.
    #[inline]
    pub fn check(&self, status: fmi2Status, call: &'static str) -> Result<fmi2Status, Error> {
        if status == fmi2OK || status == fmi2Warning {
            Ok(status)
        } else {
            Err(self.failed(status, call))
        }
    }

    #[cold]
    #[inline(never)]
    fn failed(&self, status: fmi2Status, call: &'static str) -> Error {
        Error::Status { instance: self.name.clone(), call, status, message: self.last_error().map(|m| m.message) }
    }

    // ---------------------------------------------------------------- lifecycle

    pub fn set_debug_logging(&self, logging_on: bool, categories: &[&CStr]) -> fmi2Status {
        let ptrs: Vec<fmi2String> = categories.iter().map(|c| c.as_ptr()).collect();
        let p = if ptrs.is_empty() { null() } else { ptrs.as_ptr() };
        // SAFETY: `ptrs.len()` NUL-terminated strings (or none and NULL).
        unsafe { (self.functions.fmi2SetDebugLogging)(self.component, fmi2Boolean::from(logging_on), ptrs.len(), p) }
    }

    /// fmi2SetupExperiment; the communication point becomes `start` (s).
    pub fn setup_experiment(&self, tolerance: Option<f64>, start: f64, stop: Option<f64>) -> fmi2Status {
        self.time.set(start);
        // SAFETY: plain values.
        unsafe {
            (self.functions.fmi2SetupExperiment)(
                self.component,
                fmi2Boolean::from(tolerance.is_some()),
                tolerance.unwrap_or(0.0),
                start,
                fmi2Boolean::from(stop.is_some()),
                stop.unwrap_or(0.0),
            )
        }
    }

    pub fn enter_initialization_mode(&self) -> fmi2Status {
        // SAFETY: the component alone.
        unsafe { (self.functions.fmi2EnterInitializationMode)(self.component) }
    }
    pub fn exit_initialization_mode(&self) -> fmi2Status {
        // SAFETY: the component alone.
        unsafe { (self.functions.fmi2ExitInitializationMode)(self.component) }
    }
    pub fn terminate(&self) -> fmi2Status {
        // SAFETY: the component alone.
        unsafe { (self.functions.fmi2Terminate)(self.component) }
    }
    pub fn reset(&self) -> fmi2Status {
        // SAFETY: the component alone.
        unsafe { (self.functions.fmi2Reset)(self.component) }
    }

    /// setupExperiment (no tolerance, `start`, `stop`), enter and exit initialization mode;
    /// the first failing call is the error.
    pub fn initialize(&self, start: f64, stop: Option<f64>) -> Result<(), Error> {
        self.check(self.setup_experiment(None, start, stop), "fmi2SetupExperiment")?;
        self.check(self.enter_initialization_mode(), "fmi2EnterInitializationMode")?;
        self.check(self.exit_initialization_mode(), "fmi2ExitInitializationMode")?;
        Ok(())
    }

    // ---------------------------------------------------------------- values by value reference

    #[inline]
    pub fn get_real(&self, vr: &[u32], values: &mut [f64]) -> fmi2Status {
        assert_eq!(vr.len(), values.len(), "fmi2GetReal: one value per value reference");
        // SAFETY: two arrays of vr.len() elements, the second writable.
        unsafe { (self.functions.fmi2GetReal)(self.component, vr.as_ptr(), vr.len(), values.as_mut_ptr()) }
    }
    #[inline]
    pub fn set_real(&self, vr: &[u32], values: &[f64]) -> fmi2Status {
        assert_eq!(vr.len(), values.len(), "fmi2SetReal: one value per value reference");
        // SAFETY: two arrays of vr.len() elements.
        unsafe { (self.functions.fmi2SetReal)(self.component, vr.as_ptr(), vr.len(), values.as_ptr()) }
    }
    #[inline]
    pub fn get_integer(&self, vr: &[u32], values: &mut [i32]) -> fmi2Status {
        assert_eq!(vr.len(), values.len(), "fmi2GetInteger: one value per value reference");
        // SAFETY: two arrays of vr.len() elements, the second writable.
        unsafe { (self.functions.fmi2GetInteger)(self.component, vr.as_ptr(), vr.len(), values.as_mut_ptr()) }
    }
    #[inline]
    pub fn set_integer(&self, vr: &[u32], values: &[i32]) -> fmi2Status {
        assert_eq!(vr.len(), values.len(), "fmi2SetInteger: one value per value reference");
        // SAFETY: two arrays of vr.len() elements.
        unsafe { (self.functions.fmi2SetInteger)(self.component, vr.as_ptr(), vr.len(), values.as_ptr()) }
    }
    /// Booleans as the C type (fmi2True = 1, fmi2False = 0).
    #[inline]
    pub fn get_boolean(&self, vr: &[u32], values: &mut [fmi2Boolean]) -> fmi2Status {
        assert_eq!(vr.len(), values.len(), "fmi2GetBoolean: one value per value reference");
        // SAFETY: two arrays of vr.len() elements, the second writable.
        unsafe { (self.functions.fmi2GetBoolean)(self.component, vr.as_ptr(), vr.len(), values.as_mut_ptr()) }
    }
    #[inline]
    pub fn set_boolean(&self, vr: &[u32], values: &[fmi2Boolean]) -> fmi2Status {
        assert_eq!(vr.len(), values.len(), "fmi2SetBoolean: one value per value reference");
        // SAFETY: two arrays of vr.len() elements.
        unsafe { (self.functions.fmi2SetBoolean)(self.component, vr.as_ptr(), vr.len(), values.as_ptr()) }
    }
    /// Strings copied out of the FMU (its pointers are valid only until its next call).
    pub fn get_string(&self, vr: &[u32], values: &mut [String]) -> fmi2Status {
        assert_eq!(vr.len(), values.len(), "fmi2GetString: one value per value reference");
        let mut ptrs: Vec<fmi2String> = vec![null(); vr.len()];
        // SAFETY: two arrays of vr.len() elements, the second writable.
        let status =
            unsafe { (self.functions.fmi2GetString)(self.component, vr.as_ptr(), vr.len(), ptrs.as_mut_ptr()) };
        if status == fmi2OK || status == fmi2Warning {
            for (v, p) in values.iter_mut().zip(ptrs) {
                *v = if p.is_null() {
                    String::new()
                } else {
                    // SAFETY: a NUL-terminated string of the FMU, valid until its next call.
                    unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
                };
            }
        }
        status
    }
    pub fn set_string(&self, vr: &[u32], values: &[&CStr]) -> fmi2Status {
        assert_eq!(vr.len(), values.len(), "fmi2SetString: one value per value reference");
        let ptrs: Vec<fmi2String> = values.iter().map(|s| s.as_ptr()).collect();
        // SAFETY: two arrays of vr.len() elements, the strings NUL-terminated.
        unsafe { (self.functions.fmi2SetString)(self.component, vr.as_ptr(), vr.len(), ptrs.as_ptr()) }
    }

    // ---------------------------------------------------------------- values by name

    /// The value of the variable `name` (`f64` for a Real, `i32` for an Integer or an
    /// Enumeration, `bool`, `String`).
    pub fn get<T: GetValue>(&self, name: &str) -> Result<T, Error> {
        let vr = self.fmu.description().value_reference(name, T::TYPE)?;
        let (status, value) = T::get(self, vr);
        self.check(status, T::GET)?;
        Ok(value)
    }

    /// Set the variable `name` (`f64`, `i32`, `bool` or `&str` as for [`Instance::get`]).
    pub fn set<T: SetValue>(&self, name: &str, value: T) -> Result<(), Error> {
        let vr = self.fmu.description().value_reference(name, T::TYPE)?;
        let status = value.set(self, vr)?;
        self.check(status, T::SET)?;
        Ok(())
    }

    // ---------------------------------------------------------------- stepping

    /// fmi2DoStep from `t` over `h` (s); on fmi2OK or fmi2Warning the communication point
    /// becomes `t + h`.
    #[inline]
    pub fn do_step(&self, t: f64, h: f64, no_set_fmu_state_prior: bool) -> fmi2Status {
        // SAFETY: plain values.
        let status =
            unsafe { (self.functions.fmi2DoStep)(self.component, t, h, fmi2Boolean::from(no_set_fmu_state_prior)) };
        if status == fmi2OK || status == fmi2Warning {
            self.time.set(t + h);
        }
        status
    }
    /// fmi2DoStep from the communication point over `h` (s), no FMU state set before it.
    #[inline]
    pub fn step(&self, h: f64) -> fmi2Status {
        self.do_step(self.time.get(), h, true)
    }
    /// The communication point (s), see [`Instance::do_step`].
    pub fn time(&self) -> f64 {
        self.time.get()
    }
    /// Move the communication point (s), e.g. to the time of a state set by fmi2SetFMUstate.
    pub fn set_time(&self, t: f64) {
        self.time.set(t);
    }
    pub fn cancel_step(&self) -> fmi2Status {
        // SAFETY: the component alone.
        unsafe { (self.functions.fmi2CancelStep)(self.component) }
    }

    pub fn get_status(&self, kind: fmi2StatusKind, value: &mut fmi2Status) -> fmi2Status {
        // SAFETY: one writable value.
        unsafe { (self.functions.fmi2GetStatus)(self.component, kind, value) }
    }
    pub fn get_real_status(&self, kind: fmi2StatusKind, value: &mut f64) -> fmi2Status {
        // SAFETY: one writable value.
        unsafe { (self.functions.fmi2GetRealStatus)(self.component, kind, value) }
    }
    pub fn get_integer_status(&self, kind: fmi2StatusKind, value: &mut i32) -> fmi2Status {
        // SAFETY: one writable value.
        unsafe { (self.functions.fmi2GetIntegerStatus)(self.component, kind, value) }
    }
    pub fn get_boolean_status(&self, kind: fmi2StatusKind, value: &mut fmi2Boolean) -> fmi2Status {
        // SAFETY: one writable value.
        unsafe { (self.functions.fmi2GetBooleanStatus)(self.component, kind, value) }
    }
    /// The string copied out of the FMU.
    pub fn get_string_status(&self, kind: fmi2StatusKind, value: &mut String) -> fmi2Status {
        let mut p: fmi2String = null();
        // SAFETY: one writable pointer.
        let status = unsafe { (self.functions.fmi2GetStringStatus)(self.component, kind, &mut p) };
        if !p.is_null() {
            // SAFETY: a NUL-terminated string of the FMU, valid until its next call.
            *value = unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned();
        }
        status
    }

    // ---------------------------------------------------------------- derivatives

    /// fmi2GetDirectionalDerivative: `dv_unknown` = d(unknown)/d(known) `dv_known`.
    pub fn get_directional_derivative(
        &self,
        unknown: &[u32],
        known: &[u32],
        dv_known: &[f64],
        dv_unknown: &mut [f64],
    ) -> fmi2Status {
        assert_eq!(known.len(), dv_known.len(), "one seed per known");
        assert_eq!(unknown.len(), dv_unknown.len(), "one result per unknown");
        // SAFETY: four arrays of the lengths passed, the last writable.
        unsafe {
            (self.functions.fmi2GetDirectionalDerivative)(
                self.component,
                unknown.as_ptr(),
                unknown.len(),
                known.as_ptr(),
                known.len(),
                dv_known.as_ptr(),
                dv_unknown.as_mut_ptr(),
            )
        }
    }
    pub fn set_real_input_derivatives(&self, vr: &[u32], order: &[i32], values: &[f64]) -> fmi2Status {
        assert!(vr.len() == order.len() && vr.len() == values.len(), "one order and value per vr");
        // SAFETY: three arrays of vr.len() elements.
        unsafe {
            (self.functions.fmi2SetRealInputDerivatives)(
                self.component,
                vr.as_ptr(),
                vr.len(),
                order.as_ptr(),
                values.as_ptr(),
            )
        }
    }
    pub fn get_real_output_derivatives(&self, vr: &[u32], order: &[i32], values: &mut [f64]) -> fmi2Status {
        assert!(vr.len() == order.len() && vr.len() == values.len(), "one order and value per vr");
        // SAFETY: three arrays of vr.len() elements, the last writable.
        unsafe {
            (self.functions.fmi2GetRealOutputDerivatives)(
                self.component,
                vr.as_ptr(),
                vr.len(),
                order.as_ptr(),
                values.as_mut_ptr(),
            )
        }
    }

    // ---------------------------------------------------------------- FMU state

    /// A copy of the instance's state (fmi2GetFMUstate into a new state).
    pub fn get_fmu_state(&self) -> Result<FmuState<'_>, Error> {
        let mut state: fmi2FMUstate = null_mut();
        // SAFETY: one writable pointer, NULL: the FMU allocates a new state.
        let status = unsafe { (self.functions.fmi2GetFMUstate)(self.component, &mut state) };
        self.check(status, "fmi2GetFMUstate")?;
        self.owned(state, "fmi2GetFMUstate")
    }

    /// fmi2GetFMUstate into an existing state (the FMU overwrites it).
    pub fn update_fmu_state(&self, state: &mut FmuState<'_>) -> fmi2Status {
        self.assert_owner(state);
        // SAFETY: a state of this instance; the FMU may replace the pointer.
        let status = unsafe { (self.functions.fmi2GetFMUstate)(self.component, &mut state.state) };
        assert!(!state.state.is_null(), "fmi2GetFMUstate set the state to NULL");
        status
    }

    pub fn set_fmu_state(&self, state: &FmuState<'_>) -> fmi2Status {
        self.assert_owner(state);
        // SAFETY: a live state of this instance.
        unsafe { (self.functions.fmi2SetFMUstate)(self.component, state.state) }
    }

    /// fmi2SerializedFMUstateSize then fmi2SerializeFMUstate.
    pub fn serialize_fmu_state(&self, state: &FmuState<'_>) -> Result<Vec<u8>, Error> {
        self.assert_owner(state);
        let mut size = 0usize;
        // SAFETY: a live state of this instance, one writable size.
        let status = unsafe { (self.functions.fmi2SerializedFMUstateSize)(self.component, state.state, &mut size) };
        self.check(status, "fmi2SerializedFMUstateSize")?;
        let mut bytes = vec![0u8; size];
        // SAFETY: a live state of this instance and a writable buffer of `size` bytes.
        let status = unsafe {
            (self.functions.fmi2SerializeFMUstate)(self.component, state.state, bytes.as_mut_ptr().cast(), size)
        };
        self.check(status, "fmi2SerializeFMUstate")?;
        Ok(bytes)
    }

    /// A new state of this instance from serialized bytes.
    pub fn deserialize_fmu_state(&self, bytes: &[u8]) -> Result<FmuState<'_>, Error> {
        let mut state: fmi2FMUstate = null_mut();
        // SAFETY: `bytes.len()` readable bytes and one writable pointer, NULL: a new state.
        let status = unsafe {
            (self.functions.fmi2DeSerializeFMUstate)(
                self.component,
                bytes.as_ptr().cast::<c_char>(),
                bytes.len(),
                &mut state,
            )
        };
        self.check(status, "fmi2DeSerializeFMUstate")?;
        self.owned(state, "fmi2DeSerializeFMUstate")
    }

    fn owned(&self, state: fmi2FMUstate, call: &'static str) -> Result<FmuState<'_>, Error> {
        if state.is_null() {
            return Err(Error::Status {
                instance: self.name.clone(),
                call,
                status: fmi2OK,
                message: Some("fmi2OK but no state".into()),
            });
        }
        Ok(FmuState { owner: self, state })
    }

    fn assert_owner(&self, state: &FmuState<'_>) {
        assert!(std::ptr::eq(state.owner, self), "an FMU state is used with the instance that made it only");
    }
}

impl Drop for Instance {
    fn drop(&mut self) {
        // SAFETY: the component fmi2Instantiate returned, freed only here; the log and the
        // callbacks it refers to are dropped after this.
        unsafe { (self.functions.fmi2FreeInstance)(self.component) };
    }
}

/// A scalar type [`Instance::get`] reads.
pub trait GetValue: Sized {
    const TYPE: BaseType;
    const GET: &'static str;
    fn get(inst: &Instance, vr: u32) -> (fmi2Status, Self);
}

/// A scalar type [`Instance::set`] writes.
pub trait SetValue {
    const TYPE: BaseType;
    const SET: &'static str;
    fn set(self, inst: &Instance, vr: u32) -> Result<fmi2Status, Error>;
}

impl GetValue for f64 {
    const TYPE: BaseType = BaseType::Real;
    const GET: &'static str = "fmi2GetReal";
    fn get(inst: &Instance, vr: u32) -> (fmi2Status, Self) {
        let mut v = [f64::NAN];
        (inst.get_real(&[vr], &mut v), v[0])
    }
}
impl GetValue for i32 {
    const TYPE: BaseType = BaseType::Integer;
    const GET: &'static str = "fmi2GetInteger";
    fn get(inst: &Instance, vr: u32) -> (fmi2Status, Self) {
        let mut v = [0];
        (inst.get_integer(&[vr], &mut v), v[0])
    }
}
impl GetValue for bool {
    const TYPE: BaseType = BaseType::Boolean;
    const GET: &'static str = "fmi2GetBoolean";
    fn get(inst: &Instance, vr: u32) -> (fmi2Status, Self) {
        let mut v = [fmi2False];
        (inst.get_boolean(&[vr], &mut v), v[0] != fmi2False)
    }
}
impl GetValue for String {
    const TYPE: BaseType = BaseType::String;
    const GET: &'static str = "fmi2GetString";
    fn get(inst: &Instance, vr: u32) -> (fmi2Status, Self) {
        let mut v = [String::new()];
        let status = inst.get_string(&[vr], &mut v);
        let [s] = v;
        (status, s)
    }
}

impl SetValue for f64 {
    const TYPE: BaseType = BaseType::Real;
    const SET: &'static str = "fmi2SetReal";
    fn set(self, inst: &Instance, vr: u32) -> Result<fmi2Status, Error> {
        Ok(inst.set_real(&[vr], &[self]))
    }
}
impl SetValue for i32 {
    const TYPE: BaseType = BaseType::Integer;
    const SET: &'static str = "fmi2SetInteger";
    fn set(self, inst: &Instance, vr: u32) -> Result<fmi2Status, Error> {
        Ok(inst.set_integer(&[vr], &[self]))
    }
}
impl SetValue for bool {
    const TYPE: BaseType = BaseType::Boolean;
    const SET: &'static str = "fmi2SetBoolean";
    fn set(self, inst: &Instance, vr: u32) -> Result<fmi2Status, Error> {
        Ok(inst.set_boolean(&[vr], &[fmi2Boolean::from(self)]))
    }
}
impl SetValue for &str {
    const TYPE: BaseType = BaseType::String;
    const SET: &'static str = "fmi2SetString";
    fn set(self, inst: &Instance, vr: u32) -> Result<fmi2Status, Error> {
        let s = c_string("string value", self)?;
        Ok(inst.set_string(&[vr], &[&s]))
    }
}
