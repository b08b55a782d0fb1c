//! The plant as an ODE: dynamics + friction + cylinder forces + external torque + end stops,
//! and its integration over a communication step with RK4 sub-steps no larger than `h_max`.
//! The plant FMU and every in-process simulation call exactly this.
//! STUB: API sketch, to be completed (owner: dynamics). Fields may be added, not removed.

use crate::{Model, ModelError, Vec7};

/// Switches and parameters of the plant that are not part of the rigid-body model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlantConfig {
    /// Joint friction of Eq. 47 on/off.
    pub friction_on: bool,
    /// Mechanical end stops at the Table 2 ranges on/off.
    pub end_stops_on: bool,
    /// End-stop stiffness (N m/rad) and damping (N m s/rad) per joint.
    pub stop_stiffness: Vec7,
    pub stop_damping: Vec7,
    /// Largest internal RK4 step (s).
    pub h_max: f64,
}

/// Inputs held constant over one communication step.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PlantInputs {
    /// Joint / hydraulic-motor torque (N m).
    pub tau: Vec7,
    /// Cylinder forces of joints 2..6 (N), added as F dL/dq.
    pub cylinder_force: [f64; 5],
    /// External disturbance torque (N m).
    pub tau_ext: Vec7,
}

/// Continuous state.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PlantState {
    pub q: Vec7,
    pub dq: Vec7,
}

/// Advance `state` by `h` seconds (RK4 sub-steps no larger than cfg.h_max) with inputs held.
/// On error (non-finite state) `state` is left unchanged.
pub fn advance(model: &Model, cfg: &PlantConfig, state: &mut PlantState, inputs: &PlantInputs, h: f64) -> Result<(), ModelError> {
    let _ = (model, cfg, state, inputs, h);
    todo!("plant::advance")
}
