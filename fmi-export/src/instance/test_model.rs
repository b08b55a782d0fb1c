//! The model of the instance tests: `NU` Real inputs (`u[1]`..`u[NU - 1]` in [-1, 1],
//! `u_free` without bounds), `y = k sum(u)` a computed output and `k` a tunable parameter.
//! With `FIELD` the inputs are stored as fields (the fast path copies their runs), without it
//! they are reached element by element ([`crate::place!`]): both must answer the same, bit for
//! bit.
use super::KEPT_LIST_MIN;
use crate::declare::Declarations;
use crate::model::{Context, FmuError, FmuModel, ModelInfo, StepOutcome};
use crate::{field, place};

pub(crate) const NU: usize = KEPT_LIST_MIN;
/// Value references: u[i] = i, u_free = NU, y, k.
pub(crate) const Y: u32 = NU as u32 + 1;
pub(crate) const K: u32 = NU as u32 + 2;

#[derive(Clone, Default, Debug)]
pub(crate) struct Sum<const FIELD: bool = true> {
    pub u: [f64; NU],
    pub k: f64,
}

impl<const FIELD: bool> FmuModel for Sum<FIELD> {
    fn info() -> ModelInfo {
        ModelInfo { model_identifier: "sum", model_name: "sum", stop_time: 1.0, ..ModelInfo::default() }
    }
    fn declare(v: &mut Declarations<Self>) {
        v.time();
        if FIELD {
            v.reals("u", NU - 1, "input {i}", field!(u[..NU - 1])).input().min(-1.0).max(1.0);
            v.real("u_free", "input without bounds", field!(u[NU - 1])).input();
        } else {
            v.reals("u", NU - 1, "input {i}", place!(|m, i| m.u[i])).input().min(-1.0).max(1.0);
            v.real("u_free", "input without bounds", place!(|m, i| m.u[NU - 1 + i])).input();
        }
        v.real("y", "k sum(u)", |at| at.computed(|m: &mut Self, _| Ok(m.k * m.u.iter().sum::<f64>())))
            .output()
            .depends_on(&["u", "u_free"]);
        v.real("k", "gain", field!(k)).tunable().start(1.0);
    }
    fn new() -> Self {
        Sum::default()
    }
    fn do_step(&mut self, _: &Context, _: f64, _: f64) -> Result<StepOutcome, FmuError> {
        Ok(StepOutcome::Ok)
    }
}

/// The Model Exchange test model: a mass on a spring, states x (m) and v (m/s), der(x) = v,
/// der(v) = a = u - k x with the input force u and the tunable stiffness k.
#[derive(Clone, Default, Debug)]
pub(crate) struct Spring {
    pub x: f64,
    pub v: f64,
    pub u: f64,
    pub k: f64,
    /// fmi2CompletedIntegratorStep calls seen.
    pub completed: u32,
}

impl FmuModel for Spring {
    fn info() -> ModelInfo {
        ModelInfo { model_identifier: "spring", model_name: "spring", model_exchange: true, ..ModelInfo::default() }
    }
    fn declare(v: &mut Declarations<Self>) {
        v.time();
        v.real("u", "force", field!(u)).input().start(0.0);
        v.real("x", "position", field!(x)).output().depends_on(&["x"]);
        v.real("v", "velocity", field!(v)).output().derivative_of("x").depends_on(&["v"]);
        v.real("a", "acceleration", |at| at.computed(|m: &mut Self, _| Ok(m.u - m.k * m.x)))
            .output()
            .derivative_of("v")
            .depends_on(&["x", "u"]);
        v.real("k", "stiffness", field!(k)).tunable().start(4.0);
    }
    fn new() -> Self {
        Spring { x: 1.0, ..Spring::default() }
    }
    fn do_step(&mut self, _: &Context, _: f64, h: f64) -> Result<StepOutcome, FmuError> {
        // Semi-implicit Euler: the CS side of the same model.
        self.v += h * (self.u - self.k * self.x);
        self.x += h * self.v;
        Ok(StepOutcome::Ok)
    }
    fn completed_integrator_step(&mut self, _: &Context, _: f64) -> Result<(), FmuError> {
        self.completed += 1;
        Ok(())
    }
}
