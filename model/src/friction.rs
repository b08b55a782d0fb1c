//! Joint friction, Eq. 47: `Ff(dq) = a1 (tanh(b1 dq) - tanh(b2 dq)) + a2 tanh(b3 dq) + a3 dq`.

use crate::params::FrictionParams;
use crate::{Vec7, N};

/// Friction torque of one joint (N m) at velocity `dq` (rad/s). Eq. 47.
#[inline]
pub fn joint_friction(a: &[f64; 3], b: &[f64; 3], dq: f64) -> f64 {
    a[0] * ((b[0] * dq).tanh() - (b[1] * dq).tanh()) + a[1] * (b[2] * dq).tanh() + a[2] * dq
}

/// Friction torque of every joint (N m); it opposes motion and enters the plant as
/// `D ddq + H dq + G + Ff = tau`.
#[inline]
pub fn friction_torque(p: &FrictionParams, dq: &Vec7) -> Vec7 {
    Vec7::from_fn(|i, _| joint_friction(&p.a[i], &p.b[i], dq[i]))
}

/// Friction power dq . Ff (W); non-negative for the paper's coefficients.
pub fn dissipated_power(p: &FrictionParams, dq: &Vec7) -> f64 {
    let _ = N;
    dq.dot(&friction_torque(p, dq))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::paper_friction;

    #[test]
    fn friction_is_odd_and_dissipative() {
        let p = paper_friction();
        for k in -200..=200 {
            let v = k as f64 * 0.02;
            for i in 0..N {
                let f = joint_friction(&p.a[i], &p.b[i], v);
                assert!((f + joint_friction(&p.a[i], &p.b[i], -v)).abs() < 1e-15);
                assert!(f * v >= 0.0, "joint {i} v {v} f {f}");
            }
        }
    }
}
