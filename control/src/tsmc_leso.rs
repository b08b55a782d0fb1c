//! The "existing method" \[9\] (Tran et al.: terminal sliding mode control with a linear extended
//! state observer), in the form implemented here (the paper gives no equations for it):
//!
//! Nonsingular fast terminal sliding surface per joint (e = q - q_d, de = dq - dq_d):
//! `s_t = e + a sig(e)^p + b sig(de)^r`, 1 < r < 2, p > r, `sig(x)^k = |x|^k sign(x)`.
//! Its derivative is `ds_t/dt = de (1 + a p |e|^(p-1)) + b r |de|^(r-1) (ddq - ddq_d)`.
//! Commanded acceleration (no negative power anywhere, hence nonsingular):
//! `ddq_c = ddq_d - sig(de)^(2-r) (1 + a p |e|^(p-1)) / (b r) - ks s_t - kt sig(s_t)^kappa`
//! which gives `ds_t/dt = b r |de|^(r-1) (-ks s_t - kt sig(s_t)^kappa + d - d_hat)`.
//!
//! Linear ESO per joint (bandwidth parametrisation, gains 3w, 3w^2, w^3) on the model-assisted
//! form `ddq = a_nom + d`, `a_nom = D^-1 (T - H dq - G)` from the nominal model and the saturated
//! torque T, so that the extended state x3 estimates the residual acceleration d = -D^-1 F:
//! `dx1 = x2 + 3w (q - x1)`, `dx2 = x3 + a_nom + 3w^2 (q - x1)`, `dx3 = w^3 (q - x1)`.
//!
//! Torque: `T = D (ddq_c - x3) + H dq + G`, i.e. the disturbance estimate in torque units is
//! `F_leso = -D x3` (same sign convention as the observer's F_hat).

use crate::reaching_law::sig;
use hydroarm_model::{Vec7, N};

/// Gains of the terminal sliding surface and reaching of one joint.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TsmcGains {
    pub a: f64,
    pub p: f64,
    pub b: f64,
    pub r: f64,
    pub ks: f64,
    pub kt: f64,
    pub kappa: f64,
}

/// Terminal sliding variable s_t = e + a sig(e)^p + b sig(de)^r (rad).
#[inline]
pub fn surface(g: &TsmcGains, e: f64, de: f64) -> f64 {
    e + g.a * sig(e, g.p) + g.b * sig(de, g.r)
}

/// Commanded acceleration ddq_c (rad/s^2) without the disturbance compensation.
#[inline]
pub fn commanded_acceleration(g: &TsmcGains, ddq_d: f64, e: f64, de: f64) -> f64 {
    let st = surface(g, e, de);
    ddq_d
        - sig(de, 2.0 - g.r) * (1.0 + g.a * g.p * e.abs().powf(g.p - 1.0)) / (g.b * g.r)
        - g.ks * st
        - g.kt * sig(st, g.kappa)
}

/// LESO state: x1 (rad), x2 (rad/s), x3 (rad/s^2) per joint.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct LesoState {
    pub x1: Vec7,
    pub x2: Vec7,
    pub x3: Vec7,
}

/// Advance the LESO over `h` seconds, `substeps` explicit Euler steps, with a_nom held and the
/// position measurement extrapolated inside the step from the sampled (q, dq):
/// `q(t + tau) ~ q + dq tau` (removes most of the bias a held q gives the estimate).
#[inline]
pub fn leso_step(st: &mut LesoState, omega: &Vec7, q: &Vec7, dq: &Vec7, a_nom: &Vec7, h: f64, substeps: usize) {
    let dt = h / substeps as f64;
    for k in 0..substeps {
        let tau = k as f64 * dt;
        for i in 0..N {
            let w = omega[i];
            let eo = q[i] + dq[i] * tau - st.x1[i];
            let d1 = st.x2[i] + 3.0 * w * eo;
            let d2 = st.x3[i] + a_nom[i] + 3.0 * w * w * eo;
            let d3 = w * w * w * eo;
            st.x1[i] += dt * d1;
            st.x2[i] += dt * d2;
            st.x3[i] += dt * d3;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn surface_and_command_are_nonsingular_at_rest() {
        let g = TsmcGains { a: 1.0, p: 2.0, b: 0.133, r: 1.25, ks: 400.0, kt: 20.0, kappa: 0.5 };
        assert_eq!(surface(&g, 0.0, 0.0), 0.0);
        assert_eq!(commanded_acceleration(&g, 0.7, 0.0, 0.0), 0.7);
        for &(e, de) in &[(1e-9, 0.0), (0.0, 1e-9), (-0.3, 2.0), (1e-3, -1e-3)] {
            assert!(commanded_acceleration(&g, 0.0, e, de).is_finite());
        }
    }

    #[test]
    fn leso_estimates_constant_residual_acceleration() {
        // ddq = a_nom + d with d constant: x3 -> d.
        let d = Vec7::from([0.5, -1.0, 2.0, -2.5, 0.1, -0.1, 0.0]);
        let a_nom = Vec7::repeat(0.2);
        let omega = Vec7::repeat(100.0);
        let mut st = LesoState::default();
        let (mut q, mut dq) = (Vec7::zeros(), Vec7::zeros());
        let h = 1e-3;
        for _ in 0..500 {
            let acc = a_nom + d;
            let (q0, dq0) = (q, dq);
            q += dq * h + acc * (0.5 * h * h);
            dq += acc * h;
            leso_step(&mut st, &omega, &q0, &dq0, &a_nom, h, 10);
        }
        assert!((st.x3 - d).abs().max() < 1e-2, "x3 {:?}", st.x3);
    }
}
