//! The safe trait a model implements to become an FMU, and what it gets from the machinery.
use crate::bytes::{ByteReader, ByteWriter};
use crate::declare::Declarations;
use crate::derivatives::{not_provided, Capabilities, DerivativeMode};
use crate::logging::{Category, Logger};

/// An error of the model; the machinery logs `.0` and returns fmi2Error.
#[derive(Debug, Clone, PartialEq)]
pub struct FmuError(pub String);

impl FmuError {
    pub fn new(msg: impl Into<String>) -> Self {
        FmuError(msg.into())
    }
}

impl std::fmt::Display for FmuError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}
impl std::error::Error for FmuError {}

/// Result of a successful step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum StepOutcome {
    /// Step done (fmi2OK).
    Ok,
    /// Step done with a warning the model has logged (fmi2Warning).
    Warning,
    /// The model ended the simulation after integrating up to this time (s, between the step's
    /// start and end): fmi2Discard, StepFailed state, fmi2GetBooleanStatus(fmi2Terminated) true,
    /// fmi2GetRealStatus(fmi2LastSuccessfulTime) = this time.
    EndedAt(f64),
}

/// What the model may do during a call: log through the host.
pub struct Context<'a> {
    pub(crate) logger: &'a Logger,
}

impl<'a> Context<'a> {
    /// A context logging through `logger` (the machinery makes one per call; in-process users
    /// of a model can make their own, e.g. with a `Logger` whose callback is `None`).
    pub fn new(logger: &'a Logger) -> Self {
        Context { logger }
    }
    pub fn log(&self, category: Category, msg: &str) {
        self.logger.log(category, msg)
    }
    pub fn event(&self, msg: &str) {
        self.logger.log(Category::Events, msg)
    }
    pub fn warning(&self, msg: &str) {
        self.logger.log(Category::StatusWarning, msg)
    }
    /// Whether a message of `category` would reach the host (so that a model can skip
    /// preparing one); [`Context::log_args`] checks it itself.
    pub fn is_enabled(&self, category: Category) -> bool {
        self.logger.is_enabled(category)
    }
    /// Log a message formatted only if it reaches the host: `ctx.log_args(Category::Events,
    /// format_args!("..."))`.
    pub fn log_args(&self, category: Category, msg: std::fmt::Arguments<'_>) {
        self.logger.log_args(category, msg)
    }
}

/// An enumeration type declared in TypeDefinitions: (item name, value, description).
#[derive(Debug, Clone, PartialEq)]
pub struct EnumType {
    pub name: &'static str,
    pub description: &'static str,
    pub items: Vec<(&'static str, i32, &'static str)>,
}

/// Static facts about the model for the modelDescription and the C ABI.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelInfo {
    /// Also the shared library name (binaries/linux64/<id>.so) = the cdylib's `[lib] name`.
    pub model_identifier: &'static str,
    pub model_name: &'static str,
    pub description: &'static str,
    pub author: &'static str,
    pub version: &'static str,
    /// Default experiment: start, stop (s), tolerance, step size (s).
    pub start_time: f64,
    pub stop_time: f64,
    pub tolerance: f64,
    pub step_size: f64,
    /// True if do_step accepts any positive step size (declared in the XML).
    pub can_handle_variable_step: bool,
    pub enum_types: Vec<EnumType>,
    /// Model Exchange (FMI 2.0 chapter 3) beside Co-Simulation, in the same binary: the
    /// modelDescription gets a `<ModelExchange>` element and fmi2Instantiate accepts
    /// fmi2ModelExchange. The continuous states are the variables that others are declared
    /// derivatives of ([`crate::Declaration::derivative_of`]); the FMU crate exports the ME
    /// functions with `export_fmi2!(Model, model_exchange)`.
    pub model_exchange: bool,
    /// Model Exchange: the number of event indicators (numberOfEventIndicators), computed by
    /// [`FmuModel::event_indicators`].
    pub event_indicators: usize,
    /// The optional derivative capabilities ([`crate::derivatives`]); each flag set needs its
    /// method of [`FmuModel`] implemented.
    pub capabilities: Capabilities,
}

impl Default for ModelInfo {
    /// Nothing named; default experiment 0 to 1 s with steps of 1 ms, tolerance 1e-6, any step
    /// size accepted; no enumeration type; Co-Simulation only, no optional capability.
    fn default() -> Self {
        ModelInfo {
            model_identifier: "",
            model_name: "",
            description: "",
            author: "",
            version: "",
            start_time: 0.0,
            stop_time: 1.0,
            tolerance: 1e-6,
            step_size: 1e-3,
            can_handle_variable_step: true,
            enum_types: Vec::new(),
            model_exchange: false,
            event_indicators: 0,
            capabilities: Capabilities::default(),
        }
    }
}

/// A model exported as an FMI 2.0 Co-Simulation FMU: its variables, declared once
/// ([`FmuModel::declare`]), and its behaviour. The machinery reads and writes the variables
/// through their declarations, after it has checked every value reference, type,
/// causality/variability rule, finiteness, bound and state: a model has no get or set to write.
///
/// `Clone` is the FMU state (fmi2GetFMUstate) and the rollback of a failed call.
pub trait FmuModel: Clone + Send + 'static {
    /// True if `do_step` leaves the model exactly as it was when it returns `Err` (it works on
    /// copies and commits at the end): the machinery then skips its rollback copy of the whole
    /// model before every step.
    const ATOMIC_STEP: bool = false;

    fn info() -> ModelInfo;
    /// Every variable, in the order of the modelDescription (see [`crate::declare`]).
    fn declare(v: &mut Declarations<Self>);
    /// The model before its declared starts are written into it: every variable declared
    /// without `.start(...)` takes its start from here.
    fn new() -> Self;

    /// Called after an fmi2Set* call wrote a parameter (not after inputs), after the starts
    /// are written into a new model and after a serialized state is read back: derived data
    /// is stale from here until the model rebuilds it.
    fn parameters_changed(&mut self) {}
    /// Recompute outputs after inputs/parameters changed (called after initialisation and by
    /// the first fmi2Get* that follows a fmi2Set* or a fmi2DoStep: lazily, so a step followed by
    /// new inputs computes them once). Direct feedthrough lives here. An error is reported by
    /// that fmi2Get*, the step itself stays done.
    fn update_outputs(&mut self, _ctx: &Context, _time: f64) -> Result<(), FmuError> {
        Ok(())
    }
    /// fmi2EnterInitializationMode (start time known).
    fn enter_initialization(&mut self, _ctx: &Context, _start_time: f64) -> Result<(), FmuError> {
        Ok(())
    }
    /// fmi2ExitInitializationMode: parameters are final; compute the initial state.
    fn exit_initialization(&mut self, _ctx: &Context, _time: f64) -> Result<(), FmuError> {
        Ok(())
    }
    /// Advance from `time` to `time + step` (s) with the inputs held. On `Err` the machinery
    /// restores the model as it was before the step and the instance goes to the Error state.
    fn do_step(&mut self, ctx: &Context, time: f64, step: f64) -> Result<StepOutcome, FmuError>;
    /// fmi2Terminate.
    fn terminate(&mut self, _ctx: &Context) -> Result<(), FmuError> {
        Ok(())
    }

    /// The model's state that is not a stored variable (the machinery serializes those
    /// itself): internal states, flags. Default: none.
    fn serialize_state(&self, _out: &mut ByteWriter) {}
    /// Read back what `serialize_state` wrote, after the stored variables were restored and
    /// [`FmuModel::parameters_changed`] was called; `Err` if the state is not one the model
    /// can continue from.
    fn deserialize_state(&mut self, _input: &mut ByteReader) -> Result<(), FmuError> {
        Ok(())
    }

    /// Model Exchange ([`ModelInfo::model_exchange`]): the event indicators at `time` (s) into
    /// `z` (of length [`ModelInfo::event_indicators`]), at the current states and inputs. The
    /// machinery reads and writes the continuous states and reads their derivatives through
    /// the declarations; only this hook and the next are the model's.
    fn event_indicators(&mut self, _ctx: &Context, _time: f64, _z: &mut [f64]) -> Result<(), FmuError> {
        Ok(())
    }
    /// Model Exchange: fmi2CompletedIntegratorStep, the host's integrator accepted the states
    /// at `time` (s) (where a model notes what happened in the step: contacts, say).
    fn completed_integrator_step(&mut self, _ctx: &Context, _time: f64) -> Result<(), FmuError> {
        Ok(())
    }

    /// fmi2GetDirectionalDerivative (if `capabilities.provides_directional_derivative`):
    /// `out[i] = sum_j d unknowns[i] / d knowns[j] * seed[j]` at the current state and inputs
    /// (the outputs are up to date, [`FmuModel::update_outputs`] has run). The machinery has
    /// checked that every unknown and known is a Real allowed in `mode` ([`DerivativeMode`]),
    /// that the seed is finite and the lengths agree; it checks `out` for finiteness after.
    /// A partial the model cannot give is an `Err` naming it; a pair without a declared
    /// dependency must give exactly 0.
    fn directional_derivative(
        &mut self,
        _ctx: &Context,
        _mode: DerivativeMode,
        _unknowns: &[u32],
        _knowns: &[u32],
        _seed: &[f64],
        _out: &mut [f64],
    ) -> Result<(), FmuError> {
        Err(not_provided("providesDirectionalDerivative = false"))
    }

    /// fmi2GetRealOutputDerivatives (if `capabilities.max_output_derivative_order > 0`): the
    /// `orders[i]`-th time derivative of output `vrs[i]` at the current time. The machinery
    /// has checked that each vr is a Real output and each order is in `1..=max`.
    fn output_derivatives(
        &mut self,
        _ctx: &Context,
        _vrs: &[u32],
        _orders: &[i32],
        _out: &mut [f64],
    ) -> Result<(), FmuError> {
        Err(not_provided("maxOutputDerivativeOrder = 0"))
    }

    /// fmi2SetRealInputDerivatives (if `capabilities.can_interpolate_inputs`): the first time
    /// derivative (per s) of each continuous Real input `vrs[i]`, used by the steps that follow
    /// until it is set again (FMI 2.0, 4.2.1). Checked by the machinery: every vr a continuous
    /// Real input, order 1, every value finite.
    fn set_input_derivatives(&mut self, _vrs: &[u32], _values: &[f64]) -> Result<(), FmuError> {
        Err(not_provided("canInterpolateInputs = false"))
    }
}
