//! fmi2Get* and fmi2Set*: every value reference, type, state permission, value and bound
//! checked before the model is touched; a set is all or nothing.
use super::finite::all_finite_fast;
use super::{Instance, Res, KEPT_LIST_MIN};
use crate::model::{Context, FmuModel};
use crate::state::{Call, MachineState};
use crate::table::{Slot, Typ};
use crate::variable::{BaseType, Causality, Kind, Variable};

impl<M: FmuModel> Instance<M> {
    /// The variable `vr` if it is of type `ty`; otherwise logs why not (the slow path of the
    /// per-value checks, for the message).
    fn lookup(&self, call: Call, vr: u32, ty: BaseType) -> Res<&Variable> {
        let Some(s) = self.table.get(vr) else {
            return self.err(call, format!("unknown value reference {vr}"));
        };
        let v = &self.table.vars[s.var as usize];
        if s.ty != ty {
            return self.err(call, format!("value reference {vr} ({}) is a {:?}, not a {ty:?}", v.name, s.ty));
        }
        Ok(v)
    }

    /// Compute the outputs if an input, parameter or the state changed since they were.
    pub(super) fn refresh(&mut self, call: Call) -> Res {
        if self.dirty
            && matches!(
                self.state,
                MachineState::InitializationMode
                    | MachineState::StepComplete
                    | MachineState::StepFailed
                    | MachineState::Terminated
                    | MachineState::EventMode
                    | MachineState::ContinuousTimeMode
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
    fn get<T: Typ>(&mut self, call: Call, vrs: &[u32], out: &mut [T], time: impl Fn(f64) -> T) -> Res {
        if !vrs.iter().all(|&vr| self.table.get(vr).is_some_and(|s| s.ty == T::BASE)) {
            // Some vr is unknown or of another type: `lookup` says which (the first).
            for &vr in vrs {
                self.lookup(call, vr, T::BASE)?;
            }
        }
        self.refresh(call)?;
        for (o, &vr) in out.iter_mut().zip(vrs) {
            let s = *self.table.get(vr).expect("checked above");
            *o = if s.independent {
                time(self.time)
            } else {
                match self.table.read(&mut self.model, &s) {
                    Ok(x) => x,
                    Err(e) => return self.model_err(call, e),
                }
            };
        }
        Ok(())
    }

    /// fmi2GetReal. Fast path, for a list of Reals other than the independent variable
    /// (every call of a co-simulation master): the kept list again (one comparison; read run
    /// by run), or a new list of them (kept if long). Any other call takes `get`, which
    /// checks and reads per value, with the messages. All end with the finiteness check of
    /// every value: a non-finite Real is never returned.
    pub fn get_real(&mut self, vrs: &[u32], out: &mut [f64]) -> Res {
        let call = Call::GetReal;
        let n = vrs.len().min(out.len());
        if vrs.len() >= KEPT_LIST_MIN && out.len() == vrs.len() && self.plain_reals.is(vrs) {
            self.refresh(call)?;
            if let Err(e) = self.plain_reals.read(&self.table, &mut self.model, out) {
                return self.model_err(call, e);
            }
        } else if vrs.iter().all(|&vr| self.table.is_plain(vr, BaseType::Real)) {
            self.refresh(call)?;
            if vrs.len() >= KEPT_LIST_MIN && out.len() == vrs.len() {
                self.plain_reals.keep(vrs, &self.table);
                if let Err(e) = self.plain_reals.read(&self.table, &mut self.model, out) {
                    return self.model_err(call, e);
                }
            } else {
                for (o, &vr) in out.iter_mut().zip(vrs) {
                    let s = *self.table.get(vr).expect("a plain Real");
                    match self.table.read(&mut self.model, &s) {
                        Ok(x) => *o = x,
                        Err(e) => return self.model_err(call, e),
                    }
                }
            }
        } else {
            self.get(call, vrs, out, |t| t)?;
        }
        let out = &out[..n];
        if !all_finite_fast(out) {
            let k = out.iter().position(|x| !x.is_finite()).unwrap_or(0);
            return self.err(call, format!("value reference {} is not finite ({})", vrs[k], out[k]));
        }
        Ok(())
    }
    pub fn get_integer(&mut self, vrs: &[u32], out: &mut [i32]) -> Res {
        self.get(Call::GetInteger, vrs, out, |_| 0)
    }
    pub fn get_boolean(&mut self, vrs: &[u32], out: &mut [bool]) -> Res {
        self.get(Call::GetBoolean, vrs, out, |_| false)
    }
    pub fn get_string(&mut self, vrs: &[u32], out: &mut [String]) -> Res {
        self.get(Call::GetString, vrs, out, |_| String::new())
    }

    /// Shared by all fmi2Set*: checks every (vr, value) first, then writes all or nothing.
    ///
    /// The checks per value are those of `check_set`; the fast path asks the same questions of
    /// the slot (type, settable in this state) and of `ok` (the value check of `check`,
    /// without its message). On the first "no" it runs `check_set`, which decides and writes
    /// the message; so the fast path can only let through what `check_set` lets through.
    /// Inputs stored in fields are written without a rollback copy (such a write cannot
    /// fail); anything else with one, so that a refused value changes nothing. A call that
    /// wrote a parameter tells the model ([`FmuModel::parameters_changed`]).
    #[inline]
    fn set<T: Typ>(
        &mut self,
        call: Call,
        vrs: &[u32],
        vals: &[T],
        ok: impl Fn(&Self, &Slot, &T) -> bool,
        check: impl Fn(&Self, &Variable, &T) -> Result<(), String>,
    ) -> Res {
        let (mut inputs, mut fields) = (true, true);
        for (&vr, x) in vrs.iter().zip(vals) {
            match self.table.get(vr) {
                Some(s) if s.ty == T::BASE && s.settable_in(self.state) && ok(self, s, x) => {
                    inputs &= s.input;
                    fields &= s.field;
                }
                _ => {
                    (inputs, fields) = self.check_set(call, T::BASE, vrs, vals, &check)?;
                    break;
                }
            }
        }
        let rollback = !(inputs && fields);
        if rollback {
            self.backup.clone_from(&self.model);
        }
        for (&vr, x) in vrs.iter().zip(vals) {
            let s = *self.table.get(vr).expect("checked above");
            if let Err(e) = self.table.write(&mut self.model, &s, x.clone()) {
                if rollback {
                    self.model.clone_from(&self.backup);
                }
                return self.model_err(call, e);
            }
        }
        if !inputs {
            self.model.parameters_changed();
        }
        if !vrs.is_empty() {
            self.dirty = true;
        }
        Ok(())
    }

    /// The checks of fmi2Set* from the variables, with their messages: the first value that
    /// may not be written is logged and the call fails. `Ok((inputs, fields))`: whether every
    /// vr is an input, and stored in a field.
    #[inline(never)]
    fn check_set<T>(
        &self,
        call: Call,
        ty: BaseType,
        vrs: &[u32],
        vals: &[T],
        check: &impl Fn(&Self, &Variable, &T) -> Result<(), String>,
    ) -> Res<(bool, bool)> {
        let (mut inputs, mut fields) = (true, true);
        for (&vr, x) in vrs.iter().zip(vals) {
            let v = self.lookup(call, vr, ty)?;
            inputs &= v.causality == Causality::Input;
            fields &= self.table.get(vr).is_some_and(|s| s.field);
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
        Ok((inputs, fields))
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
        self.set(Call::SetReal, vrs, vals, |_, s, &x| s.real_ok(x), |_, v, &x| real_check(v, x))
    }

    /// fmi2SetReal of a long list: the kept list of inputs again in the same state is checked
    /// only for finiteness and bounds per value, then written run by run; anything else (or a
    /// value that fails) takes the per-value checks ([`Instance::set_real_list_checked`]).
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
                vals.iter().zip(k.lo.iter().zip(&k.hi)).fold(true, |ok, (&x, (&lo, &hi))| ok & (x >= lo) & (x <= hi))
            };
            if ok {
                // Inputs in fields: written without a rollback copy, as by `set`.
                if let Err(e) = self.real_inputs.list.write(&self.table, &mut self.model, vals) {
                    return self.model_err(Call::SetReal, e);
                }
                self.dirty |= !vrs.is_empty();
                return Ok(());
            }
        }
        self.set_real_list_checked(vrs, vals)
    }

    /// The per-value checks of a long list, out of line (the messages and the rollback copy
    /// stay out of the fast path's frame); a list of stored inputs that passes them is kept.
    #[inline(never)]
    fn set_real_list_checked(&mut self, vrs: &[u32], vals: &[f64]) -> Res {
        self.set_real_checked(vrs, vals)?;
        self.real_inputs.keep(vrs, &self.table, self.state);
        Ok(())
    }

    pub fn set_integer(&mut self, vrs: &[u32], vals: &[i32]) -> Res {
        let check = |i: &Self, v: &Variable, x: &i32| integer_check(i, v, *x);
        // Integers are not on any per-step path: the value check is `check` itself.
        let ok = |i: &Self, s: &Slot, x: &i32| check(i, &i.table.vars[s.var as usize], x).is_ok();
        self.set(Call::SetInteger, vrs, vals, ok, check)
    }

    pub fn set_boolean(&mut self, vrs: &[u32], vals: &[bool]) -> Res {
        self.set(Call::SetBoolean, vrs, vals, |_, _, _| true, |_, _, _| Ok(()))
    }

    pub fn set_string(&mut self, vrs: &[u32], vals: &[&str]) -> Res {
        let vals: Vec<String> = vals.iter().map(|s| s.to_string()).collect();
        self.set(Call::SetString, vrs, &vals, |_, _, _| true, |_, _, _| Ok(()))
    }
}

/// The value check of a Real, with its message: finite, within [min, max].
pub(super) fn real_check(v: &Variable, x: f64) -> Result<(), String> {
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
}

/// The value check of an Integer or enumeration: within [min, max], an item of the type.
pub(super) fn integer_check<M: FmuModel>(i: &Instance<M>, v: &Variable, x: i32) -> Result<(), String> {
    match &v.kind {
        Kind::Integer { min, max, .. } => {
            if min.is_some_and(|m| x < m) || max.is_some_and(|m| x > m) {
                Err(format!("value {x} outside [{}, {}]", min.unwrap_or(i32::MIN), max.unwrap_or(i32::MAX)))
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
    }
}
