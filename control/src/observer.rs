//! Sliding mode disturbance observer (Eqs. 32-36), at acceleration level.
//!
//! Plant model seen by the controller: `D ddq + H dq + G + F = T` (Eq. 12 with the lumped
//! uncertainty F: friction, model error, minus external torque). With the nominal acceleration
//! `a_nom = D^-1 (T - H dq - G)` (T the saturated torque actually applied), Eq. 32 reads
//! `ds/dt = a_nom - ddq_r - f`, `f = D^-1 F` (rad/s^2).
//!
//! Auxiliary sliding variable (Eq. 33): `sigma = s + z`, `dz/dt = -(a_nom - ddq_r) + u`,
//! so `dsigma/dt = u - f`; injection (Eq. 34) `u = -eps sign(sigma)` with eps > |f| drives
//! sigma to zero in finite time, where the equivalent control of u equals f. It is recovered by
//! the first-order low-pass filter `gamma du_eq/dt + u_eq = u` (Eq. 35), and
//! `F_hat = D u_eq` (N m) estimates F (Eq. 36).
//!
//! Sampled implementation (controller step h, inputs held): sigma, u, a_nom and ddq_r are taken
//! at the start of the step; z advances by explicit Euler, u_eq by the exact solution of Eq. 35
//! for a held u: `u_eq <- u_eq + (1 - exp(-h/gamma)) (u - u_eq)`.
//!
//! Chattering of the injection under sampling: with the pure sign, sigma cannot stay at zero
//! between samples; u flips every step (period-2 limit cycle) and the filtered u_eq keeps a
//! ripple of about eps h / (2 gamma), which D(q) turns into an alternating torque (about
//! +-100 N m on joint 1 for eps = 3 rad/s^2, h = 1 ms, gamma = 20 ms) and which biases any
//! figure sampled every 10 ms. The boundary layer `layer` (rad/s) replaces sign(sigma) by
//! sat(sigma/layer): inside the layer the injection is linear, `u = -(eps/layer) sigma`, a
//! discrete loop `sigma_(k+1) = (1 - h eps/layer) sigma_k - h f` that converges without a limit
//! cycle for `h eps / layer < 2` and still has u_eq = f at equilibrium (no bias); outside it is
//! the finite-time sign injection of Eq. 34. Default layer = 2 eps h for h = 1 ms; a positive
//! layer smaller than eps h is raised to eps h in [`step`] (larger communication steps).

use crate::reaching_law::{sat, sign};
use hydroarm_model::{Vec7, N};

/// Observer state: z (rad/s) and u_eq (rad/s^2), one entry per joint.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ObserverState {
    pub z: Vec7,
    pub u_eq: Vec7,
}

/// sigma = s + z (rad/s). Eq. 33
#[inline]
pub fn sigma(s: &Vec7, st: &ObserverState) -> Vec7 {
    s + st.z
}

/// Injection u = -eps sign(sigma) (rad/s^2), Eq. 34; with a boundary layer `layer_i > 0`
/// (rad/s) sign is replaced by sat(sigma / layer) (discrete-time quasi-sliding mode, see the
/// module docs); `layer_i = 0` is the pure sign of Eq. 34.
#[inline]
pub fn injection(eps: &Vec7, layer: &Vec7, sigma: &Vec7) -> Vec7 {
    Vec7::from_fn(|i, _| if layer[i] > 0.0 { -eps[i] * sat(sigma[i] / layer[i]) } else { -eps[i] * sign(sigma[i]) })
}

/// Disturbance estimate F_hat = D u_eq (N m). Eq. 36
#[inline]
pub fn estimate(d: &hydroarm_model::Mat7, st: &ObserverState) -> Vec7 {
    d * st.u_eq
}

/// Advance the observer over one held step of `h` seconds, given the sliding variable s, the
/// nominal acceleration a_nom and the reference acceleration ddq_r at the start of the step.
#[inline]
#[allow(clippy::too_many_arguments)]
pub fn step(
    st: &mut ObserverState,
    eps: &Vec7,
    layer: &Vec7,
    gamma: &Vec7,
    s: &Vec7,
    a_nom: &Vec7,
    ddq_r: &Vec7,
    h: f64,
) {
    step_with_layer(st, eps, &effective_layer(eps, layer, h), &filter_gain(gamma, h), s, a_nom, ddq_r, h);
}

/// Gain `1 - exp(-h/gamma)` of the exact step of the filter of Eq. 35 over `h` seconds.
#[inline]
pub fn filter_gain(gamma: &Vec7, h: f64) -> Vec7 {
    Vec7::from_fn(|i, _| 1.0 - (-h / gamma[i]).exp())
}

/// The boundary layer used over a step of `h` seconds: `layer >= eps h` keeps the sampled loop
/// inside its stability region whatever h is (h eps / layer <= 1); a zero layer stays the pure
/// sign of Eq. 34. A function of the gains and h only.
#[inline]
pub fn effective_layer(eps: &Vec7, layer: &Vec7, h: f64) -> Vec7 {
    Vec7::from_fn(|i, _| if layer[i] > 0.0 { layer[i].max(eps[i] * h) } else { 0.0 })
}

/// [`step`] with `layer = effective_layer(eps, layer, h)` and `alpha = filter_gain(gamma, h)`
/// computed by the caller (once per step size).
#[inline]
#[allow(clippy::too_many_arguments)]
pub fn step_with_layer(
    st: &mut ObserverState,
    eps: &Vec7,
    layer: &Vec7,
    alpha: &Vec7,
    s: &Vec7,
    a_nom: &Vec7,
    ddq_r: &Vec7,
    h: f64,
) {
    let u = injection(eps, layer, &sigma(s, st));
    st.z += (u - (a_nom - ddq_r)) * h; // Eq. 33
    for i in 0..N {
        st.u_eq[i] += alpha[i] * (u[i] - st.u_eq[i]); // Eq. 35
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Scalar check on ds/dt = a_nom - ddq_r - f with a constant f: u_eq converges to f.
    #[test]
    fn equivalent_control_recovers_constant_disturbance() {
        let f = Vec7::from([0.5, -1.0, 2.0, -2.5, 0.1, -0.1, 0.0]);
        let eps = Vec7::repeat(3.0);
        let layer = Vec7::zeros();
        let gamma = Vec7::repeat(0.02);
        let mut st = ObserverState::default();
        let mut s = Vec7::zeros();
        let h = 1e-3;
        let a_nom = Vec7::repeat(0.3);
        let ddq_r = Vec7::repeat(-0.2);
        for _ in 0..1000 {
            let s0 = s;
            s += (a_nom - ddq_r - f) * h; // exact for held inputs
            step(&mut st, &eps, &layer, &gamma, &s0, &a_nom, &ddq_r, h);
        }
        // Ripple of the filtered injection is about eps h / gamma.
        assert!((st.u_eq - f).abs().max() < 0.1, "u_eq {:?}", st.u_eq);
        assert!(sigma(&s, &st).abs().max() < 2.0 * 3.0 * h);
    }
}

#[cfg(test)]
mod layer_tests {
    use super::*;

    /// With the boundary layer the estimate converges without the period-2 ripple.
    #[test]
    fn boundary_layer_removes_ripple() {
        let f = Vec7::from([0.5, -1.0, 2.0, -2.5, 0.1, -0.1, 0.0]);
        let (eps, gamma, h) = (Vec7::repeat(3.0), Vec7::repeat(0.02), 1e-3);
        let layer = eps * (2.0 * h);
        let mut st = ObserverState::default();
        let mut s = Vec7::zeros();
        let z = Vec7::zeros();
        for _ in 0..1000 {
            let s0 = s;
            s -= f * h;
            step(&mut st, &eps, &layer, &gamma, &s0, &z, &z, h);
        }
        assert!((st.u_eq - f).abs().max() < 1e-6, "u_eq {:?}", st.u_eq);
    }
}
