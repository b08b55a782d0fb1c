//! The four objectives of Sec. 4.2 (Eqs. 26-28) and their weighted sum (Eq. 29).
//!
//! The PDF-to-text conversion lost the operator under the integrals of S2/S3 and the
//! determinant bars in S4; what survives reads
//! `S2 = sum_k int_0^{sum t_k} jerk_ik(t) dt / sum t_k`, `S3` likewise with the acceleration,
//! `S4 = 1 / max{u = 0.01, (1/sum t_k) int J(q) J(q)^T dt}`.
//! [`Measure`] and [`SingularityMeasure`] name the candidate readings; the defaults
//! ([`Definitions::default`]) are the ones documented in planning/README.md.

use crate::poly::Poly;
use hydroarm_model::kinematics::jacobian;
use hydroarm_model::trajectory::{Septic, Trajectory};
use hydroarm_model::{Model, Vec7, N};
use serde::{Deserialize, Serialize};

/// Weights (w1..w4) of Eq. 29; paper: (0.3, 0.2, 0.2, 0.2).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Weights(pub [f64; 4]);

impl Default for Weights {
    fn default() -> Self {
        Weights([0.3, 0.2, 0.2, 0.2])
    }
}

/// How the per-joint jerk (S2) or acceleration (S3) enters the time average.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Measure {
    /// `(1/T) sum_i sum_k int |x_ik| dt` (rad/s^3 or rad/s^2): mean absolute value, summed
    /// over joints.
    MeanAbs,
    /// `(1/T) sum_i sum_k int x_ik^2 dt`: mean square, summed over joints.
    MeanSquare,
    /// `sum_i sqrt((1/T) sum_k int x_ik^2 dt)`: RMS per joint, summed over joints.
    RmsSum,
    /// `sqrt((1/T) sum_i sum_k int x_ik^2 dt)`: RMS of the joint vector norm.
    RmsNorm,
}

/// How J J^T enters S4 (Eq. 28).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum SingularityMeasure {
    /// Yoshikawa manipulability `sqrt(det(J J^T))` (m^3 for the 6x7 geometric Jacobian).
    SqrtDet,
    /// `det(J J^T)` without the square root.
    Det,
}

/// The reading of Eqs. 26-28 in use.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Definitions {
    pub jerk: Measure,
    pub accel: Measure,
    pub singularity: SingularityMeasure,
    /// Singularity threshold u of Eq. 28 (paper: 0.01).
    pub u: f64,
    /// Gauss-Legendre nodes per segment for the (non-polynomial) S4 integrand.
    pub s4_nodes: usize,
}

impl Default for Definitions {
    fn default() -> Self {
        Definitions {
            jerk: Measure::MeanAbs,
            accel: Measure::MeanAbs,
            singularity: SingularityMeasure::SqrtDet,
            u: 0.01,
            s4_nodes: 24,
        }
    }
}

/// Objective values of one trajectory.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Objectives {
    /// Total time (s), Eq. 26.
    pub s1: f64,
    /// Smoothness (jerk), Eq. 27.
    pub s2: f64,
    /// "Energy" (acceleration), Eq. 27.
    pub s3: f64,
    /// Singularity avoidance, Eq. 28.
    pub s4: f64,
    /// Weighted sum, Eq. 29.
    pub f: f64,
}

impl Objectives {
    pub fn new(s: [f64; 4], w: &Weights) -> Self {
        let f = w.0.iter().zip(s.iter()).map(|(a, b)| a * b).sum();
        Objectives { s1: s[0], s2: s[1], s3: s[2], s4: s[3], f }
    }
}

/// Polynomial of one septic segment (coefficients c0..c7 in local time).
#[inline]
pub fn septic_poly(s: &Septic) -> Poly {
    Poly::from_coeffs(&s.c)
}

/// Per-joint `int |p^(order)| dt` and `int (p^(order))^2 dt` over every segment of a
/// trajectory, exact (polynomial integration, roots for |.|).
pub fn derivative_integrals(tr: &Trajectory, order: usize) -> ([f64; N], [f64; N]) {
    let mut abs = [0.0; N];
    let mut sq = [0.0; N];
    for seg in &tr.segments {
        for j in 0..N {
            let p = septic_poly(&seg[j]).derivative(order);
            let t = seg[j].duration;
            abs[j] += p.integral_abs(0.0, t);
            sq[j] += p.integral_sq(0.0, t);
        }
    }
    (abs, sq)
}

/// Combine per-joint integrals into S2 or S3 (Eq. 27) for total time `total` (s).
pub fn combine(measure: Measure, abs: &[f64; N], sq: &[f64; N], total: f64) -> f64 {
    match measure {
        Measure::MeanAbs => abs.iter().sum::<f64>() / total,
        Measure::MeanSquare => sq.iter().sum::<f64>() / total,
        Measure::RmsSum => sq.iter().map(|x| (x / total).sqrt()).sum(),
        Measure::RmsNorm => (sq.iter().sum::<f64>() / total).sqrt(),
    }
}

/// Singularity integrand at q: `sqrt(det(J J^T))` or `det(J J^T)` (Eq. 28).
pub fn singularity_integrand(model: &Model, q: &Vec7, m: SingularityMeasure) -> f64 {
    let j = jacobian(model, q);
    let d = (j * j.transpose()).determinant().max(0.0);
    match m {
        SingularityMeasure::SqrtDet => d.sqrt(),
        SingularityMeasure::Det => d,
    }
}

/// Gauss-Legendre nodes and weights on [-1, 1] (Newton on P_n, exact for degree 2n-1).
pub fn gauss_legendre(n: usize) -> Vec<(f64, f64)> {
    let n = n.max(1);
    let mut out = Vec::with_capacity(n);
    for i in 0..n {
        let mut x = (core::f64::consts::PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
        let mut dp = 1.0;
        for _ in 0..100 {
            let (mut p0, mut p1) = (1.0, x);
            for k in 2..=n {
                let p2 = ((2 * k - 1) as f64 * x * p1 - (k - 1) as f64 * p0) / k as f64;
                p0 = p1;
                p1 = p2;
            }
            let pn = if n == 1 { x } else { p1 };
            let pm1 = if n == 1 { 1.0 } else { p0 };
            dp = n as f64 * (x * pn - pm1) / (x * x - 1.0);
            let dx = pn / dp;
            x -= dx;
            if dx.abs() < 1e-15 {
                break;
            }
        }
        out.push((x, 2.0 / ((1.0 - x * x) * dp * dp)));
    }
    out
}

/// `int_0^{T_k} w(q(t)) dt` of every segment by Gauss-Legendre quadrature (Eq. 28 integrand).
pub fn singularity_segment_integrals(model: &Model, tr: &Trajectory, defs: &Definitions) -> Vec<f64> {
    let gl = gauss_legendre(defs.s4_nodes);
    tr.segments
        .iter()
        .map(|seg| {
            let t = seg[0].duration;
            gl.iter()
                .map(|&(x, w)| {
                    let tl = 0.5 * t * (x + 1.0);
                    let q = Vec7::from_fn(|j, _| seg[j].eval(tl)[0]);
                    0.5 * t * w * singularity_integrand(model, &q, defs.singularity)
                })
                .sum()
        })
        .collect()
}

/// S4 (Eq. 28) from the segment integrals and the total time (s).
pub fn s4_from_integrals(seg_integrals: &[f64], total: f64, u: f64) -> f64 {
    1.0 / u.max(seg_integrals.iter().sum::<f64>() / total)
}

/// S1..S4 and f of a trajectory (direct evaluation: exact polynomial integrals for S2/S3,
/// Gauss-Legendre for S4).
pub fn evaluate(model: &Model, tr: &Trajectory, defs: &Definitions, w: &Weights) -> Objectives {
    let total = tr.duration();
    let (ja, js) = derivative_integrals(tr, 3);
    let (aa, as_) = derivative_integrals(tr, 2);
    let s2 = combine(defs.jerk, &ja, &js, total);
    let s3 = combine(defs.accel, &aa, &as_, total);
    let s4 = s4_from_integrals(&singularity_segment_integrals(model, tr, defs), total, defs.u);
    Objectives::new([total, s2, s3, s4], w)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gauss_legendre_is_exact_for_degree_2n_minus_1() {
        let gl = gauss_legendre(5);
        // int_-1^1 x^8 = 2/9, int x^9 = 0
        let i8: f64 = gl.iter().map(|(x, w)| w * x.powi(8)).sum();
        let i9: f64 = gl.iter().map(|(x, w)| w * x.powi(9)).sum();
        assert!((i8 - 2.0 / 9.0).abs() < 1e-14 && i9.abs() < 1e-14);
        let wsum: f64 = gl.iter().map(|(_, w)| w).sum();
        assert!((wsum - 2.0).abs() < 1e-14);
    }
}
