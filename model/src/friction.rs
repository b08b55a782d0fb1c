//! Joint friction, Eq. 47: `Ff(dq) = a1 (tanh(b1 dq) - tanh(b2 dq)) + a2 tanh(b3 dq) + a3 dq`.
//!
//! The 21 tanh of one evaluation use [`crate::simd::tanh`], a branch-free
//! `expm1(2|x|) / (expm1(2|x|) + 2)` that the compiler vectorises (libm's tanh is a call per
//! value with the same expm1 inside).

use crate::params::FrictionParams;
use crate::simd::tanh;
use crate::{Vec7, N};

/// Friction torque of one joint (N m) at velocity `dq` (rad/s). Eq. 47.
#[inline]
pub fn joint_friction(a: &[f64; 3], b: &[f64; 3], dq: f64) -> f64 {
    a[0] * (tanh(b[0] * dq) - tanh(b[1] * dq)) + a[1] * tanh(b[2] * dq) + a[2] * dq
}

/// Friction torque of every joint (N m); it opposes motion and enters the plant as
/// `D ddq + H dq + G + Ff = tau`. The same values as [`joint_friction`] per joint.
#[inline]
pub fn friction_torque(p: &FrictionParams, dq: &Vec7) -> Vec7 {
    friction_torque_terms(&FrictionTerms::new(p), dq)
}

/// Eq. 47's coefficients term by term (`b[k][i]` is joint i's `b_{k+1}`, `a` alike), with the
/// joints as the lanes of [`friction_torque_terms`]; part of [`crate::Derived`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct FrictionTerms {
    /// b (s/rad).
    b: [[f64; N]; 3],
    /// a1, a2 (N m), a3 (N m s/rad).
    a: [[f64; N]; 3],
}

impl FrictionTerms {
    #[inline(always)]
    pub(crate) fn new(p: &FrictionParams) -> Self {
        FrictionTerms {
            b: core::array::from_fn(|k| core::array::from_fn(|i| p.b[i][k])),
            a: core::array::from_fn(|k| core::array::from_fn(|i| p.a[i][k])),
        }
    }
}

/// [`friction_torque`] from the coefficients laid out by [`FrictionTerms::new`] (the same
/// operations in the same order, bit for bit).
#[inline]
pub(crate) fn friction_torque_terms(f: &FrictionTerms, dq: &Vec7) -> Vec7 {
    // The 21 tanh in one loop (vectorised), then Eq. 47 per joint. Term by term (t[k][i] is
    // the k-th tanh of joint i), so that the joints are lanes in both loops.
    let mut t = [[0.0; N]; 3];
    for (tk, bk) in t.iter_mut().zip(&f.b) {
        for i in 0..N {
            tk[i] = bk[i] * dq[i];
        }
    }
    for t in t.as_flattened_mut() {
        *t = tanh(*t);
    }
    let a = &f.a;
    Vec7::from_fn(|i, _| a[0][i] * (t[0][i] - t[1][i]) + a[1][i] * t[2][i] + a[2][i] * dq[i])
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

    #[test]
    fn vector_and_joint_forms_agree() {
        let p = paper_friction();
        let dq = Vec7::from([0.3, -2.0, 1e-9, 0.0, -0.05, 3.3, -40.0]);
        let f = friction_torque(&p, &dq);
        for i in 0..N {
            assert_eq!(f[i].to_bits(), joint_friction(&p.a[i], &p.b[i], dq[i]).to_bits());
        }
    }
}
