//! Rigid-body dynamics `D(q) ddq + H(q, dq) dq + G(q) = tau` (Sec. 3, Eq. 9).
//!
//! The fast paths (static sizes, on the stack, no allocation), each beside its readable
//! reference in [`mod@reference`]:
//!
//! | module | computes | reference |
//! |---|---|---|
//! | [`placement`] | link origins, axes, CoMs, inertias in world axes at q | |
//! | [`rnea`] | inverse dynamics, `H dq`, `G` (Newton-Euler, world axes) | [`reference::rnea`] |
//! | [`crba`] | D(q) (composite rigid bodies, world axes) | [`reference::crba`] |
//! | [`coriolis`] | the Christoffel-consistent matrix H(q, dq) | [`reference::lagrange`] |
//! | [`coriolis_product`] | `D a + H x + G` and `H dq + G` in one pass | [`reference::crba`], [`reference::lagrange`], [`reference::rnea`] |
//! | [`aba`] | forward dynamics in link frames ([`spatial`] algebra) | [`reference::aba`] |
//! | [`forward`] | forward dynamics by CRBA + Cholesky | [`reference::aba`] |
//! | [`energy`] | kinetic and potential energy | [`reference::crba`], [`reference::lagrange`] |
//!
//! The functions below are the convenience wrappers: each computes what it needs from the
//! model afresh.

pub mod aba;
pub mod coriolis;
pub mod coriolis_product;
pub mod crba;
pub mod energy;
pub mod forward;
pub mod placement;
pub mod reference;
pub mod rnea;
pub mod spatial;

use crate::{Derived, Mat7, Model, ModelError, Vec7};
use placement::Placements;

/// Inertia matrix D(q) (kg m^2).
pub fn mass_matrix(model: &Model, q: &Vec7) -> Mat7 {
    crba::crba(model, &Placements::new(model, q))
}

/// Coriolis/centrifugal matrix H(q, dq) with dD/dt - 2H skew-symmetric (N m s).
pub fn coriolis_matrix(model: &Model, q: &Vec7, dq: &Vec7) -> Mat7 {
    let p = Placements::new(model, q);
    coriolis::coriolis(model, &p, &coriolis::Velocities::new(&p, dq))
}

/// Gravity torque G(q) (N m).
pub fn gravity(model: &Model, q: &Vec7) -> Vec7 {
    rnea::rnea(model, &Placements::new(model, q), &Vec7::zeros(), &Vec7::zeros(), 1.0)
}

/// Inverse dynamics tau = D ddq + H dq + G (N m), by recursive Newton-Euler.
pub fn inverse_dynamics(model: &Model, q: &Vec7, dq: &Vec7, ddq: &Vec7) -> Vec7 {
    rnea::rnea(model, &Placements::new(model, q), dq, ddq, 1.0)
}

/// Forward dynamics ddq = D^-1 (tau - H dq - G) (rad/s^2), by the articulated-body algorithm
/// in link frames ([`aba`]; [`forward`] is CRBA + Cholesky, the same to ~1e-13 relative). For
/// many evaluations keep a [`Derived`] and an [`aba::Articulated`] work space instead.
pub fn forward_dynamics(model: &Model, q: &Vec7, dq: &Vec7, tau: &Vec7) -> Result<Vec7, ModelError> {
    let arm = Derived::new(model);
    let mut ws = aba::Articulated::default();
    ws.compute(&arm, q)?;
    Ok(ws.acceleration(&arm, dq, tau))
}

/// Kinetic energy 1/2 dq^T D dq (J).
pub fn kinetic_energy(model: &Model, q: &Vec7, dq: &Vec7) -> f64 {
    let p = Placements::new(model, q);
    energy::kinetic(model, &p, &coriolis::Velocities::new(&p, dq))
}

/// Potential energy sum m_i g z_ci (J), zero at z = 0 of frame {0}.
pub fn potential_energy(model: &Model, q: &Vec7) -> f64 {
    energy::potential(model, &Placements::new(model, q))
}
