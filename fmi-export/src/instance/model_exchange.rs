//! The Model Exchange calls of an instance (FMI 2.0 chapter 3): the modes (event,
//! continuous time), time, continuous states, their derivatives and nominals, event
//! indicators. The continuous states and their derivatives are the declared ones
//! ([`crate::Declaration::derivative_of`]): read and written through the table, in the order
//! of the derivatives in the modelDescription. Every array length (nx, ni) and every value
//! is checked; a state or derivative that is not finite is refused.
use super::finite::all_finite_fast;
use super::{Instance, Res, TIME_TOL};
use crate::logging::Category;
use crate::model::{Context, FmuModel};
use crate::state::{Call, MachineState};

/// What fmi2NewDiscreteStates reports (fmi2EventInfo): this machinery has no discrete states
/// that change at events and no time events, so each field is "no".
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct EventInfo {
    pub new_discrete_states_needed: bool,
    pub terminate_simulation: bool,
    pub nominals_of_continuous_states_changed: bool,
    pub values_of_continuous_states_changed: bool,
    /// `Some(t)`: the next time event (s).
    pub next_event_time: Option<f64>,
}

impl<M: FmuModel> Instance<M> {
    /// Number of continuous states (nx).
    pub fn continuous_states(&self) -> usize {
        self.table.states.len()
    }
    /// Number of event indicators (ni).
    pub fn event_indicators(&self) -> usize {
        M::info().event_indicators
    }

    fn check_len(&self, call: Call, what: &str, n: usize, want: usize) -> Res {
        if n != want {
            return self.err(call, format!("{what} = {n}, but this FMU has {want}"));
        }
        Ok(())
    }

    pub fn enter_event_mode(&mut self) -> Res {
        self.state = MachineState::EventMode;
        self.accepted_time = self.time;
        self.logger.log_args(Category::Events, format_args!("event mode at t = {} s", self.time));
        Ok(())
    }

    /// fmi2NewDiscreteStates: no discrete state changes, no time event, the outputs refreshed.
    pub fn new_discrete_states(&mut self) -> Res<EventInfo> {
        self.refresh(Call::NewDiscreteStates)?;
        Ok(EventInfo::default())
    }

    pub fn enter_continuous_time_mode(&mut self) -> Res {
        self.state = MachineState::ContinuousTimeMode;
        self.accepted_time = self.time;
        Ok(())
    }

    /// fmi2CompletedIntegratorStep: the host accepted the states at the current time; the
    /// model notes it. Returns (enterEventMode, terminateSimulation): never, without state
    /// or step events.
    pub fn completed_integrator_step(&mut self) -> Res<(bool, bool)> {
        let call = Call::CompletedIntegratorStep;
        self.refresh(call)?;
        let ctx = Context { logger: &self.logger };
        if let Err(e) = self.model.completed_integrator_step(&ctx, self.time) {
            return self.model_err(call, e);
        }
        self.accepted_time = self.time;
        Ok((false, false))
    }

    /// fmi2SetTime: finite, not before the last accepted point (an integrator may go back
    /// within a step it has not completed, never before it). Past the stop time is allowed:
    /// a variable-step integrator evaluates beyond its output point and interpolates back.
    pub fn set_time(&mut self, t: f64) -> Res {
        let call = Call::SetTime;
        if !t.is_finite() {
            return self.err(call, format!("time {t} is not finite"));
        }
        let back = TIME_TOL * self.accepted_time.abs().max(1.0);
        if t < self.accepted_time - back {
            return self.err(
                call,
                format!("time {t} s is before the last accepted time {} s (time may not go back)", self.accepted_time),
            );
        }
        self.time = t;
        self.dirty = true;
        Ok(())
    }

    /// fmi2SetContinuousStates: `x` of length nx, every value finite, written into the state
    /// variables (all or nothing).
    pub fn set_continuous_states(&mut self, x: &[f64]) -> Res {
        let call = Call::SetContinuousStates;
        self.check_len(call, "nx", x.len(), self.continuous_states())?;
        if !all_finite_fast(x) {
            let k = x.iter().position(|v| !v.is_finite()).unwrap_or(0);
            let name = &self.table.vars[self.table.states[k].0 as usize].name;
            return self.err(call, format!("x[{k}] ({name}) = {} is not finite", x[k]));
        }
        for (&(s, _), &v) in self.table.states.iter().zip(x) {
            let slot = *self.table.get(self.table.vars[s as usize].vr).expect("a table variable");
            if let Err(e) = self.table.write(&mut self.model, &slot, v) {
                return self.model_err(call, e);
            }
        }
        self.dirty = true;
        Ok(())
    }

    /// The values of the state (`derivative` false) or derivative variables into `out` (of
    /// length nx), the outputs refreshed first; a non-finite value is an error.
    fn read_states(&mut self, call: Call, out: &mut [f64], derivative: bool) -> Res {
        self.check_len(call, "nx", out.len(), self.continuous_states())?;
        self.refresh(call)?;
        for (k, o) in out.iter_mut().enumerate() {
            let (s, d) = self.table.states[k];
            let var = if derivative { d } else { s } as usize;
            let slot = *self.table.get(self.table.vars[var].vr).expect("a table variable");
            *o = match self.table.read(&mut self.model, &slot) {
                Ok(v) => v,
                Err(e) => return self.model_err(call, e),
            };
            if !o.is_finite() {
                return self.err(call, format!("{} = {o} is not finite", self.table.vars[var].name));
            }
        }
        Ok(())
    }

    pub fn get_continuous_states(&mut self, x: &mut [f64]) -> Res {
        self.read_states(Call::GetContinuousStates, x, false)
    }

    /// fmi2GetDerivatives: the declared derivatives at the current time, states and inputs.
    pub fn get_derivatives(&mut self, dx: &mut [f64]) -> Res {
        self.read_states(Call::GetDerivatives, dx, true)
    }

    /// fmi2GetNominalsOfContinuousStates: 1 for every state (no nominal is declared).
    pub fn get_nominals(&mut self, x: &mut [f64]) -> Res {
        self.check_len(Call::GetNominalsOfContinuousStates, "nx", x.len(), self.continuous_states())?;
        x.fill(1.0);
        Ok(())
    }

    /// fmi2GetEventIndicators: `z` of length ni from the model.
    pub fn get_event_indicators(&mut self, z: &mut [f64]) -> Res {
        let call = Call::GetEventIndicators;
        self.check_len(call, "ni", z.len(), self.event_indicators())?;
        if z.is_empty() {
            return Ok(());
        }
        self.refresh(call)?;
        let ctx = Context { logger: &self.logger };
        if let Err(e) = self.model.event_indicators(&ctx, self.time, z) {
            return self.model_err(call, e);
        }
        if let Some(k) = z.iter().position(|v| !v.is_finite()) {
            return self.err(call, format!("event indicator {k} = {} is not finite", z[k]));
        }
        Ok(())
    }
}
