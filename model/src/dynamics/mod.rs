//! Rigid-body dynamics `D(q) ddq + H(q, dq) dq + G(q) = tau` (Sec. 3).
//! STUB: API fixed, bodies to be written (owner: dynamics).
//!
//! `lagrange` is the reference formulation of the paper (Eqs. 9-15); the recursive algorithms
//! (`rnea`, `crba`, ...) are the fast path and are tested against it.

pub mod lagrange;

use crate::{Mat7, Model, ModelError, Vec7};

/// Inertia matrix D(q) (kg m^2).
pub fn mass_matrix(model: &Model, q: &Vec7) -> Mat7 {
    lagrange::mass_matrix(model, q)
}

/// Coriolis/centrifugal matrix H(q, dq) with dD/dt - 2H skew-symmetric (N m s).
pub fn coriolis_matrix(model: &Model, q: &Vec7, dq: &Vec7) -> Mat7 {
    lagrange::coriolis_matrix(model, q, dq)
}

/// Gravity torque G(q) (N m).
pub fn gravity(model: &Model, q: &Vec7) -> Vec7 {
    lagrange::gravity(model, q)
}

/// Inverse dynamics tau = D ddq + H dq + G (N m).
pub fn inverse_dynamics(model: &Model, q: &Vec7, dq: &Vec7, ddq: &Vec7) -> Vec7 {
    mass_matrix(model, q) * ddq + coriolis_matrix(model, q, dq) * dq + gravity(model, q)
}

/// Forward dynamics ddq = D^-1 (tau - H dq - G) (rad/s^2).
pub fn forward_dynamics(model: &Model, q: &Vec7, dq: &Vec7, tau: &Vec7) -> Result<Vec7, ModelError> {
    let d = mass_matrix(model, q);
    let rhs = tau - coriolis_matrix(model, q, dq) * dq - gravity(model, q);
    d.cholesky().map(|c| c.solve(&rhs)).ok_or(ModelError::NotPositiveDefinite)
}

/// Kinetic energy 1/2 dq^T D dq (J).
pub fn kinetic_energy(model: &Model, q: &Vec7, dq: &Vec7) -> f64 {
    0.5 * dq.dot(&(mass_matrix(model, q) * dq))
}

/// Potential energy sum m_i g z_ci (J), zero at z = 0 of frame {0}.
pub fn potential_energy(model: &Model, q: &Vec7) -> f64 {
    let _ = (model, q);
    todo!("dynamics::potential_energy")
}
