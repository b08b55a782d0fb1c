//! The life of an instance: experiment setup, initialisation, communication steps,
//! termination, reset, and the status queries of a finished step (the Model Exchange modes
//! are in [`super::model_exchange`]).
use super::kept::{KeptInputs, KeptList};
use super::{Instance, Res, TIME_TOL};
use crate::logging::Category;
use crate::model::{Context, FmuError, FmuModel, StepOutcome};
use crate::state::{Call, Interface, MachineState};
use crate::types::*;

fn tol(t: f64) -> f64 {
    TIME_TOL * t.abs().max(1.0)
}

impl<M: FmuModel> Instance<M> {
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
        self.accepted_time = start;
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
        let r =
            self.model.exit_initialization(&ctx, self.time).and_then(|_| self.model.update_outputs(&ctx, self.time));
        if let Err(e) = r {
            return self.model_err(call, e);
        }
        self.dirty = false;
        // Model Exchange continues in EventMode (the initial event), Co-Simulation steps.
        self.state = match self.interface {
            Interface::CoSimulation => MachineState::StepComplete,
            Interface::ModelExchange => MachineState::EventMode,
        };
        self.accepted_time = self.time;
        self.logger.log_args(Category::Events, format_args!("initialization done at t = {} s", self.time));
        Ok(())
    }

    pub fn terminate(&mut self) -> Res {
        let ctx = Context { logger: &self.logger };
        if let Err(e) = self.model.terminate(&ctx) {
            return self.model_err(Call::Terminate, e);
        }
        self.state = MachineState::Terminated;
        self.logger.log_args(Category::Events, format_args!("terminated at t = {} s", self.time));
        Ok(())
    }

    /// fmi2Reset: the instance as fmi2Instantiate left it (its logger and table kept).
    pub fn reset(&mut self) -> Res {
        let model = match self.table.new_model() {
            Ok(m) => m,
            Err(e) => return self.model_err(Call::Reset, e),
        };
        let info = M::info();
        self.backup.clone_from(&model);
        self.model = model;
        self.state = MachineState::Instantiated;
        self.time = info.start_time;
        self.accepted_time = info.start_time;
        self.start_time = info.start_time;
        self.stop_time = None;
        self.terminated_by_model = false;
        self.dirty = true;
        self.strings.clear();
        self.plain_reals = KeptList::default();
        self.real_inputs = KeptInputs::default();
        self.logger.log(Category::Events, "reset");
        Ok(())
    }

    /// fmi2DoStep; Ok(status) is fmi2OK, fmi2Warning or fmi2Discard.
    pub fn do_step(&mut self, t: f64, h: f64) -> Res<fmi2Status> {
        let call = Call::DoStep;
        // h finite and > 0, as two comparisons (NaN fails both, +inf the second).
        if !(h > 0.0 && h <= f64::MAX) {
            return self.err(call, format!("communicationStepSize {h} must be finite and > 0"));
        }
        if !t.is_finite() || (t - self.time).abs() > tol(self.time) {
            return self
                .err(call, format!("currentCommunicationPoint {t} does not match the instance time {}", self.time));
        }
        if let Some(stop) = self.stop_time {
            if t + h > stop + tol(stop) {
                return self.err(call, format!("step to {} goes past the stop time {stop}", t + h));
            }
        }
        if !self.variable_step && (h - self.step_size).abs() > tol(self.step_size) {
            return self.err(call, format!("communicationStepSize {h} differs from the fixed step {}", self.step_size));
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
                        self.time = if t_end.is_finite() { t_end.clamp(self.time, t + h) } else { self.time };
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
}
