//! One FMU instance: the model, its machine state, time and logger, and the checked operations
//! behind every FMI call, by concept: [`values`] (fmi2Get*/fmi2Set*), [`kept`] (the fast path
//! of the value lists a master passes every step), [`lifecycle`] (setup, initialisation,
//! steps, termination, status), [`model_exchange`] (the Model Exchange calls) and
//! [`snapshot`] (FMU state). Everything here is safe Rust on
//! slices; [`crate::abi`] turns C pointers into slices and calls these.
mod derivatives;
mod finite;
mod kept;
mod lifecycle;
mod model_exchange;
mod snapshot;
mod values;

pub use snapshot::Snapshot;

use crate::logging::Logger;
use crate::model::{EnumType, FmuError, FmuModel};
use crate::state::{Call, Interface, MachineState};
use crate::table::Table;
use kept::{KeptInputs, KeptList};
use std::ffi::CString;
use std::sync::Arc;

pub(crate) const INSTANCE_MAGIC: u64 = 0x4859_4452_4f49_4e53; // "HYDROINS"

/// The relative/absolute tolerance on `currentCommunicationPoint` and the stop time:
/// |a - b| <= TIME_TOL * max(1, |b|).
pub const TIME_TOL: f64 = 1e-9;

/// Lists of value references this long or longer are kept by fmi2GetReal / fmi2SetReal
/// (`plain_reals`, `real_inputs`); a shorter one is checked per value, which costs less than
/// comparing it with the kept one (one or two values: the single-value set + get of a master
/// probing a variable).
pub const KEPT_LIST_MIN: usize = 8;

/// A result whose error has already been logged: the call returns fmi2Error.
pub type Res<T = ()> = Result<T, Logged>;
#[derive(Debug)]
pub struct Logged;

pub struct Instance<M: FmuModel> {
    pub(crate) magic: u64,
    model: M,
    /// The rollback copy of a call that may fail half-way (a step of a model whose step is not
    /// atomic, a set of parameters).
    backup: M,
    /// The declarations expanded: per value reference what the value calls check and where
    /// the value lives (built once per process, [`crate::Shared`]).
    table: Arc<Table<M>>,
    pub(crate) state: MachineState,
    /// fmuType of fmi2Instantiate: the state machine the instance follows.
    pub(crate) interface: Interface,
    time: f64,
    /// Model Exchange: the time of the last accepted point (end of initialisation, an event,
    /// fmi2CompletedIntegratorStep): fmi2SetTime may not go back before it.
    accepted_time: f64,
    start_time: f64,
    stop_time: Option<f64>,
    terminated_by_model: bool,
    /// Inputs/parameters changed since the outputs were last computed.
    dirty: bool,
    pub(crate) logger: Logger,
    guid: String,
    step_size: f64,
    variable_step: bool,
    enum_types: Vec<EnumType>,
    /// Strings returned by fmi2GetString, valid until the next call on the instance.
    pub(crate) strings: Vec<CString>,
    /// The value references of the last fmi2GetReal of at least [`KEPT_LIST_MIN`] plain Reals:
    /// the table never changes, so the same list (what a co-simulation master passes every
    /// step) is known valid by one comparison, and is read run by run.
    plain_reals: KeptList<M>,
    /// The last fmi2SetReal of at least [`KEPT_LIST_MIN`] stored inputs.
    real_inputs: KeptInputs<M>,
    /// The FMU states of this instance the host holds ([`snapshot`]): an fmi2FMUstate is the
    /// address of one of them, so the host's pointer is looked up here, never dereferenced,
    /// and fmi2FreeInstance frees those the host has not (FMI 2.0, 2.1.5).
    fmu_states: Vec<Box<Snapshot<M>>>,
}

impl<M: FmuModel> Instance<M> {
    /// A new instance of a valid table and a model made by its [`Table::new_model`].
    pub(crate) fn new(logger: Logger, guid: String, table: Arc<Table<M>>, model: M, interface: Interface) -> Self {
        let info = M::info();
        Instance {
            magic: INSTANCE_MAGIC,
            backup: model.clone(),
            model,
            table,
            state: MachineState::Instantiated,
            interface,
            time: info.start_time,
            accepted_time: info.start_time,
            start_time: info.start_time,
            stop_time: None,
            terminated_by_model: false,
            dirty: true,
            logger,
            guid,
            step_size: info.step_size,
            variable_step: info.can_handle_variable_step,
            enum_types: info.enum_types,
            strings: Vec::new(),
            plain_reals: KeptList::default(),
            real_inputs: KeptInputs::default(),
            fmu_states: Vec::new(),
        }
    }

    /// A Co-Simulation instance without the C ABI (for in-process use and tests): the checks
    /// of fmi2Instantiate on the declarations, the GUID computed, messages to `logger`.
    pub fn in_process(logger: Logger) -> Result<Self, String> {
        Self::in_process_as(logger, Interface::CoSimulation)
    }

    /// [`Instance::in_process`] of either interface (Model Exchange only for a model that
    /// declares it, [`crate::ModelInfo::model_exchange`]).
    pub fn in_process_as(logger: Logger, interface: Interface) -> Result<Self, String> {
        if interface == Interface::ModelExchange && !M::info().model_exchange {
            return Err("this FMU is Co-Simulation only (ModelInfo::model_exchange is false)".into());
        }
        let table = Table::<M>::new().map_err(|e| e.join("; "))?;
        let guid = crate::description::guid_of(&M::info(), &table.vars)?;
        let model = table.new_model().map_err(|e| e.0)?;
        Ok(Self::new(logger, guid, Arc::new(table), model, interface))
    }

    /// Whether the model that fmi2Instantiate, fmi2Reset and fmi2DeSerializeFMUstate start
    /// from (a clone of one built once per process) is, in every byte of its FMU state, a model
    /// built afresh (`M::new`, the starts written): the check, for each model's tests, that the
    /// clone is only speed. `M::new` must not depend on anything but the code.
    pub fn check_prototype() -> Result<(), String> {
        let inst = Self::in_process(Logger::new(None, std::ptr::null_mut(), "check", false))?;
        let fresh = inst.model_bytes(&inst.table.build_model().map_err(|e| e.0)?);
        for (what, m) in
            [("the instance's model", inst.model.clone()), ("a second clone", inst.table.new_model().map_err(|e| e.0)?)]
        {
            if inst.model_bytes(&m) != fresh {
                return Err(format!("{what} differs from a model built afresh"));
            }
        }
        Ok(())
    }

    pub fn interface(&self) -> Interface {
        self.interface
    }
    pub fn state(&self) -> MachineState {
        self.state
    }

    pub fn model(&self) -> &M {
        &self.model
    }
    pub fn time(&self) -> f64 {
        self.time
    }

    /// Log an error naming the call and return `Logged`.
    pub(crate) fn err<T>(&self, call: Call, msg: impl AsRef<str>) -> Res<T> {
        self.logger.error(&format!("{}: {}", call.name(), msg.as_ref()));
        Err(Logged)
    }

    fn model_err<T>(&self, call: Call, e: FmuError) -> Res<T> {
        self.err(call, e.0)
    }
}

#[cfg(test)]
mod me_tests;
#[cfg(test)]
pub(crate) mod test_model;
#[cfg(test)]
mod tests;
