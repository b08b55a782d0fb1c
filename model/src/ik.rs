//! Analytic inverse kinematics with the redundant joint q2 held fixed (Sec. 2.2).
//! STUB: API fixed, bodies to be written (owner: kinematics).

use crate::{Iso3, Model, ModelError, Vec7};

/// Every solution branch for a tool pose with q2 given (rad). Branches may lie outside the
/// joint limits; see [`select`].
pub fn solve_all(model: &Model, target: &Iso3, q2: f64) -> Result<Vec<Vec7>, ModelError> {
    let _ = (model, target, q2);
    todo!("ik::solve_all")
}

/// The branch inside the Table 2 limits nearest (joint-space distance) to `q_ref`.
pub fn select(model: &Model, branches: &[Vec7], q_ref: &Vec7) -> Result<Vec7, ModelError> {
    let _ = (model, branches, q_ref);
    todo!("ik::select")
}
