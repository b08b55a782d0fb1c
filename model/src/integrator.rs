//! Fixed-step explicit Runge-Kutta 4 for the second-order system `dq/dt = v`,
//! `dv/dt = f(q, v)`, with (q, v) in joint space.

use crate::Vec7;

/// One classical RK4 step of size `h` (s) from (q, dq). `accel(q, dq)` returns ddq; its error
/// aborts the step (the caller keeps its state).
#[inline]
pub fn rk4_step<E>(q: &Vec7, dq: &Vec7, h: f64, mut accel: impl FnMut(&Vec7, &Vec7) -> Result<Vec7, E>) -> Result<(Vec7, Vec7), E> {
    let k1v = accel(q, dq)?;
    let k1q = *dq;
    let q2 = q + k1q * (0.5 * h);
    let v2 = dq + k1v * (0.5 * h);
    let k2v = accel(&q2, &v2)?;
    let q3 = q + v2 * (0.5 * h);
    let v3 = dq + k2v * (0.5 * h);
    let k3v = accel(&q3, &v3)?;
    let q4 = q + v3 * h;
    let v4 = dq + k3v * h;
    let k4v = accel(&q4, &v4)?;
    let qn = q + (k1q + v2 * 2.0 + v3 * 2.0 + v4) * (h / 6.0);
    let vn = dq + (k1v + k2v * 2.0 + k3v * 2.0 + k4v) * (h / 6.0);
    Ok((qn, vn))
}

/// Number of equal sub-steps no larger than `h_max` covering `h` (at least 1):
/// `ceil(h / h_max - 1e-9)`, so a step equal to a multiple of h_max (up to round-off) is not
/// split once more.
#[inline]
pub fn substeps(h: f64, h_max: f64) -> usize {
    ((h / h_max - 1e-9).ceil() as usize).max(1)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Harmonic oscillator: RK4's global error is fourth order in h.
    #[test]
    fn rk4_is_fourth_order_on_an_oscillator() {
        let run = |h: f64| {
            let n = (1.0 / h).round() as usize;
            let (mut q, mut v) = (Vec7::repeat(1.0), Vec7::zeros());
            for _ in 0..n {
                (q, v) = rk4_step::<()>(&q, &v, h, |q, _| Ok(-q * 4.0)).unwrap();
            }
            (q[0] - 2.0f64.cos()).abs() + (v[0] + 2.0 * 2.0f64.sin()).abs()
        };
        let (e1, e2) = (run(0.01), run(0.005));
        let order = (e1 / e2).log2();
        assert!((order - 4.0).abs() < 0.2, "order {order} ({e1:e}, {e2:e})");
    }

    #[test]
    fn substep_count() {
        assert_eq!(substeps(1e-3, 5e-4), 2);
        assert_eq!(substeps(5e-4, 5e-4), 1);
        assert_eq!(substeps(5.000001e-4, 5e-4), 2);
        assert_eq!(substeps(1e-6, 5e-4), 1);
        assert_eq!(substeps(0.02, 5e-4), 40);
        assert_eq!(substeps(3.0 * 0.1, 0.1), 3);
    }
}
