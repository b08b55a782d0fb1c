//! Kinetic and potential energy from the link placements and velocities, O(n).

use super::coriolis::Velocities;
use super::placement::Placements;
use crate::{Model, N};

/// Kinetic energy `sum_i 1/2 m_i |vc_i|^2 + 1/2 w_i . I_i w_i` (J).
pub fn kinetic(model: &Model, p: &Placements, v: &Velocities) -> f64 {
    (0..N).map(|i| 0.5 * (model.links[i].mass * v.vc[i].norm_squared() + v.w[i].dot(&(p.inertia[i] * v.w[i])))).sum()
}

/// Potential energy `sum_i m_i g z_ci` (J), zero at z = 0 of frame {0}.
pub fn potential(model: &Model, p: &Placements) -> f64 {
    (0..N).map(|i| model.links[i].mass * model.gravity * p.com[i].z).sum()
}
