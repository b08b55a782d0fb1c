//! Sliding variable of Sec. 5 (Eq. 31) and the reference velocity/acceleration it defines.
//!
//! Tracking error `e = q - q_d` (Eq. 30), `s = de + C e` (Eq. 31), rewritten as `s = dq - dq_r`
//! with the reference velocity `dq_r = dq_d - C e` and reference acceleration
//! `ddq_r = ddq_d - C de` (Sec. 5.1). C is diagonal (1/s), one entry per joint.

use hydroarm_model::Vec7;

/// Tracking error, its rate, the sliding variable and the reference motion at one instant.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SlidingState {
    /// e = q - q_d (rad). Eq. 30
    pub e: Vec7,
    /// de = dq - dq_d (rad/s).
    pub de: Vec7,
    /// s = de + C e (rad/s). Eq. 31
    pub s: Vec7,
    /// dq_r = dq_d - C e (rad/s).
    pub dq_r: Vec7,
    /// ddq_r = ddq_d - C de (rad/s^2).
    pub ddq_r: Vec7,
}

/// Sliding state from measured (q, dq), desired (q_d, dq_d, ddq_d) and the diagonal of C (1/s).
#[inline]
pub fn sliding_state(c: &Vec7, q: &Vec7, dq: &Vec7, q_d: &Vec7, dq_d: &Vec7, ddq_d: &Vec7) -> SlidingState {
    let e = q - q_d; // Eq. 30
    let de = dq - dq_d;
    let ce = c.component_mul(&e);
    SlidingState {
        e,
        de,
        s: de + ce, // Eq. 31
        dq_r: dq_d - ce,
        ddq_r: ddq_d - c.component_mul(&de),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn s_equals_dq_minus_dq_r() {
        let c = Vec7::from([20.0, 10.0, 5.0, 1.0, 2.0, 3.0, 4.0]);
        let q = Vec7::from_fn(|i, _| 0.1 * i as f64);
        let dq = Vec7::from_fn(|i, _| -0.05 * i as f64 + 0.3);
        let q_d = Vec7::from_fn(|i, _| 0.11 * i as f64 - 0.01);
        let dq_d = Vec7::repeat(0.2);
        let ddq_d = Vec7::repeat(-0.7);
        let st = sliding_state(&c, &q, &dq, &q_d, &dq_d, &ddq_d);
        assert!((st.s - (dq - st.dq_r)).abs().max() < 1e-15);
        assert!((st.e - (q - q_d)).abs().max() < 1e-15);
        assert!((st.ddq_r - (ddq_d - c.component_mul(&(dq - dq_d)))).abs().max() < 1e-15);
        let zero = sliding_state(&c, &q_d, &dq_d, &q_d, &dq_d, &ddq_d);
        assert_eq!(zero.s, Vec7::zeros());
        assert_eq!(zero.dq_r, dq_d);
    }
}
