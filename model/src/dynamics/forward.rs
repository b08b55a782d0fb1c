//! Forward dynamics by CRBA + Cholesky: `D(q) ddq = tau - (H dq + G)`, with the bias by RNEA.
//! nalgebra's static 7x7 Cholesky (on the stack).

use super::placement::Placements;
use super::{crba, rnea};
use crate::{Model, ModelError, Vec7};

/// ddq (rad/s^2) from the placements of q, joint rates dq and torques tau.
pub fn forward_dynamics(model: &Model, p: &Placements, dq: &Vec7, tau: &Vec7) -> Result<Vec7, ModelError> {
    let d = crba::crba(model, p);
    let rhs = tau - rnea::rnea(model, p, dq, &Vec7::zeros(), 1.0);
    d.cholesky().map(|c| c.solve(&rhs)).ok_or(ModelError::NotPositiveDefinite)
}
