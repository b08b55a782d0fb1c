//! One FMU instance: the model, its machine state, time, logger, and the checked operations
//! behind every FMI call. Everything here is safe Rust on slices; `abi` turns C pointers into
//! slices and calls these.
use crate::bytes::{ByteReader, ByteWriter};
use crate::finite::all_finite_fast;
use crate::kept::{read_reals, KeptList};
use crate::logging::{Category, Logger};
use crate::model::{Context, FmuError, FmuModel, StepOutcome};
use crate::state::{Call, MachineState};
use crate::types::*;
use crate::variable::{BaseType, Causality, Kind, Variable};
use crate::vr_table::{Slot, VrTable};
use std::ffi::CString;

pub(crate) const INSTANCE_MAGIC: u64 = 0x4859_4452_4f49_4e53; // "HYDROINS"
pub(crate) const SNAPSHOT_MAGIC: u64 = 0x4859_4452_4f53_4e50; // "HYDROSNP"
const SERIAL_MAGIC: &[u8; 8] = b"HYDROFMU";
const SERIAL_VERSION: u32 = 1;

/// The relative/absolute tolerance on `currentCommunicationPoint` and the stop time:
/// |a - b| <= TIME_TOL * max(1, |b|).
pub const TIME_TOL: f64 = 1e-9;

/// Everything that fmi2GetFMUstate saves.
#[derive(Clone)]
pub struct Snapshot<M> {
    pub(crate) magic: u64,
    model: M,
    state: MachineState,
    time: f64,
    start_time: f64,
    stop_time: Option<f64>,
    terminated_by_model: bool,
    dirty: bool,
}

pub struct Instance<M: FmuModel> {
    pub(crate) magic: u64,
    model: M,
    backup: M,
    vars: Vec<Variable>,
    /// Per value reference: what every fmi2Get*/fmi2Set* checks per value.
    table: VrTable,
    pub(crate) state: MachineState,
    time: f64,
    start_time: f64,
    stop_time: Option<f64>,
    terminated_by_model: bool,
    /// Inputs/parameters changed since the outputs were last computed.
    dirty: bool,
    pub(crate) logger: Logger,
    guid: String,
    step_size: f64,
    variable_step: bool,
    enum_types: Vec<crate::model::EnumType>,
    /// Strings returned by fmi2GetString, valid until the next call on the instance.
    pub(crate) strings: Vec<CString>,
    /// The value references of the last fmi2GetReal of at least [`KEPT_LIST_MIN`] values that
    /// took the fast path (all plain Reals, [`VrTable::is_plain`]): the table never changes,
    /// so the same list (what a co-simulation master passes every step) is known valid by one
    /// comparison, and is read run by run ([`KeptList::read`]).
    plain_reals: KeptList,
    /// The last fmi2SetReal of at least [`KEPT_LIST_MIN`] inputs only.
    real_inputs: KeptInputs,
}

/// The list of the last fmi2SetReal of at least [`KEPT_LIST_MIN`] inputs only (every vr a Real
/// input settable in `state`), with each value's [min, max]: the same list in the same state is
/// checked per value only for finiteness and bounds, and written run by run
/// ([`KeptList::write`]) without the per-value slot lookups.
#[derive(Debug, Default)]
struct KeptInputs {
    /// The state the list was checked in; `None`: no list kept.
    state: Option<MachineState>,
    list: KeptList,
    /// min and max of each value of the list, clamped to the finite range
    /// ([`KeptInputs::finite_bounds`]), apart so that the check of a call's values vectorises.
    lo: Vec<f64>,
    hi: Vec<f64>,
    /// No value of the list has a finite bound (every `lo` is -f64::MAX, every `hi`
    /// f64::MAX): the check of `lo <= x <= hi` is then exactly "finite"
    /// ([`all_finite_fast`]).
    unbounded: bool,
}

impl KeptInputs {
    /// [min, max] (-inf / +inf where absent) as [max(min, -f64::MAX), min(max, f64::MAX)]:
    /// `lo <= x <= hi` then holds exactly when x is finite and within [min, max] (NaN fails
    /// both comparisons, -inf the first, +inf the second), the check of `Slot::real_ok` in
    /// two comparisons. A NaN bound stays NaN (nothing passes, as in `real_ok`).
    fn finite_bounds(min: f64, max: f64) -> (f64, f64) {
        let lo = if min.is_nan() { min } else { min.max(-f64::MAX) };
        let hi = if max.is_nan() { max } else { max.min(f64::MAX) };
        (lo, hi)
    }
}

/// Lists of value references this long or longer are kept by fmi2GetReal / fmi2SetReal
/// (`plain_reals`, `real_inputs`); a shorter one is checked per value, which costs less than
/// comparing it with the kept one (one or two values: the single-value set + get of a master
/// probing a variable).
pub const KEPT_LIST_MIN: usize = 8;

/// A result whose error has already been logged: the call returns fmi2Error.
pub type Res<T = ()> = Result<T, Logged>;
#[derive(Debug)]
pub struct Logged;

fn tol(t: f64) -> f64 {
    TIME_TOL * t.abs().max(1.0)
}

impl<M: FmuModel> Instance<M> {
    /// A new instance after all instantiation checks passed.
    pub fn new(logger: Logger, guid: String) -> Self {
        let vars = M::variables();
        let table = VrTable::new(&vars);
        let info = M::info();
        let model = M::new();
        Instance {
            magic: INSTANCE_MAGIC,
            backup: model.clone(),
            model,
            vars,
            table,
            state: MachineState::Instantiated,
            time: info.start_time,
            start_time: info.start_time,
            stop_time: None,
            terminated_by_model: false,
            dirty: true,
            logger,
            guid,
            step_size: info.step_size,
            variable_step: info.can_handle_variable_step,
            enum_types: info.enum_types.clone(),
            strings: Vec::new(),
            plain_reals: KeptList::default(),
            real_inputs: KeptInputs::default(),
        }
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

    /// The variable `vr` if it is of type `ty`; otherwise logs why not (the slow path of the
    /// per-value checks, for the message).
    fn lookup(&self, call: Call, vr: u32, ty: BaseType) -> Res<&Variable> {
        let Some(s) = self.table.get(vr) else {
            return self.err(call, format!("unknown value reference {vr}"));
        };
        let v = &self.vars[s.var as usize];
        if s.ty != ty {
            return self.err(
                call,
                format!("value reference {vr} ({}) is a {:?}, not a {ty:?}", v.name, s.ty),
            );
        }
        Ok(v)
    }

    fn refresh(&mut self, call: Call) -> Res {
        if self.dirty
            && matches!(
                self.state,
                MachineState::InitializationMode
                    | MachineState::StepComplete
                    | MachineState::StepFailed
                    | MachineState::Terminated
            )
        {
            let ctx = Context { logger: &self.logger };
            if let Err(e) = self.model.update_outputs(&ctx, self.time) {
                return self.model_err(call, e);
            }
            self.dirty = false;
        }
        Ok(())
    }

    /// Shared by all fmi2Get*: checks every vr first, then computes the outputs if needed,
    /// then reads every value.
    fn get<T>(
        &mut self,
        call: Call,
        ty: BaseType,
        vrs: &[u32],
        out: &mut [T],
        read: impl Fn(&M, u32) -> Result<T, FmuError>,
        time: impl Fn(f64) -> T,
    ) -> Res {
        if !vrs.iter().all(|&vr| self.table.get(vr).is_some_and(|s| s.ty == ty)) {
            // Some vr is unknown or of another type: `lookup` says which (the first).
            for &vr in vrs {
                self.lookup(call, vr, ty)?;
            }
        }
        self.refresh(call)?;
        for (o, &vr) in out.iter_mut().zip(vrs) {
            // Every vr was checked above.
            *o = if self.table.get(vr).is_some_and(|s| s.independent) {
                time(self.time)
            } else {
                match read(&self.model, vr) {
                    Ok(x) => x,
                    Err(e) => return self.model_err(call, e),
                }
            };
        }
        Ok(())
    }

    /// fmi2GetReal. Fast path, for a call of known Reals other than the independent variable
    /// (every call of a co-simulation master): the kept list again (one comparison; read run
    /// by run, [`KeptList::read`]), or per value one slot load and compare; then the values,
    /// copied run by run where the model stores consecutive value references contiguously
    /// ([`FmuModel::real_run`]), else one [`FmuModel::get_real`] each. Any other call takes
    /// `get`, which checks and reads the same way per value, with the messages. All end with
    /// the finiteness check of every value.
    pub fn get_real(&mut self, vrs: &[u32], out: &mut [f64]) -> Res {
        let call = Call::GetReal;
        if vrs.len() >= KEPT_LIST_MIN && out.len() == vrs.len() && self.plain_reals.is(vrs) {
            self.refresh(call)?;
            if let Err(e) = self.plain_reals.read(&self.model, out) {
                return self.model_err(call, e);
            }
        } else {
            let plain = if vrs.len() >= KEPT_LIST_MIN {
                self.all_plain_reals(vrs)
            } else {
                vrs.iter().all(|&vr| self.table.is_plain(vr, BaseType::Real))
            };
            if plain {
                self.refresh(call)?;
                if let Err(e) = read_reals(&self.model, vrs, out) {
                    return self.model_err(call, e);
                }
            } else {
                self.get(call, BaseType::Real, vrs, out, |m, vr| m.get_real(vr), |t| t)?;
            }
        }
        if !all_finite_fast(out) {
            let k = out.iter().position(|x| !x.is_finite()).unwrap_or(0);
            return self.err(call, format!("value reference {} is not finite ({})", vrs[k], out[k]));
        }
        Ok(())
    }
    /// Whether every vr of a long list is a plain Real; if so the list is kept in
    /// `plain_reals` (its allocations reused: none once the master's longest list was seen).
    #[inline(never)]
    fn all_plain_reals(&mut self, vrs: &[u32]) -> bool {
        let plain = vrs.iter().all(|&vr| self.table.is_plain(vr, BaseType::Real));
        if plain {
            self.plain_reals.keep(vrs, M::real_block_offset);
        }
        plain
    }
    pub fn get_integer(&mut self, vrs: &[u32], out: &mut [i32]) -> Res {
        self.get(
            Call::GetInteger,
            BaseType::Integer,
            vrs,
            out,
            |m, vr| m.get_integer(vr),
            |_| 0,
        )
    }
    pub fn get_boolean(&mut self, vrs: &[u32], out: &mut [bool]) -> Res {
        self.get(
            Call::GetBoolean,
            BaseType::Boolean,
            vrs,
            out,
            |m, vr| m.get_boolean(vr),
            |_| false,
        )
    }
    pub fn get_string(&mut self, vrs: &[u32], out: &mut [String]) -> Res {
        self.get(
            Call::GetString,
            BaseType::String,
            vrs,
            out,
            |m, vr| m.get_string(vr),
            |_| String::new(),
        )
    }

    /// Shared by all fmi2Set*: checks every (vr, value) first, then writes all or nothing.
    ///
    /// The checks per value are those of `check_set`; the fast path asks the same questions of
    /// the slot (type, settable in this state: [`Slot::settable_in`] is `Variable::settable_in`
    /// tabulated per state) and of `ok` (the value check of `check`, without its message). On
    /// the first "no" it runs `check_set`, which decides and writes the message; so the fast
    /// path can only let through what `check_set` lets through.
    #[inline]
    fn set<T: Copy>(
        &mut self,
        call: Call,
        ty: BaseType,
        vrs: &[u32],
        vals: &[T],
        ok: impl Fn(&Self, &Slot, T) -> bool,
        check: impl Fn(&Self, &Variable, T) -> Result<(), String>,
        write: impl Fn(&mut M, u32, T) -> Result<(), FmuError>,
    ) -> Res {
        let mut only_inputs = true;
        for (&vr, &x) in vrs.iter().zip(vals) {
            match self.table.get(vr) {
                Some(s) if s.ty == ty && s.settable_in(self.state) && ok(self, s, x) => only_inputs &= s.input,
                _ => {
                    only_inputs = self.check_set(call, ty, vrs, vals, &check)?;
                    break;
                }
            }
        }
        // Inputs are written without a rollback copy (their writes cannot fail, see
        // FmuModel::set_real); parameters with one, so that a failed write changes nothing.
        if !only_inputs {
            self.backup.clone_from(&self.model);
        }
        for (&vr, &x) in vrs.iter().zip(vals) {
            if let Err(e) = write(&mut self.model, vr, x) {
                if !only_inputs {
                    self.model.clone_from(&self.backup);
                }
                return self.model_err(call, e);
            }
        }
        if !vrs.is_empty() {
            self.dirty = true;
        }
        Ok(())
    }

    /// The checks of fmi2Set* from the variables, with their messages: the first value that
    /// may not be written is logged and the call fails. `Ok(true)` if every vr is an input.
    #[inline(never)]
    fn check_set<T: Copy>(
        &self,
        call: Call,
        ty: BaseType,
        vrs: &[u32],
        vals: &[T],
        check: &impl Fn(&Self, &Variable, T) -> Result<(), String>,
    ) -> Res<bool> {
        let mut only_inputs = true;
        for (&vr, &x) in vrs.iter().zip(vals) {
            let v = self.lookup(call, vr, ty)?;
            only_inputs &= v.causality == Causality::Input;
            if !v.settable_in(self.state) {
                return self.err(
                    call,
                    format!(
                        "{} (vr {vr}, causality {}, variability {}) cannot be set in state {}",
                        v.name,
                        v.causality.as_str(),
                        v.variability.as_str(),
                        self.state.name()
                    ),
                );
            }
            if let Err(m) = check(self, v, x) {
                return self.err(call, format!("{} (vr {vr}): {m}", v.name));
            }
        }
        Ok(only_inputs)
    }

    /// fmi2SetReal: a list of at least [`KEPT_LIST_MIN`] values through `real_inputs`
    /// ([`Instance::set_real_list`]), a shorter one checked per value.
    #[inline]
    pub fn set_real(&mut self, vrs: &[u32], vals: &[f64]) -> Res {
        if vrs.len() >= KEPT_LIST_MIN {
            return self.set_real_list(vrs, vals);
        }
        self.set_real_checked(vrs, vals)
    }

    /// The per-value checks of fmi2SetReal (`set`), with the messages of a rejected value.
    #[inline(always)]
    fn set_real_checked(&mut self, vrs: &[u32], vals: &[f64]) -> Res {
        let check = |_: &Self, v: &Variable, x: f64| {
            if !x.is_finite() {
                return Err(format!("value {x} is not finite"));
            }
            if let Kind::Real { min, max, .. } = v.kind {
                if min.is_some_and(|m| x < m) || max.is_some_and(|m| x > m) {
                    return Err(format!(
                        "value {x} outside [{}, {}]",
                        min.unwrap_or(f64::NEG_INFINITY),
                        max.unwrap_or(f64::INFINITY)
                    ));
                }
            }
            Ok(())
        };
        let ok = |_: &Self, s: &Slot, x: f64| s.real_ok(x);
        self.set(Call::SetReal, BaseType::Real, vrs, vals, ok, check, |m, vr, x| {
            m.set_real(vr, x)
        })
    }

    /// fmi2SetReal of a long list: the kept list of inputs again in the same state is checked
    /// only for finiteness and bounds per value, then written run by run ([`KeptList::write`]);
    /// anything else (or a value that fails) takes the per-value checks
    /// ([`Instance::set_real_list_checked`]).
    #[inline(never)]
    fn set_real_list(&mut self, vrs: &[u32], vals: &[f64]) -> Res {
        let k = &self.real_inputs;
        if k.state == Some(self.state) && vals.len() == vrs.len() && k.list.is(vrs) {
            // Branch-free over all values: within [lo, hi] clamped to the finite range is
            // finite and within [min, max] (see `KeptInputs::lo`); without any bound that is
            // "finite", tested as such. A value out of range takes `set`, which says which.
            let ok = if k.unbounded {
                all_finite_fast(vals)
            } else {
                vals.iter()
                    .zip(k.lo.iter().zip(&k.hi))
                    .fold(true, |ok, (&x, (&lo, &hi))| ok & (x >= lo) & (x <= hi))
            };
            if ok {
                // Inputs: written without a rollback copy, as by `set`.
                if let Err(e) = self.real_inputs.list.write(&mut self.model, vals) {
                    return self.model_err(Call::SetReal, e);
                }
                self.dirty |= !vrs.is_empty();
                return Ok(());
            }
        }
        self.set_real_list_checked(vrs, vals)
    }

    /// The per-value checks of a long list, out of line (the messages and the rollback copy
    /// stay out of the fast path's frame); a list of inputs that passes them is kept.
    #[inline(never)]
    fn set_real_list_checked(&mut self, vrs: &[u32], vals: &[f64]) -> Res {
        self.set_real_checked(vrs, vals)?;
        self.remember_real_inputs(vrs);
        Ok(())
    }

    /// After a successful fmi2SetReal of a long list: keep `vrs` in `real_inputs` if every one
    /// is a Real input settable in the current state (allocations reused).
    #[inline(never)]
    fn remember_real_inputs(&mut self, vrs: &[u32]) {
        let state = self.state;
        let inputs = vrs.iter().all(|&vr| {
            self.table
                .get(vr)
                .is_some_and(|s| s.input && s.ty == BaseType::Real && s.settable_in(state))
        });
        let k = &mut self.real_inputs;
        k.state = None;
        if inputs {
            k.list.keep(vrs, M::real_input_block_offset);
            k.lo.clear();
            k.hi.clear();
            for s in vrs.iter().filter_map(|&vr| self.table.get(vr)) {
                let (lo, hi) = KeptInputs::finite_bounds(s.lo, s.hi);
                k.lo.push(lo);
                k.hi.push(hi);
            }
            k.unbounded = k.lo.iter().all(|&lo| lo == -f64::MAX) && k.hi.iter().all(|&hi| hi == f64::MAX);
            k.state = Some(state);
        }
    }

    pub fn set_integer(&mut self, vrs: &[u32], vals: &[i32]) -> Res {
        let check = |i: &Self, v: &Variable, x: i32| match &v.kind {
            Kind::Integer { min, max, .. } => {
                if min.is_some_and(|m| x < m) || max.is_some_and(|m| x > m) {
                    Err(format!(
                        "value {x} outside [{}, {}]",
                        min.unwrap_or(i32::MIN),
                        max.unwrap_or(i32::MAX)
                    ))
                } else {
                    Ok(())
                }
            }
            Kind::Enumeration { declared_type, .. } => {
                let t = i.enum_types.iter().find(|t| t.name == *declared_type);
                if t.is_some_and(|t| t.items.iter().any(|it| it.1 == x)) {
                    Ok(())
                } else {
                    Err(format!("{x} is not an item of enumeration {declared_type}"))
                }
            }
            _ => Ok(()),
        };
        // Integers are not on any per-step path: the value check is `check` itself.
        let ok = |i: &Self, s: &Slot, x: i32| check(i, &i.vars[s.var as usize], x).is_ok();
        self.set(Call::SetInteger, BaseType::Integer, vrs, vals, ok, check, |m, vr, x| {
            m.set_integer(vr, x)
        })
    }

    pub fn set_boolean(&mut self, vrs: &[u32], vals: &[bool]) -> Res {
        self.set(
            Call::SetBoolean,
            BaseType::Boolean,
            vrs,
            vals,
            |_, _, _| true,
            |_, _, _| Ok(()),
            |m, vr, x| m.set_boolean(vr, x),
        )
    }

    pub fn set_string(&mut self, vrs: &[u32], vals: &[&str]) -> Res {
        self.set(
            Call::SetString,
            BaseType::String,
            vrs,
            vals,
            |_, _, _| true,
            |_, _, _| Ok(()),
            |m, vr, x| m.set_string(vr, x),
        )
    }

    pub fn setup_experiment(&mut self, tolerance: Option<f64>, start: f64, stop: Option<f64>) -> Res {
        let call = Call::SetupExperiment;
        if !start.is_finite() {
            return self.err(call, format!("startTime {start} is not finite"));
        }
        if let Some(t) = tolerance {
            if !(t.is_finite() && t > 0.0) {
                return self.err(call, format!("tolerance {t} must be finite and > 0"));
            }
        }
        if let Some(s) = stop {
            if !s.is_finite() || s < start {
                return self.err(call, format!("stopTime {s} must be finite and >= startTime {start}"));
            }
        }
        self.start_time = start;
        self.time = start;
        self.stop_time = stop;
        Ok(())
    }

    pub fn enter_initialization(&mut self) -> Res {
        let ctx = Context { logger: &self.logger };
        if let Err(e) = self.model.enter_initialization(&ctx, self.start_time) {
            return self.model_err(Call::EnterInitializationMode, e);
        }
        self.state = MachineState::InitializationMode;
        self.dirty = true;
        self.logger.log(Category::Events, "entered initialization mode");
        Ok(())
    }

    pub fn exit_initialization(&mut self) -> Res {
        let call = Call::ExitInitializationMode;
        let ctx = Context { logger: &self.logger };
        let r = self
            .model
            .exit_initialization(&ctx, self.time)
            .and_then(|_| self.model.update_outputs(&ctx, self.time));
        if let Err(e) = r {
            return self.model_err(call, e);
        }
        self.dirty = false;
        self.state = MachineState::StepComplete;
        self.logger.log_args(
            Category::Events,
            format_args!("initialization done at t = {} s", self.time),
        );
        Ok(())
    }

    pub fn terminate(&mut self) -> Res {
        let ctx = Context { logger: &self.logger };
        if let Err(e) = self.model.terminate(&ctx) {
            return self.model_err(Call::Terminate, e);
        }
        self.state = MachineState::Terminated;
        self.logger
            .log_args(Category::Events, format_args!("terminated at t = {} s", self.time));
        Ok(())
    }

    pub fn reset(&mut self) {
        let logger = std::mem::replace(&mut self.logger, Logger::new(None, std::ptr::null_mut(), "", false));
        let guid = std::mem::take(&mut self.guid);
        *self = Instance::new(logger, guid);
        self.logger.log(Category::Events, "reset");
    }

    /// fmi2DoStep; Ok(status) is fmi2OK, fmi2Warning or fmi2Discard.
    pub fn do_step(&mut self, t: f64, h: f64) -> Res<fmi2Status> {
        let call = Call::DoStep;
        // h finite and > 0, as two comparisons (NaN fails both, +inf the second).
        if !(h > 0.0 && h <= f64::MAX) {
            return self.err(call, format!("communicationStepSize {h} must be finite and > 0"));
        }
        if !t.is_finite() || (t - self.time).abs() > tol(self.time) {
            return self.err(
                call,
                format!(
                    "currentCommunicationPoint {t} does not match the instance time {}",
                    self.time
                ),
            );
        }
        if let Some(stop) = self.stop_time {
            if t + h > stop + tol(stop) {
                return self.err(call, format!("step to {} goes past the stop time {stop}", t + h));
            }
        }
        if !self.variable_step && (h - self.step_size).abs() > tol(self.step_size) {
            return self.err(
                call,
                format!(
                    "communicationStepSize {h} differs from the fixed step {}",
                    self.step_size
                ),
            );
        }
        // The outputs are not computed here, neither before the step (the step recomputes
        // them) nor after it: a master sets new inputs before it reads most outputs, so they are
        // computed once, by the fmi2Get* that needs them (`refresh`), from the final inputs.
        if !M::ATOMIC_STEP {
            self.backup.clone_from(&self.model);
        }
        let ctx = Context { logger: &self.logger };
        let r = self.model.do_step(&ctx, self.time, h);
        match r {
            Err(e) => {
                if !M::ATOMIC_STEP {
                    self.model.clone_from(&self.backup);
                }
                self.model_err(call, FmuError(format!("{} (state at t = {} s kept)", e.0, self.time)))
            }
            Ok(outcome) => {
                self.dirty = true;
                Ok(match outcome {
                    StepOutcome::Ok => {
                        self.time = t + h;
                        fmi2OK
                    }
                    StepOutcome::Warning => {
                        self.time = t + h;
                        fmi2Warning
                    }
                    StepOutcome::EndedAt(t_end) => {
                        self.time = if t_end.is_finite() {
                            t_end.clamp(self.time, t + h)
                        } else {
                            self.time
                        };
                        self.terminated_by_model = true;
                        self.state = MachineState::StepFailed;
                        self.logger.log_args(
                            Category::StatusDiscard,
                            format_args!("fmi2DoStep: the model ended the simulation at t = {} s", self.time),
                        );
                        fmi2Discard
                    }
                })
            }
        }
    }

    pub fn last_successful_time(&self) -> f64 {
        self.time
    }
    pub fn terminated_by_model(&self) -> bool {
        self.terminated_by_model
    }

    pub fn snapshot(&self) -> Snapshot<M> {
        Snapshot {
            magic: SNAPSHOT_MAGIC,
            model: self.model.clone(),
            state: self.state,
            time: self.time,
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
        s.start_time = self.start_time;
        s.stop_time = self.stop_time;
        s.terminated_by_model = self.terminated_by_model;
        s.dirty = self.dirty;
    }

    pub fn restore(&mut self, s: &Snapshot<M>) {
        self.model.clone_from(&s.model);
        self.state = s.state;
        self.time = s.time;
        self.start_time = s.start_time;
        self.stop_time = s.stop_time;
        self.terminated_by_model = s.terminated_by_model;
        self.dirty = s.dirty;
    }

    /// The serialized form: magic, format version, GUID, machine state and time, model bytes.
    pub fn serialize(&self, s: &Snapshot<M>) -> Vec<u8> {
        let mut w = ByteWriter::default();
        w.buf.extend_from_slice(SERIAL_MAGIC);
        w.u32(SERIAL_VERSION);
        w.str(&self.guid);
        w.u8(s.state.to_u8());
        w.f64(s.time);
        w.f64(s.start_time);
        w.bool(s.stop_time.is_some());
        w.f64(s.stop_time.unwrap_or(0.0));
        w.bool(s.terminated_by_model);
        w.bool(s.dirty);
        let mut m = ByteWriter::default();
        s.model.serialize(&mut m);
        w.bytes(&m.buf);
        w.buf
    }

    pub fn deserialize(&self, bytes: &[u8]) -> Result<Snapshot<M>, FmuError> {
        let mut r = ByteReader::new(bytes);
        let magic = bytes
            .get(..8)
            .ok_or_else(|| FmuError::new("serialized FMU state is truncated"))?;
        if magic != SERIAL_MAGIC {
            return Err(FmuError::new("not a serialized FMU state of this FMU (bad magic)"));
        }
        r.u64()?;
        let version = r.u32()?;
        if version != SERIAL_VERSION {
            return Err(FmuError::new(format!(
                "serialized FMU state format {version}, expected {SERIAL_VERSION}"
            )));
        }
        let guid = r.string()?;
        if guid != self.guid {
            return Err(FmuError::new(format!(
                "serialized FMU state is of GUID {guid}, this FMU is {}",
                self.guid
            )));
        }
        let st = r.u8()?;
        let state = MachineState::from_u8(st).ok_or_else(|| FmuError::new(format!("invalid machine state {st}")))?;
        let time = r.f64()?;
        let start_time = r.f64()?;
        let has_stop = r.bool()?;
        let stop = r.f64()?;
        let terminated_by_model = r.bool()?;
        let dirty = r.bool()?;
        if !time.is_finite() || !start_time.is_finite() || !stop.is_finite() {
            return Err(FmuError::new("serialized FMU state holds a non-finite time"));
        }
        let model_bytes = r.bytes()?;
        if !r.is_empty() {
            return Err(FmuError::new("serialized FMU state has trailing bytes"));
        }
        let mut model = M::new();
        let mut mr = ByteReader::new(model_bytes);
        model.deserialize(&mut mr)?;
        if !mr.is_empty() {
            return Err(FmuError::new("serialized model state has trailing bytes"));
        }
        Ok(Snapshot {
            magic: SNAPSHOT_MAGIC,
            model,
            state,
            time,
            start_time,
            stop_time: has_stop.then_some(stop),
            terminated_by_model,
            dirty,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::ModelInfo;

    const NU: usize = KEPT_LIST_MIN;
    const Y: u32 = NU as u32 + 1;
    const K: u32 = NU as u32 + 2;

    /// `NU` Real inputs `u[i]` (vr 1..=NU, in [-1, 1] but the last), `y = k sum(u)` an output (vr Y),
    /// `k` a tunable parameter (vr K). With `RUNS` the inputs are also handed out as runs
    /// ([`FmuModel::real_run`], [`FmuModel::real_input_run_mut`]); with `BLOCK` as one flat
    /// block ([`FmuModel::real_block`], [`FmuModel::real_input_block_mut`]); `sets` and
    /// `gets` count the `set_real` and `get_real` calls.
    #[derive(Clone, Default)]
    struct Sum<const RUNS: bool = true, const BLOCK: bool = false> {
        u: [f64; NU],
        k: f64,
        sets: std::cell::Cell<usize>,
        gets: std::cell::Cell<usize>,
    }

    impl<const RUNS: bool, const BLOCK: bool> FmuModel for Sum<RUNS, BLOCK> {
        fn info() -> ModelInfo {
            ModelInfo {
                model_identifier: "sum",
                model_name: "sum",
                description: "",
                author: "",
                version: "1",
                start_time: 0.0,
                stop_time: 1.0,
                tolerance: 1e-6,
                step_size: 1e-3,
                can_handle_variable_step: true,
                enum_types: vec![],
            }
        }
        fn variables() -> Vec<Variable> {
            let mut v = vec![Variable::time(0)];
            for i in 1..=NU as u32 {
                let u = Variable::real(i, &format!("u{i}"), "").input(0.0);
                // The last input without bounds (only finite).
                v.push(if i < NU as u32 { u.min(-1.0).max(1.0) } else { u });
            }
            let u: Vec<u32> = (1..=NU as u32).collect();
            v.push(Variable::real(Y, "y", "").output().depends_on(&u));
            v.push(Variable::real(K, "k", "").tunable(1.0));
            v
        }
        fn new() -> Self {
            Sum {
                u: [0.0; NU],
                k: 1.0,
                sets: Default::default(),
                gets: Default::default(),
            }
        }
        fn get_real(&self, vr: u32) -> Result<f64, FmuError> {
            self.gets.set(self.gets.get() + 1);
            match vr {
                Y => Ok(self.k * self.u.iter().sum::<f64>()),
                K => Ok(self.k),
                v if (1..=NU as u32).contains(&v) => Ok(self.u[v as usize - 1]),
                _ => Err(FmuError::new("no such vr")),
            }
        }
        fn real_run(&self, vr: u32) -> Option<&[f64]> {
            (RUNS && (1..=NU as u32).contains(&vr)).then(|| &self.u[vr as usize - 1..])
        }
        fn set_real(&mut self, vr: u32, x: f64) -> Result<(), FmuError> {
            self.sets.set(self.sets.get() + 1);
            match vr {
                K => self.k = x,
                v if (1..=NU as u32).contains(&v) => self.u[v as usize - 1] = x,
                _ => return Err(FmuError::new("not settable")),
            }
            Ok(())
        }
        fn real_input_run_mut(&mut self, vr: u32) -> Option<&mut [f64]> {
            (RUNS && (1..=NU as u32).contains(&vr)).then(|| &mut self.u[vr as usize - 1..])
        }
        fn real_block(&self) -> &[f64] {
            if BLOCK {
                &self.u
            } else {
                &[]
            }
        }
        fn real_block_offset(vr: u32) -> Option<(usize, usize)> {
            (BLOCK && (1..=NU as u32).contains(&vr)).then(|| (vr as usize - 1, NU + 1 - vr as usize))
        }
        fn real_input_block_mut(&mut self) -> &mut [f64] {
            if BLOCK {
                &mut self.u
            } else {
                &mut []
            }
        }
        fn real_input_block_offset(vr: u32) -> Option<(usize, usize)> {
            Self::real_block_offset(vr)
        }
        fn do_step(&mut self, _: &Context, _: f64, _: f64) -> Result<StepOutcome, FmuError> {
            Ok(StepOutcome::Ok)
        }
        fn serialize(&self, w: &mut ByteWriter) {
            w.f64s(&self.u);
            w.f64(self.k);
        }
        fn deserialize(&mut self, _: &mut ByteReader) -> Result<(), FmuError> {
            Ok(())
        }
    }

    fn instance() -> Instance<Sum> {
        Instance::<Sum>::new(Logger::new(None, std::ptr::null_mut(), "t", false), String::new())
    }

    fn ready() -> Instance<Sum> {
        let mut i = instance();
        i.enter_initialization().unwrap();
        i.exit_initialization().unwrap();
        i
    }

    /// An initialised instance whose errors go to `log`.
    fn ready_logged<const RUNS: bool>(log: &crate::testing::Log) -> Instance<Sum<RUNS>> {
        ready_with(log)
    }

    /// An initialised instance of any model whose errors go to `log`.
    fn ready_with<M: FmuModel>(log: &crate::testing::Log) -> Instance<M> {
        let env = log as *const crate::testing::Log as *mut std::ffi::c_void;
        let logger = Logger::new(crate::testing::logger(), env, "t", false);
        let mut i = Instance::<M>::new(logger, String::new());
        i.enter_initialization().unwrap();
        i.exit_initialization().unwrap();
        i
    }

    fn y<const RUNS: bool>(i: &mut Instance<Sum<RUNS>>) -> f64 {
        let mut y = [f64::NAN];
        i.get_real(&[Y], &mut y).unwrap();
        y[0]
    }

    /// All inputs, in the order u[NU], u[1], u[2], ..., u[NU - 1].
    /// `n` new values in (-1, 1) for a set call, `x` the running counter that keeps them fresh.
    fn fresh_values(n: usize, x: &mut f64) -> Vec<f64> {
        (0..n)
            .map(|_| {
                *x += 1.0;
                0.99 * f64::sin(*x)
            })
            .collect()
    }

    fn rotated() -> Vec<u32> {
        let mut v: Vec<u32> = (1..=NU as u32).collect();
        v.rotate_right(1);
        v
    }

    /// A list of inputs set again and again (kept by `real_inputs`) is checked every time:
    /// a non-finite or out-of-range value is rejected and nothing of the call is written,
    /// also after the list was accepted before; other lists and states take the full checks.
    #[test]
    fn repeated_input_sets_are_checked_every_time() {
        assert_eq!(Sum::<true>::variables().len(), NU + 3);
        let mut i = ready();
        let list = rotated();
        let vals = |x: f64| -> Vec<f64> { (0..NU).map(|j| if j == 0 { x } else { 0.125 }).collect() };
        for k in 0..5 {
            let x = 0.1 * k as f64;
            i.set_real(&list, &vals(x)).unwrap();
            assert_eq!(i.model.u[NU - 1], x);
            assert_eq!(y(&mut i), x + 0.125 * (NU - 1) as f64);
        }
        assert_eq!(i.real_inputs.list.vrs(), list);
        let before = i.model.u;
        for bad in [f64::NAN, f64::INFINITY, 1.5, -1.0000001] {
            let mut v = vals(0.25);
            v[NU / 2] = bad;
            assert!(i.set_real(&list, &v).is_err(), "{bad} accepted");
            assert_eq!(i.model.u, before, "{bad} changed something");
        }
        // Bounds are inclusive, on the fast path as on the full one.
        i.set_real(&list, &vals(-1.0)).unwrap();
        assert_eq!(i.model.u[NU - 1], -1.0);
        // Other lists take the full checks (an output cannot be set, a tunable parameter
        // can); the kept list is then the last accepted list of inputs.
        let mut with_output = list.clone();
        with_output[3] = Y;
        assert!(i.set_real(&with_output, &vals(0.0)).is_err());
        let mut with_parameter = list.clone();
        with_parameter[3] = K;
        i.set_real(&with_parameter, &vals(0.5)).unwrap();
        assert_eq!(i.real_inputs.state, None, "a list with a parameter is not kept");
        i.set_real(&list, &vals(0.5)).unwrap();
        assert_eq!(i.real_inputs.state, Some(MachineState::StepComplete));
        // The state is part of the key: a list kept in initialization mode is checked again
        // after it.
        let mut i = instance();
        i.enter_initialization().unwrap();
        i.set_real(&list, &vals(0.5)).unwrap();
        assert_eq!(i.real_inputs.state, Some(MachineState::InitializationMode));
        i.exit_initialization().unwrap();
        i.set_real(&list, &vals(0.25)).unwrap();
        assert_eq!(i.real_inputs.state, Some(MachineState::StepComplete));
        assert_eq!(y(&mut i), 0.25 + 0.125 * (NU - 1) as f64);
        // Short lists are not kept.
        i.set_real(&[1, 2], &[0.0, 0.0]).unwrap();
        assert_eq!(i.real_inputs.list.vrs(), list);
        // A list of inputs without bounds (u[NU], NU times) is checked for finiteness only,
        // every time: the largest values pass, a non-finite one anywhere changes nothing.
        let free = vec![NU as u32; NU];
        for _ in 0..2 {
            i.set_real(&free, &[0.5; NU]).unwrap();
        }
        assert!(i.real_inputs.unbounded && i.real_inputs.list.vrs() == free);
        for (at, big) in [(0, f64::MAX), (NU - 1, -f64::MAX)] {
            let mut v = vec![f64::MAX; NU];
            v[at] = big;
            i.set_real(&free, &v).unwrap();
            assert_eq!(i.model.u[NU - 1], v[NU - 1]);
        }
        let before = i.model.u;
        for at in [0, NU / 2, NU - 1] {
            for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
                let mut v = vec![0.25; NU];
                v[at] = bad;
                assert!(i.set_real(&free, &v).is_err(), "{bad} at {at} accepted");
                assert_eq!(
                    i.model.u.map(f64::to_bits),
                    before.map(f64::to_bits),
                    "{bad} at {at} wrote"
                );
            }
        }
        assert!(i.real_inputs.unbounded);
        i.set_real(&list, &vals(0.5)).unwrap();
        i.set_real(&list, &vals(0.5)).unwrap();
        assert!(!i.real_inputs.unbounded, "bounded inputs are kept with their bounds");
    }

    /// The fast path of fmi2GetReal (a list known to be plain Reals) answers as the full one,
    /// and a list with an unknown vr is still an error after a valid list was kept.
    #[test]
    fn kept_get_list_is_exact() {
        let mut i = ready();
        let vals: Vec<f64> = (0..NU).map(|j| 0.125 * j as f64).collect();
        let inputs: Vec<u32> = (1..=NU as u32).collect();
        i.set_real(&inputs, &vals).unwrap();
        let mut list = rotated();
        list.push(Y);
        let mut want = vals.clone();
        want.rotate_right(1);
        want.push(vals.iter().sum());
        let mut out = vec![0.0; list.len()];
        for _ in 0..3 {
            i.get_real(&list, &mut out).unwrap();
            assert_eq!(out, want);
        }
        assert_eq!(i.plain_reals.vrs(), list);
        let mut bad = list.clone();
        bad[2] = 99;
        assert!(i.get_real(&bad, &mut out).is_err());
        let mut with_time = list.clone();
        with_time[0] = 0;
        i.get_real(&with_time, &mut out).unwrap();
        assert_eq!(out[0], 0.0);
        assert_eq!(out[1..], want[1..]);
        assert_eq!(i.plain_reals.vrs(), list, "a list with the time is not kept");
    }

    /// The kept lists go through the model's runs (no `set_real` per value once kept), and
    /// every call gives bit for bit what the model without runs (one `set_real` / `get_real`
    /// per value) gives: lists whose runs are longer or shorter than the model's, with
    /// repeated value references (the last value wins, as per value), outputs and parameters.
    #[test]
    fn block_path_equals_per_value() {
        let log = crate::testing::Log::default();
        let (mut a, mut b) = (ready_logged::<true>(&log), ready_logged::<false>(&log));
        let mut lists: Vec<Vec<u32>> = vec![(1..=NU as u32).collect(), rotated()];
        lists.push([3, 4, 5, 6, 7, 8, 1, 2, 3].to_vec()); // u3 twice: the second value wins
        lists.push([8, 7, 6, 5, 4, 3, 2, 1].to_vec()); // runs of one
        let mut x = 0.0;
        for round in 0..8 {
            // Each list twice in a row (new values): the second call is the kept one.
            let list = &lists[round / 2 % lists.len()];
            for _ in 0..2 {
                let vals = fresh_values(list.len(), &mut x);
                let (kept, before) = (a.real_inputs.list.vrs() == list.as_slice(), a.model.sets.get());
                a.set_real(list, &vals).unwrap();
                b.set_real(list, &vals).unwrap();
                assert_eq!(
                    a.model.u.map(f64::to_bits),
                    b.model.u.map(f64::to_bits),
                    "{list:?} {vals:?}"
                );
                if kept {
                    assert_eq!(a.model.sets.get(), before, "kept {list:?}: written through the runs");
                }
                let mut gets = list.clone();
                gets.extend([Y, K]);
                for _ in 0..2 {
                    let (mut ya, mut yb) = (vec![0.0; gets.len()], vec![1.0; gets.len()]);
                    a.get_real(&gets, &mut ya).unwrap();
                    b.get_real(&gets, &mut yb).unwrap();
                    let bits = |y: &[f64]| y.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
                    assert_eq!(bits(&ya), bits(&yb), "{gets:?}");
                    assert_eq!(a.plain_reals.vrs(), gets.as_slice());
                }
            }
            assert_eq!(a.real_inputs.list.vrs(), list.as_slice());
        }
        // The same list twice in a row: the second call is the kept one and writes through
        // the runs only (one run of NU values: no set_real at all).
        let list: Vec<u32> = (1..=NU as u32).collect();
        let vals: Vec<f64> = (0..NU).map(|j| 0.1 * j as f64 - 0.3).collect();
        a.set_real(&list, &vals).unwrap();
        let before = a.model.sets.get();
        a.set_real(&list, &vals).unwrap();
        assert_eq!(a.model.sets.get(), before, "the kept list is written through the run");
        b.set_real(&list, &vals).unwrap();
        assert_eq!(a.model.u, b.model.u);
        // A parameter in the list: per value, with the rollback copy, in both.
        let mut with_k = list.clone();
        with_k[4] = K;
        a.set_real(&with_k, &vals).unwrap();
        b.set_real(&with_k, &vals).unwrap();
        assert_eq!((a.model.u, a.model.k), (b.model.u, b.model.k));
        assert!(log.lock().unwrap().is_empty());
    }

    /// A bad value in a kept block (non-finite, out of bounds, at the first, a middle and the
    /// last position) is rejected with the message the per-value path gives, and nothing of
    /// the call is written; the next good call is accepted again.
    #[test]
    fn bad_value_in_a_block_is_rejected_and_nothing_written() {
        let (log_a, log_b) = (crate::testing::Log::default(), crate::testing::Log::default());
        let mut a = ready_logged::<true>(&log_a);
        let mut b = ready_logged::<false>(&log_b);
        let list = rotated();
        let good: Vec<f64> = (0..NU).map(|j| 0.05 * j as f64).collect();
        a.set_real(&list, &good).unwrap();
        a.set_real(&list, &good).unwrap();
        assert!(a.real_inputs.state.is_some(), "the list is kept");
        b.set_real(&list, &good).unwrap();
        let kept = a.model.u;
        // list[0] is u[NU], the input without bounds: only non-finite values are bad there.
        for at in [0, NU / 2, NU - 1] {
            let out_of_range: &[f64] = if at == 0 {
                &[]
            } else {
                &[1.0000000000000002, -1.5, f64::MAX]
            };
            for &bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY].iter().chain(out_of_range) {
                let mut v = good.clone();
                v[at] = bad;
                assert!(a.set_real(&list, &v).is_err(), "{bad} at {at} accepted");
                let bits = |u: [f64; NU]| u.map(f64::to_bits);
                assert_eq!(bits(a.model.u), bits(kept), "{bad} at {at} wrote something");
                // A fresh instance without runs, same list: the message of the per-value path.
                let mut fresh = ready_logged::<false>(&log_b);
                assert!(fresh.set_real(&list, &v).is_err());
                let (la, lb) = (log_a.lock().unwrap().pop(), log_b.lock().unwrap().pop());
                assert_eq!(la, lb, "{bad} at {at}");
                let (status, cat, msg) = la.unwrap();
                assert_eq!((status, cat.as_str()), (fmi2Error, "logStatusError"));
                let head = format!("fmi2SetReal: u{} (vr {}): value ", list[at], list[at]);
                assert!(msg.starts_with(&head), "{msg}");
                // The instance of the ABI would now be in the Error state; here the instance
                // takes the next good list as before.
                a.set_real(&list, &good).unwrap();
            }
        }
        assert_eq!(a.model.u, b.model.u);
        // The largest finite values pass where there are no bounds, on the kept path too.
        for big in [f64::MAX, -f64::MAX] {
            let mut v = good.clone();
            v[0] = big;
            a.set_real(&list, &v).unwrap();
            b.set_real(&list, &v).unwrap();
            assert_eq!((a.model.u[NU - 1], b.model.u[NU - 1]), (big, big));
        }
        assert!(log_a.lock().unwrap().is_empty() && log_b.lock().unwrap().is_empty());
    }

    /// The inputs' runs of the test model pass the checker of `testing`.
    #[test]
    fn test_model_input_runs_check() {
        assert_eq!(crate::testing::check_real_input_runs(&Sum::<true>::new()), NU);
        assert_eq!(crate::testing::check_real_input_runs(&Sum::<false>::new()), 0);
        assert_eq!(crate::testing::check_real_runs(&Sum::<true>::new()), NU);
    }

    /// The kept list's two comparisons accept exactly what `Slot::real_ok` accepts, for
    /// bounds absent, finite, infinite or NaN and values at and around them.
    #[test]
    fn finite_bounds_check_is_real_ok() {
        let inf = f64::INFINITY;
        let bounds = [-inf, -f64::MAX, -1.0, -0.0, 0.0, 1e-300, 2.5, f64::MAX, inf, f64::NAN];
        let xs = [
            f64::NAN,
            -inf,
            inf,
            -f64::MAX,
            f64::MAX,
            -1.0,
            -0.0,
            0.0,
            1e-300,
            2.5,
            3.0,
            -2.0,
        ];
        for &min in &bounds {
            for &max in &bounds {
                let (lo, hi) = KeptInputs::finite_bounds(min, max);
                for &x in &xs {
                    let real_ok = x.is_finite() && x >= min && x <= max;
                    assert_eq!((x >= lo) & (x <= hi), real_ok, "x {x} in [{min}, {max}]");
                }
            }
        }
    }

    /// A non-finite output is an error of fmi2GetReal with its value reference, on the kept
    /// list as on a short list and the first time; finite extremes pass.
    #[test]
    fn non_finite_outputs_are_rejected() {
        let log = crate::testing::Log::default();
        let mut i = ready_logged::<true>(&log);
        let inputs: Vec<u32> = (1..=NU as u32).collect();
        let mut list = rotated();
        list.push(Y);
        let mut out = vec![0.0; list.len()];
        // y = k (u[NU] + ...): u[NU] = MAX is finite, k = +-2 makes y overflow.
        let mut u = vec![0.0; NU];
        u[NU - 1] = f64::MAX;
        i.set_real(&inputs, &u).unwrap();
        for _ in 0..2 {
            i.get_real(&list, &mut out).unwrap();
            assert_eq!(out[NU], f64::MAX);
        }
        for (k, want) in [(2.0, f64::INFINITY), (-2.0, f64::NEG_INFINITY)] {
            i.set_real(&[K], &[k]).unwrap();
            for l in [&list[..], &list[NU..], &list[..]] {
                assert!(i.get_real(l, &mut out[..l.len()]).is_err());
                let (_, _, msg) = log.lock().unwrap().pop().unwrap();
                assert_eq!(msg, format!("fmi2GetReal: value reference {Y} is not finite ({want})"));
            }
        }
        assert_eq!(i.plain_reals.vrs(), list.as_slice());
        // A non-finite value the model hands out through a run of the kept list, in a run of
        // one and in a run of NU - 1: named as well.
        i.set_real(&[K], &[1.0]).unwrap();
        for (at, bad) in [(NU - 1, f64::NAN), (2, f64::INFINITY), (NU - 2, f64::NEG_INFINITY)] {
            i.model.u = [0.0; NU];
            i.get_real(&list, &mut out).unwrap();
            i.model.u[at] = bad;
            assert!(i.get_real(&list, &mut out).is_err(), "{bad} in u[{at}] passed");
            let (_, _, msg) = log.lock().unwrap().pop().unwrap();
            assert_eq!(
                msg,
                format!("fmi2GetReal: value reference {} is not finite ({bad})", at + 1)
            );
        }
        assert_eq!(i.plain_reals.vrs(), list.as_slice());
    }
    /// The kept lists through the model's flat block (offsets resolved when kept): bit for bit
    /// what one `set_real` / `get_real` per value gives, with no `set_real` and no `get_real`
    /// of the block's values once kept, for runs of the whole block, cut runs, repeats and
    /// values outside the block (y, k: per value); and after the instance's state was
    /// restored to an earlier snapshot and after a reset the same kept list still reads the
    /// current values (the offsets are the model type's, never the instance's).
    #[test]
    fn flat_block_path_equals_per_value() {
        let log = crate::testing::Log::default();
        let mut a: Instance<Sum<false, true>> = ready_with(&log);
        let mut b: Instance<Sum<false, false>> = ready_with(&log);
        assert_eq!(crate::testing::check_real_block(&a.model), NU);
        assert_eq!(crate::testing::check_real_input_block(&a.model), NU);
        let lists: Vec<Vec<u32>> = vec![
            (1..=NU as u32).collect(),
            rotated(),
            [3, 4, 5, 6, 7, 8, 1, 2, 3].to_vec(),
            [8, 7, 6, 5, 4, 3, 2, 1].to_vec(),
        ];
        let bits = |y: &[f64]| y.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
        let mut x = 0.0;
        for list in &lists {
            for call in 0..2 {
                let vals = fresh_values(list.len(), &mut x);
                let sets = a.model.sets.get();
                a.set_real(list, &vals).unwrap();
                b.set_real(list, &vals).unwrap();
                assert_eq!(a.model.u.map(f64::to_bits), b.model.u.map(f64::to_bits), "{list:?}");
                if call == 1 {
                    assert_eq!(a.model.sets.get(), sets, "kept {list:?}: written through the block");
                }
                let mut gets = list.clone();
                gets.extend([Y, K]);
                for get in 0..2 {
                    let (mut ya, mut yb) = (vec![0.0; gets.len()], vec![1.0; gets.len()]);
                    let before = a.model.gets.get();
                    a.get_real(&gets, &mut ya).unwrap();
                    b.get_real(&gets, &mut yb).unwrap();
                    assert_eq!(bits(&ya), bits(&yb), "{gets:?}");
                    if get == 1 {
                        assert_eq!(a.model.gets.get() - before, 2, "kept {gets:?}: only y and k per value");
                    }
                }
            }
        }
        // A snapshot, new values, the snapshot restored, a reset: the kept lists stay kept
        // and read and write the model's current values.
        let list: Vec<u32> = (1..=NU as u32).collect();
        let mut gets = list.clone();
        gets.push(Y);
        let snap = a.snapshot();
        let vals: Vec<f64> = (0..NU).map(|j| 0.1 * j as f64 - 0.35).collect();
        let mut out = vec![0.0; gets.len()];
        for _ in 0..2 {
            a.set_real(&list, &vals).unwrap();
        }
        a.get_real(&gets, &mut out).unwrap();
        assert_eq!(&out[..NU], vals.as_slice());
        a.restore(&snap);
        let want = snap.model.u;
        a.get_real(&gets, &mut out).unwrap();
        assert_eq!(bits(&out[..NU]), bits(&want), "after the restore");
        assert!(a.plain_reals.is(&gets));
        a.reset();
        a.enter_initialization().unwrap();
        a.exit_initialization().unwrap();
        a.get_real(&gets, &mut out).unwrap();
        assert_eq!(&out[..NU], &[0.0; NU], "after the reset");
        assert!(log.lock().unwrap().is_empty());
    }
}
