//! fmi2GetDirectionalDerivative, fmi2GetRealOutputDerivatives, fmi2SetRealInputDerivatives:
//! the capability flag, every value reference, order and value checked against the
//! standard's rules ([`crate::derivatives`]) before the model is asked.
use super::finite::all_finite_fast;
use super::{Instance, Res};
use crate::derivatives::DerivativeMode;
use crate::model::{Context, FmuModel};
use crate::state::{Call, MachineState};
use crate::variable::{BaseType, Causality, Initial, Variability, Variable};

/// Whether `v` may be an unknown of fmi2GetDirectionalDerivative in `mode` (2.1.9).
fn unknown_allowed(mode: DerivativeMode, v: &Variable) -> bool {
    match mode {
        // The InitialUnknowns of a Co-Simulation FMU (as the ModelStructure lists them).
        DerivativeMode::Initialization => {
            (v.causality == Causality::Output && matches!(v.initial, Some(Initial::Approx | Initial::Calculated)))
                || v.causality == Causality::CalculatedParameter
        }
        // Outputs of variability continuous or discrete (every output is one of these).
        DerivativeMode::Step => v.causality == Causality::Output,
        // Continuous outputs (the plant's state derivatives dq, ddq are outputs too).
        DerivativeMode::ContinuousTime => v.causality == Causality::Output && v.variability == Variability::Continuous,
    }
}

/// Whether `v` may be a known of fmi2GetDirectionalDerivative in `mode` (2.1.9): what a
/// dependency in the ModelStructure may name in that mode (`state`: `v` is a continuous state).
fn known_allowed(mode: DerivativeMode, v: &Variable, state: bool) -> bool {
    match mode {
        DerivativeMode::Initialization => v.causality == Causality::Input || v.initial == Some(Initial::Exact),
        DerivativeMode::Step => v.causality == Causality::Input,
        // Model Exchange: the inputs and the continuous states.
        DerivativeMode::ContinuousTime => v.causality == Causality::Input || state,
    }
}

impl<M: FmuModel> Instance<M> {
    /// The Real variable of `vr` for a derivative call, or the logged reason why not.
    fn real_var(&self, call: Call, vr: u32, what: &str) -> Res<&Variable> {
        match self.table.get(vr) {
            Some(s) if s.ty == BaseType::Real => Ok(&self.table.vars[s.var as usize]),
            Some(s) => {
                let v = &self.table.vars[s.var as usize];
                self.err(call, format!("{what} value reference {vr} ({}) is a {:?}, not a Real", v.name, s.ty))
            }
            None => self.err(call, format!("unknown {what} value reference {vr}")),
        }
    }

    /// fmi2GetDirectionalDerivative: `dv_unknown = dh/dv_known dv_known` (2.1.9).
    pub fn get_directional_derivative(
        &mut self,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
        out: &mut [f64],
    ) -> Res {
        let call = Call::GetDirectionalDerivative;
        if !M::info().capabilities.provides_directional_derivative {
            return self.err(call, "not provided (providesDirectionalDerivative = false)");
        }
        let mode = match self.state {
            MachineState::InitializationMode => DerivativeMode::Initialization,
            MachineState::EventMode | MachineState::ContinuousTimeMode => DerivativeMode::ContinuousTime,
            _ => DerivativeMode::Step,
        };
        for &vr in unknowns {
            let v = self.real_var(call, vr, "unknown")?;
            if !unknown_allowed(mode, v) {
                let (name, c) = (&v.name, v.causality.as_str());
                return self.err(call, format!("{name} (vr {vr}, causality {c}) is not an unknown in {mode:?} mode"));
            }
        }
        for &vr in knowns {
            let v = self.real_var(call, vr, "known")?;
            let state = self.table.states.iter().any(|&(x, _)| self.table.vars[x as usize].vr == vr);
            if !known_allowed(mode, v, state) {
                let (name, c) = (&v.name, v.causality.as_str());
                return self.err(call, format!("{name} (vr {vr}, causality {c}) is not a known in {mode:?} mode"));
            }
        }
        if let Some(k) = seed.iter().position(|x| !x.is_finite()) {
            return self.err(call, format!("dvKnown[{k}] = {} is not finite", seed[k]));
        }
        self.refresh(call)?;
        let ctx = Context { logger: &self.logger };
        if let Err(e) = self.model.directional_derivative(&ctx, mode, unknowns, knowns, seed, out) {
            return self.model_err(call, e);
        }
        if let Some(k) = out.iter().position(|x| !x.is_finite()) {
            return self.err(call, format!("dvUnknown[{k}] (vr {}) is not finite ({})", unknowns[k], out[k]));
        }
        Ok(())
    }

    /// fmi2GetRealOutputDerivatives (4.2.1): the `orders[i]`-th derivative of output `vrs[i]`.
    pub fn get_real_output_derivatives(&mut self, vrs: &[u32], orders: &[i32], out: &mut [f64]) -> Res {
        let call = Call::GetRealOutputDerivatives;
        let max = M::info().capabilities.max_output_derivative_order;
        if max == 0 {
            return self.err(call, "not supported (maxOutputDerivativeOrder = 0)");
        }
        for (&vr, &order) in vrs.iter().zip(orders) {
            let v = self.real_var(call, vr, "output")?;
            if v.causality != Causality::Output {
                let (name, c) = (&v.name, v.causality.as_str());
                return self.err(call, format!("{name} (vr {vr}) has causality {c}, not output"));
            }
            if !(1..=max as i64).contains(&(order as i64)) {
                return self.err(call, format!("{} (vr {vr}): order {order} outside 1..={max}", v.name));
            }
        }
        self.refresh(call)?;
        let ctx = Context { logger: &self.logger };
        if let Err(e) = self.model.output_derivatives(&ctx, vrs, orders, out) {
            return self.model_err(call, e);
        }
        if !all_finite_fast(out) {
            let k = out.iter().position(|x| !x.is_finite()).unwrap_or(0);
            return self.err(call, format!("derivative of vr {} is not finite ({})", vrs[k], out[k]));
        }
        Ok(())
    }

    /// fmi2SetRealInputDerivatives (4.2.1): first derivatives of continuous Real inputs, kept
    /// by the model until set again. All or nothing: every value is checked first.
    pub fn set_real_input_derivatives(&mut self, vrs: &[u32], orders: &[i32], values: &[f64]) -> Res {
        let call = Call::SetRealInputDerivatives;
        if !M::info().capabilities.can_interpolate_inputs {
            return self.err(call, "not supported (canInterpolateInputs = false)");
        }
        for ((&vr, &order), &x) in vrs.iter().zip(orders).zip(values) {
            let v = self.real_var(call, vr, "input")?;
            if v.causality != Causality::Input || v.variability != Variability::Continuous {
                let (name, c, va) = (&v.name, v.causality.as_str(), v.variability.as_str());
                return self.err(call, format!("{name} (vr {vr}, {c}, {va}) is not a continuous input"));
            }
            if order != 1 {
                return self.err(call, format!("{} (vr {vr}): order {order} not supported (only 1)", v.name));
            }
            if !x.is_finite() {
                return self.err(call, format!("{} (vr {vr}): derivative {x} is not finite", v.name));
            }
        }
        self.backup.clone_from(&self.model);
        if let Err(e) = self.model.set_input_derivatives(vrs, values) {
            self.model.clone_from(&self.backup);
            return self.model_err(call, e);
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests;
