//! The safe trait a model implements to become an FMU, and what it gets from the machinery.
use crate::logging::{Category, Logger};
use crate::variable::Variable;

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
}

/// A model exported as an FMI 2.0 Co-Simulation FMU. The machinery has already checked every
/// value reference, type, causality/variability rule, finiteness and state before calling
/// `set_*`/`get_*`: implementations only map a value reference to a field.
///
/// `Clone` is the FMU state (fmi2GetFMUstate) and the rollback of a failed call.
pub trait FmuModel: Clone + Send + 'static {
    /// True if `do_step` leaves the model exactly as it was when it returns `Err` (it works on
    /// copies and commits at the end): the machinery then skips its rollback copy of the whole
    /// model before every step.
    const ATOMIC_STEP: bool = false;

    fn info() -> ModelInfo;
    /// The variable table (value references unique; vr of `time` included).
    fn variables() -> Vec<Variable>;
    /// A model with every variable at its start value.
    fn new() -> Self;

    fn get_real(&self, _vr: u32) -> Result<f64, FmuError> {
        Err(FmuError::new("model has no Real variables"))
    }
    /// Optional fast path of fmi2GetReal: the values of value references `vr, vr + 1, ...` as
    /// one slice, when the model keeps them contiguously (a `Vec7` of joint values, say), so
    /// that the machinery copies a run of consecutive value references at once instead of
    /// calling `get_real` per value. Element `j` must be exactly what `get_real(vr + j)`
    /// returns, for every `j` in the slice (`vr + j` within u32). `None` (the default):
    /// `get_real` for this `vr`.
    /// The machinery has checked every value reference it reads through the run.
    fn real_run(&self, _vr: u32) -> Option<&[f64]> {
        None
    }
    /// Optional fastest path of a kept list of fmi2GetReal (see [`FmuModel::real_block_offset`]):
    /// the Reals a master reads every step (outputs, say) as one flat array. Empty (the
    /// default): the kept lists take [`FmuModel::real_run`].
    #[inline(always)]
    fn real_block(&self) -> &[f64] {
        &[]
    }
    /// Where value reference `vr` is in [`FmuModel::real_block`]: `Some((offset, len))` if
    /// element `j < len` of `real_block()[offset..]` is, at any time, exactly what
    /// `get_real(vr + j)` returns. A function of the model type alone (no `self`): the block's
    /// layout is fixed, so the offsets of a list resolved once when the machinery keeps it
    /// are never stale. The machinery checks `offset + len` against the block's length on
    /// every copy (a shorter block takes [`FmuModel::real_run`]). `None` (the default): not in
    /// the block.
    fn real_block_offset(_vr: u32) -> Option<(usize, usize)> {
        None
    }
    /// The mirror of [`FmuModel::real_block`] for fmi2SetReal: the stored Real inputs a master
    /// writes every step as one flat mutable array. Empty (the default): the kept lists take
    /// [`FmuModel::real_input_run_mut`].
    #[inline(always)]
    fn real_input_block_mut(&mut self) -> &mut [f64] {
        &mut []
    }
    /// Where the Real input `vr` is in [`FmuModel::real_input_block_mut`]: `Some((offset,
    /// len))` if writing `x` into element `j < len` of the block from `offset` is exactly what
    /// `set_real(vr + j, x)` does (nothing else changes), every `vr + j` a Real input. A
    /// function of the type alone, as [`FmuModel::real_block_offset`].
    fn real_input_block_offset(_vr: u32) -> Option<(usize, usize)> {
        None
    }
    /// Writing an input (causality input) that passed the machinery's checks must not fail:
    /// inputs are written without a rollback copy of the model (they change every step).
    fn set_real(&mut self, _vr: u32, _value: f64) -> Result<(), FmuError> {
        Err(FmuError::new("model has no settable Real variables"))
    }
    /// Optional fast path of fmi2SetReal, the mirror of [`FmuModel::real_run`]: the stored
    /// values of the inputs (causality input) `vr, vr + 1, ...` as one mutable slice, so that
    /// the machinery copies a run of consecutive value references at once instead of calling
    /// `set_real` per value. Writing `x` into element `j` must be exactly what
    /// `set_real(vr + j, x)` does (nothing else changes), for every `j` in the slice, and
    /// every `vr + j` must be a Real input. `None` (the default): `set_real` for this `vr`.
    /// The machinery uses it only for a list of inputs it has checked, after every value of
    /// the call passed the finiteness, bounds and state checks.
    fn real_input_run_mut(&mut self, _vr: u32) -> Option<&mut [f64]> {
        None
    }
    /// Integers and enumerations.
    fn get_integer(&self, _vr: u32) -> Result<i32, FmuError> {
        Err(FmuError::new("model has no Integer variables"))
    }
    fn set_integer(&mut self, _vr: u32, _value: i32) -> Result<(), FmuError> {
        Err(FmuError::new("model has no settable Integer variables"))
    }
    fn get_boolean(&self, _vr: u32) -> Result<bool, FmuError> {
        Err(FmuError::new("model has no Boolean variables"))
    }
    fn set_boolean(&mut self, _vr: u32, _value: bool) -> Result<(), FmuError> {
        Err(FmuError::new("model has no settable Boolean variables"))
    }
    fn get_string(&self, _vr: u32) -> Result<String, FmuError> {
        Err(FmuError::new("model has no String variables"))
    }
    fn set_string(&mut self, _vr: u32, _value: &str) -> Result<(), FmuError> {
        Err(FmuError::new("model has no settable String variables"))
    }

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

    /// Append the complete model state to `out` (see [`crate::bytes::ByteWriter`]).
    fn serialize(&self, out: &mut crate::bytes::ByteWriter);
    /// Read back what `serialize` wrote.
    fn deserialize(&mut self, input: &mut crate::bytes::ByteReader) -> Result<(), FmuError>;
}
