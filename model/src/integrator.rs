//! Fixed-step explicit integrators for the second-order system `dq/dt = v`, `dv/dt = f(q, v)`,
//! with (q, v) in joint space: the Runge-Kutta-Nystrom method of order 4 that the plant uses,
//! and classical RK4 (the reference it is compared with).

use crate::Vec7;

/// One classical RK4 step of size `h` (s) from (q, dq), applied to the first-order system
/// (q, dq). `accel(q, dq)` returns ddq; its error aborts the step (the caller keeps its state).
#[inline]
pub fn rk4_step<E>(
    q: &Vec7,
    dq: &Vec7,
    h: f64,
    mut accel: impl FnMut(&Vec7, &Vec7) -> Result<Vec7, E>,
) -> Result<(Vec7, Vec7), E> {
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

/// Where an evaluation of [`rkn4_step`] is relative to the others of its step.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Position {
    /// A position evaluated once (stages 1 and 4).
    Once,
    /// A position the next evaluation shares (stage 2): keep what depends on q only.
    Shared,
    /// The position of the evaluation before (stage 3).
    Again,
}

/// One step of size `h` (s) from (q, dq) of the Runge-Kutta-Nystrom method of order 4 for
/// `ddq = f(q, dq)` (Nystrom 1925; E. Kreyszig, *Advanced Engineering Mathematics*, Sec. 21.3):
///
/// ```text
/// f1 = f(q, v)
/// f2 = f(q + h/2 v + h^2/8 f1, v + h/2 f1)
/// f3 = f(q + h/2 v + h^2/8 f1, v + h/2 f2)
/// f4 = f(q + h v + h^2/2 f3,   v + h f3)
/// q+ = q + h v + h^2/6 (f1 + f2 + f3),   v+ = v + h/6 (f1 + 2 f2 + 2 f3 + f4)
/// ```
///
/// Fourth order like RK4, with the same velocity stages and weights; RK4 on (q, v) has the same
/// q+ but evaluates stage 2 at q + h/2 v and stage 3 at q + h/2 v + h^2/4 f1. Here stages 2 and 3
/// share one position, so `accel(position, q, dq)` (which returns ddq) is told
/// ([`Position`]) when it may keep what depends on q only and use it once more. Its error
/// aborts the step (the caller keeps its state).
#[inline]
pub fn rkn4_step<E>(
    q: &Vec7,
    dq: &Vec7,
    h: f64,
    mut accel: impl FnMut(Position, &Vec7, &Vec7) -> Result<Vec7, E>,
) -> Result<(Vec7, Vec7), E> {
    let (hh, h2) = (0.5 * h, h * h);
    let f1 = accel(Position::Once, q, dq)?;
    let q2 = q + dq * hh + f1 * (h2 / 8.0);
    let f2 = accel(Position::Shared, &q2, &(dq + f1 * hh))?;
    let f3 = accel(Position::Again, &q2, &(dq + f2 * hh))?;
    let q4 = q + dq * h + f3 * (0.5 * h2);
    let f4 = accel(Position::Once, &q4, &(dq + f3 * h))?;
    let qn = q + dq * h + (f1 + f2 + f3) * (h2 / 6.0);
    let vn = dq + (f1 + f2 * 2.0 + f3 * 2.0 + f4) * (h / 6.0);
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

    /// Global error after 1 s and its order from h = 0.01 vs 0.005 s, for a method `step`.
    fn order_of(step: impl Fn(&Vec7, &Vec7, f64) -> (Vec7, Vec7), exact: (f64, f64)) -> f64 {
        let run = |h: f64| {
            let n = (1.0 / h).round() as usize;
            let (mut q, mut v) = (Vec7::repeat(1.0), Vec7::zeros());
            for _ in 0..n {
                (q, v) = step(&q, &v, h);
            }
            (q[0] - exact.0).abs() + (v[0] - exact.1).abs()
        };
        (run(0.01) / run(0.005)).log2()
    }

    /// RKN4 is fourth order on the oscillator and on a damped one (f depends on v, where a
    /// Nystrom method for f(q) alone would drop to lower order); stages 2 and 3 share q.
    #[test]
    fn rkn4_is_fourth_order_also_with_velocity_dependence() {
        let (w, z) = (2.0f64, 0.3f64);
        let wd = w * (1.0 - z * z).sqrt();
        // q(t) = e^(-z w t) (cos wd t + z w / wd sin wd t) from q = 1, v = 0.
        let q1 = (-z * w).exp() * (wd.cos() + z * w / wd * wd.sin());
        let v1 = -(-z * w).exp() * (w * w / wd) * wd.sin();
        for (zeta, exact) in [(0.0, ((2.0f64).cos(), -2.0 * 2.0f64.sin())), (z, (q1, v1))] {
            let step = |q: &Vec7, v: &Vec7, h: f64| {
                // The positions as told: stage 3 at stage 2's, which it is told to keep.
                let mut seen = Vec::new();
                let mut kept = None;
                let r = rkn4_step::<()>(q, v, h, |at, q, v| {
                    seen.push(at);
                    match at {
                        Position::Shared => kept = Some(*q),
                        Position::Again => assert_eq!(Some(*q), kept),
                        Position::Once => {}
                    }
                    Ok(-q * (w * w) - v * (2.0 * zeta * w))
                })
                .unwrap();
                assert_eq!(seen, [Position::Once, Position::Shared, Position::Again, Position::Once]);
                r
            };
            let order = order_of(step, exact);
            assert!((order - 4.0).abs() < 0.2, "zeta {zeta}: order {order}");
        }
    }

    /// Both methods on a nonlinear, velocity-dependent problem (a pendulum with linear and cubic drag)
    /// converge to the same solution at fourth order: RKN4 at h against RK4 at h / 16.
    #[test]
    fn rkn4_matches_rk4_on_a_nonlinear_problem() {
        let f = |q: &Vec7, v: &Vec7| {
            Vec7::from_fn(|i, _| -9.81 * q[i].sin() - 0.4 * v[i] - 0.2 * v[i].powi(3) + 0.1 * i as f64)
        };
        let run_rkn = |h: f64, n: usize| {
            let (mut q, mut v) = (Vec7::repeat(1.2), Vec7::repeat(-0.5));
            for _ in 0..n {
                (q, v) = rkn4_step::<()>(&q, &v, h, |_, q, v| Ok(f(q, v))).unwrap();
            }
            (q, v)
        };
        let run_rk4 = |h: f64, n: usize| {
            let (mut q, mut v) = (Vec7::repeat(1.2), Vec7::repeat(-0.5));
            for _ in 0..n {
                (q, v) = rk4_step::<()>(&q, &v, h, |q, v| Ok(f(q, v))).unwrap();
            }
            (q, v)
        };
        let (qr, vr) = run_rk4(1e-3 / 16.0, 32_000);
        let err = |(q, v): (Vec7, Vec7)| (q - qr).abs().max() + (v - vr).abs().max();
        let (e1, e2) = (err(run_rkn(1e-2, 200)), err(run_rkn(5e-3, 400)));
        let order = (e1 / e2).log2();
        assert!((order - 4.0).abs() < 0.3, "order {order} ({e1:e}, {e2:e})");
        // and RK4 itself at 5 ms is no closer than RKN4 by more than a factor 4
        let e_rk4 = err(run_rk4(5e-3, 400));
        assert!(e2 < 4.0 * e_rk4 && e_rk4 < 4.0 * e2, "RKN4 {e2:e}, RK4 {e_rk4:e}");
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
