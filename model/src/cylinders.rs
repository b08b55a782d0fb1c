//! Hydraulic cylinders of joints 2..6: pin geometry, length, rate, moment arm, torque <-> force.
//! STUB: API fixed, bodies and documented pin choice to be written (owner: dynamics).
//!
//! The cylinder of joint i has its base pin A fixed in link i-1 (coordinates in frame {i-1})
//! and its rod pin B on link i (coordinates in frame {i}). `L(q_i) = |P_B - P_A|`,
//! `tau_i = F dL/dq_i` (virtual work), equal to `(r_OB x F) . z_i`.

use crate::{Model, ModelError, Vec3, Vec7};
use serde::{Deserialize, Serialize};

/// Pin coordinates of one cylinder.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CylinderPins {
    /// Driven joint (2..=6).
    pub joint: usize,
    /// Base pin A in frame {joint-1} (m).
    pub base: Vec3,
    /// Rod pin B in frame {joint} (m).
    pub rod: Vec3,
}

/// Kinematic state of one cylinder.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct CylinderState {
    /// Pin-to-pin length L (m).
    pub length: f64,
    /// Rate dL/dt (m/s).
    pub velocity: f64,
    /// Moment arm dL/dq (m/rad, i.e. N m per N).
    pub arm: f64,
}

/// Default pin coordinates (see module docs for the rationale).
pub fn default_pins() -> [CylinderPins; 5] {
    core::array::from_fn(|k| CylinderPins { joint: k + 2, base: Vec3::new(0.3, -0.2, 0.0), rod: Vec3::new(0.4, 0.0, 0.0) })
}

/// State of cylinder `k` (0 = joint 2) at (q, dq).
pub fn state(model: &Model, k: usize, q: &Vec7, dq: &Vec7) -> CylinderState {
    let _ = (model, k, q, dq);
    todo!("cylinders::state")
}

/// States of all five cylinders.
pub fn states(model: &Model, q: &Vec7, dq: &Vec7) -> [CylinderState; 5] {
    core::array::from_fn(|k| state(model, k, q, dq))
}

/// Joint torques (N m) produced by cylinder forces `f` (N, positive pushes the pins apart).
pub fn torques_from_forces(model: &Model, q: &Vec7, f: &[f64; 5]) -> Vec7 {
    let _ = (model, q, f);
    todo!("cylinders::torques_from_forces")
}

/// Cylinder forces (N) that produce the joint torques of joints 2..6; error at dead centre.
pub fn forces_from_torques(model: &Model, q: &Vec7, tau: &Vec7) -> Result<[f64; 5], ModelError> {
    let _ = (model, q, tau);
    todo!("cylinders::forces_from_torques")
}
