//! Dense univariate polynomials `p(t) = sum c_k t^k` on a closed interval: derivatives,
//! products, exact definite integrals, real roots and extrema. The septic segments of
//! Sec. 4.1 are polynomials of degree 7, so every S2/S3 integral and every limit check of
//! Sec. 4.2 reduces to these few operations.

/// Highest degree handled (a squared septic is of degree 14).
pub const MAX_DEG: usize = 14;

/// Coefficients c0..c_MAX_DEG (fixed size: no allocation on the GA hot path).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Poly {
    pub c: [f64; MAX_DEG + 1],
}

impl Poly {
    /// Polynomial from its low-order coefficients (the rest are zero).
    pub fn from_coeffs(coeffs: &[f64]) -> Self {
        let mut c = [0.0; MAX_DEG + 1];
        for (k, x) in coeffs.iter().take(MAX_DEG + 1).enumerate() {
            c[k] = *x;
        }
        Poly { c }
    }

    /// Degree bound: index of the highest nonzero coefficient (0 for the zero polynomial).
    pub fn degree(&self) -> usize {
        (0..=MAX_DEG).rev().find(|&k| self.c[k] != 0.0).unwrap_or(0)
    }

    /// `order`-th derivative.
    pub fn derivative(&self, order: usize) -> Self {
        let mut c = [0.0; MAX_DEG + 1];
        for k in order..=MAX_DEG {
            let mut f = 1.0;
            for m in 0..order {
                f *= (k - m) as f64;
            }
            c[k - order] = f * self.c[k];
        }
        Poly { c }
    }

    /// Product; terms above [`MAX_DEG`] are dropped (callers only square degree <= 7).
    pub fn mul(&self, other: &Self) -> Self {
        let mut c = [0.0; MAX_DEG + 1];
        let (da, db) = (self.degree(), other.degree());
        for i in 0..=da {
            for j in 0..=db.min(MAX_DEG - i) {
                c[i + j] += self.c[i] * other.c[j];
            }
        }
        Poly { c }
    }

    /// Value at t (Horner).
    #[inline]
    pub fn eval(&self, t: f64) -> f64 {
        let mut p = 0.0;
        for k in (0..=self.degree()).rev() {
            p = p * t + self.c[k];
        }
        p
    }

    /// Antiderivative evaluated at t (zero at t = 0).
    pub fn antiderivative_at(&self, t: f64) -> f64 {
        let mut p = 0.0;
        for k in (0..=self.degree()).rev() {
            p = p * t + self.c[k] / (k + 1) as f64;
        }
        p * t
    }

    /// Exact `int_a^b p(t) dt`.
    pub fn integral(&self, a: f64, b: f64) -> f64 {
        self.antiderivative_at(b) - self.antiderivative_at(a)
    }

    /// Real roots in the open interval (a, b) where p changes sign, ascending. Found by
    /// bracketing on `samples` equal subintervals and bisection to machine precision; roots
    /// of even multiplicity (no sign change) are not extrema of the antiderivative and are
    /// deliberately skipped.
    pub fn sign_changes(&self, a: f64, b: f64, samples: usize, out: &mut [f64; 64]) -> usize {
        let n = samples.clamp(1, 4096);
        let mut count = 0;
        let mut t0 = a;
        let mut p0 = self.eval(t0);
        for s in 1..=n {
            let t1 = a + (b - a) * s as f64 / n as f64;
            let p1 = self.eval(t1);
            if p1 == 0.0 && s < n && count < out.len() {
                // exact root on an interior sample point (harmless if no sign change).
                out[count] = t1;
                count += 1;
            } else if p0 * p1 < 0.0 && count < out.len() {
                let (mut lo, mut hi, mut plo) = (t0, t1, p0);
                for _ in 0..200 {
                    let mid = 0.5 * (lo + hi);
                    if mid <= lo || mid >= hi {
                        break;
                    }
                    let pm = self.eval(mid);
                    if pm == 0.0 {
                        lo = mid;
                        hi = mid;
                        break;
                    }
                    if (pm < 0.0) == (plo < 0.0) {
                        lo = mid;
                        plo = pm;
                    } else {
                        hi = mid;
                    }
                }
                out[count] = 0.5 * (lo + hi);
                count += 1;
            }
            t0 = t1;
            p0 = p1;
        }
        count
    }

    /// Minimum and maximum of p on [a, b]: endpoints and the sign changes of p'.
    pub fn range_on(&self, a: f64, b: f64) -> (f64, f64) {
        let (pa, pb) = (self.eval(a), self.eval(b));
        let (mut lo, mut hi) = (pa.min(pb), pa.max(pb));
        let mut roots = [0.0; 64];
        let n = self.derivative(1).sign_changes(a, b, 64, &mut roots);
        for &r in &roots[..n] {
            let v = self.eval(r);
            lo = lo.min(v);
            hi = hi.max(v);
        }
        (lo, hi)
    }

    /// `max |p|` on [a, b].
    pub fn max_abs_on(&self, a: f64, b: f64) -> f64 {
        let (lo, hi) = self.range_on(a, b);
        lo.abs().max(hi.abs())
    }

    /// Exact `int_a^b |p(t)| dt`: split at the sign changes of p.
    pub fn integral_abs(&self, a: f64, b: f64) -> f64 {
        let mut roots = [0.0; 64];
        let n = self.sign_changes(a, b, 64, &mut roots);
        let mut total = 0.0;
        let mut t0 = a;
        for &r in roots[..n].iter().chain(core::iter::once(&b)) {
            total += self.integral(t0, r).abs();
            t0 = r;
        }
        total
    }

    /// Exact `int_a^b p(t)^2 dt`.
    pub fn integral_sq(&self, a: f64, b: f64) -> f64 {
        self.mul(self).integral(a, b)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn derivative_and_integral_of_a_cubic() {
        // p = 1 + 2t - 3t^2 + t^3
        let p = Poly::from_coeffs(&[1.0, 2.0, -3.0, 1.0]);
        let d = p.derivative(1);
        assert_eq!(&d.c[..3], &[2.0, -6.0, 3.0]);
        // int_0^2 p = 2 + 4 - 8 + 4 = 2
        assert!((p.integral(0.0, 2.0) - 2.0).abs() < 1e-14);
    }

    #[test]
    fn abs_integral_splits_at_roots() {
        // p = t - 1 on [0, 3]: |.| integral = 1/2 + 2 = 2.5
        let p = Poly::from_coeffs(&[-1.0, 1.0]);
        assert!((p.integral_abs(0.0, 3.0) - 2.5).abs() < 1e-12);
        // p = t^2 - 2 on [0, 2]: roots sqrt 2
        let q = Poly::from_coeffs(&[-2.0, 0.0, 1.0]);
        let r = 2f64.sqrt();
        let want = (2.0 * r - r.powi(3) / 3.0) + (8.0 / 3.0 - 4.0 - (r.powi(3) / 3.0 - 2.0 * r));
        assert!((q.integral_abs(0.0, 2.0) - want).abs() < 1e-12);
    }

    #[test]
    fn range_finds_interior_extrema() {
        // p = t (1 - t) on [0, 1]: max 1/4 at 1/2.
        let p = Poly::from_coeffs(&[0.0, 1.0, -1.0]);
        let (lo, hi) = p.range_on(0.0, 1.0);
        assert!(lo.abs() < 1e-15 && (hi - 0.25).abs() < 1e-15);
    }
}
