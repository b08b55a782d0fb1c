//! Adaptive fuzzy estimator of the sliding mode observer's residual (Eqs. 37-39).
//!
//! One single-input fuzzy system per joint, input x_i = dq_i (rad/s) (the paper reduces the
//! input to the joint velocity because friction, Eq. 47, depends on it only), `NSETS` Gaussian
//! sets `mu_l(x) = exp(-(x - c_l)^2 / (2 w^2))` (Eq. 39, read as the usual Gaussian; the
//! extraction lost the fraction bar), normalised fuzzy basis `xi_l = mu_l / sum_k mu_k`
//! (Eq. 38 with one input), output `F_fuzzy_i = eta_i^T xi(dq_i)` (N m) and adaptive law
//! `d eta_i / dt = -(1/rho_i) s_i xi(dq_i)` (Eq. 37; the minus sign follows from the Lyapunov
//! derivative Eq. 45 with our sign convention `D ds/dt = ... + F_fuzzy - (F - F_hat)`).

use hydroarm_model::{Vec7, N};

/// Number of fuzzy sets per joint.
pub const NSETS: usize = 6;

/// Shape of the fuzzy sets of one joint.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FuzzySets {
    /// Centres c_l (rad/s).
    pub centres: [f64; NSETS],
    /// Width w of every Gaussian (rad/s).
    pub width: f64,
}

impl FuzzySets {
    /// `NSETS` centres evenly spaced over [lo, hi] (rad/s), common width (rad/s).
    pub fn evenly_spaced(lo: f64, hi: f64, width: f64) -> Self {
        let step = (hi - lo) / (NSETS as f64 - 1.0);
        FuzzySets { centres: core::array::from_fn(|l| lo + step * l as f64), width }
    }
}

/// Normalised fuzzy basis xi(x) (Eq. 38), summing to 1 for every finite x. Computed with the
/// largest exponent factored out so that no set underflows to 0/0 far from every centre.
#[inline]
pub fn basis(sets: &FuzzySets, x: f64) -> [f64; NSETS] {
    let a: [f64; NSETS] = core::array::from_fn(|l| {
        let d = (x - sets.centres[l]) / sets.width;
        -0.5 * d * d // log of Eq. 39
    });
    let amax = a.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let mu: [f64; NSETS] = core::array::from_fn(|l| (a[l] - amax).exp());
    let sum: f64 = mu.iter().sum();
    core::array::from_fn(|l| mu[l] / sum)
}

/// The basis of one joint ([`basis`]) with what depends only on its sets computed once. For
/// evenly spaced centres (spacing `step`, `s = step / w`) the memberships relative to the
/// nearest centre m are `mu_(m+k) / mu_m = exp(k s d - k^2 s^2 / 2) = E^k Q_k`,
/// `d = (x - c_m) / w`, `E = exp(s d)`, `Q_k = exp(-k^2 s^2 / 2)`: one `exp` per joint instead
/// of six. Not bit-identical to [`basis`], but more accurate: against an evaluation of
/// Eqs. 38-39 to ~2^-53 the largest relative error of any xi_l at the paper's sets over
/// |x| <= 1.5 rad/s is 45 x 2^-53 (basis: 144 x 2^-53, the rounding of its large exponents; a
/// 200-bit evaluation gives 24 and 76 over |x| <= 0.7 rad/s). Other centres fall back to
/// [`basis`] exactly.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FuzzyBasis {
    sets: FuzzySets,
    /// For evenly spaced increasing centres: s = step / w and Q_k, k = 0..NSETS.
    even: Option<(f64, [f64; NSETS])>,
    /// `s w` (rad/s), the divisor of [`FuzzyBasis::nearest`] (the same product, once).
    sw: f64,
}

impl FuzzyBasis {
    pub fn new(sets: FuzzySets) -> Self {
        let c = &sets.centres;
        let step = (c[NSETS - 1] - c[0]) / (NSETS as f64 - 1.0);
        let tol = 4.0 * f64::EPSILON * c[0].abs().max(c[NSETS - 1].abs());
        let evenly = step > 0.0 && (0..NSETS).all(|l| (c[l] - (c[0] + step * l as f64)).abs() <= tol);
        let even = (evenly && sets.width > 0.0 && sets.width.is_finite()).then(|| {
            let s = step / sets.width;
            (s, core::array::from_fn(|k| (-0.5 * (k * k) as f64 * s * s).exp()))
        });
        let sw = even.map_or(f64::NAN, |(s, _)| s * sets.width);
        FuzzyBasis { sets, even, sw }
    }

    /// Normalised basis xi(x) (Eq. 38), summing to 1 for every finite x.
    #[inline]
    pub fn eval(&self, x: f64) -> [f64; NSETS] {
        match self.nearest(x) {
            Some((m, a)) => self.normalised(m, hydroarm_model::simd::exp(a)),
            None => basis(&self.sets, x),
        }
    }

    /// For evenly spaced centres: the nearest centre m and the exponent `s (x - c_m) / w` of
    /// `E` (see [`FuzzyBasis`]); `None` for other centres.
    #[inline(always)]
    fn nearest(&self, x: f64) -> Option<(usize, f64)> {
        let (s, _) = self.even.as_ref()?;
        let c = &self.sets.centres;
        // Nearest centre (any m is exact in exact arithmetic; the nearest keeps E^k bounded).
        let u = (x - c[0]) / self.sw;
        // m = trunc(u + 0.5) clamped to 0..NSETS-1 (0 for NaN): the count of k = 1..NSETS-1
        // with u + 0.5 >= k, branch-free.
        let v = u + 0.5;
        let mut m = 0;
        for k in 1..NSETS {
            m += (v >= k as f64) as usize;
        }
        Some((m, s * ((x - c[m]) / self.sets.width)))
    }

    /// `mu_(m+k) = E^k Q_|k|` normalised, for `E = exp(s (x - c_m) / w)` (evenly spaced
    /// centres only).
    #[inline(always)]
    fn normalised(&self, m: usize, e: f64) -> [f64; NSETS] {
        let q = match &self.even {
            Some((_, q)) => q,
            None => return [f64::NAN; NSETS],
        };
        // mu_(m+k) / mu_m = E^k Q_k and mu_(m-k) / mu_m = E^-k Q_k, the powers by repeated
        // products, into a row indexed by l - m.
        let mut row = [0.0; 2 * NSETS - 1];
        row[NSETS - 1] = q[0];
        let (e_inv, mut up, mut down) = (1.0 / e, e, 1.0 / e);
        for k in 1..NSETS {
            row[NSETS - 1 + k] = up * q[k];
            row[NSETS - 1 - k] = down * q[k];
            up *= e;
            down *= e_inv;
        }
        // mu_l = row[NSETS - 1 + l - m] (m < NSETS): one bounds check for the six.
        let mu: [f64; NSETS] = row[NSETS - 1 - m..][..NSETS].try_into().unwrap_or([f64::NAN; NSETS]);
        let sum: f64 = mu.iter().sum();
        core::array::from_fn(|l| mu[l] / sum)
    }
}

/// The memberships of every joint with [`FuzzyBasis`] (what [`bases`] computes, see there):
/// the nearest centres and exponents of all joints first, then their seven `exp` in one loop
/// that the compiler vectorises ([`hydroarm_model::simd::exp`]), then the normalised powers per joint.
#[inline]
pub fn bases_with(basis: &[FuzzyBasis; N], dq: &Vec7) -> FuzzyWeights {
    let mut m = [0usize; N];
    // One lane more than joints (an even count, exp(0) in the last): the loop over e is
    // vectorised in pairs without a scalar tail.
    let mut e = [0.0; N + 1];
    let mut even = true;
    for i in 0..N {
        match basis[i].nearest(dq[i]) {
            Some((mi, ai)) => (m[i], e[i]) = (mi, ai),
            None => even = false,
        }
    }
    if !even {
        return core::array::from_fn(|i| basis[i].eval(dq[i]));
    }
    for x in e.iter_mut() {
        *x = hydroarm_model::simd::exp(*x);
    }
    let mut xi = [[0.0; NSETS]; N];
    for i in 0..N {
        xi[i] = basis[i].normalised(m[i], e[i]);
    }
    xi
}

/// Gaussian membership of one set (Eq. 39), in [0, 1].
#[inline]
pub fn membership(centre: f64, width: f64, x: f64) -> f64 {
    let d = (x - centre) / width;
    (-0.5 * d * d).exp()
}

/// Fuzzy weights eta (N m), one row of `NSETS` per joint.
pub type FuzzyWeights = [[f64; NSETS]; N];

/// Fuzzy output per joint `F_fuzzy_i = eta_i^T xi(dq_i)` (N m). Eq. 37
#[inline]
pub fn output(sets: &[FuzzySets; N], eta: &FuzzyWeights, dq: &Vec7) -> Vec7 {
    output_from(eta, &bases(sets, dq))
}

/// The normalised memberships `xi_i(dq_i)` of every joint ([`basis`]): [`output`] and
/// [`weight_rate`] at the same dq share them ([`output_from`], [`weight_rate_from`]).
#[inline]
pub fn bases(sets: &[FuzzySets; N], dq: &Vec7) -> FuzzyWeights {
    core::array::from_fn(|i| basis(&sets[i], dq[i]))
}

/// [`output`] from the memberships `xi = bases(sets, dq)`. Eq. 37
#[inline]
pub fn output_from(eta: &FuzzyWeights, xi: &FuzzyWeights) -> Vec7 {
    Vec7::from_fn(|i, _| (0..NSETS).map(|l| eta[i][l] * xi[i][l]).sum())
}

/// Weight rate `d eta_i / dt = -(1/rho_i) s_i xi(dq_i)` (N m/s). Eq. 37
#[inline]
pub fn weight_rate(sets: &[FuzzySets; N], rho: &Vec7, s: &Vec7, dq: &Vec7) -> FuzzyWeights {
    weight_rate_from(&bases(sets, dq), rho, s)
}

/// [`weight_rate`] from the memberships `xi = bases(sets, dq)`. Eq. 37
#[inline]
pub fn weight_rate_from(xi: &FuzzyWeights, rho: &Vec7, s: &Vec7) -> FuzzyWeights {
    core::array::from_fn(|i| core::array::from_fn(|l| weight_rate_of(xi[i][l], rho[i], s[i])))
}

/// One entry of [`weight_rate_from`]: `-s_i xi_il / rho_i` for the membership `xi_il`, the
/// gain `rho_i` and the sliding variable `s_i` (rad/s). Eq. 37
#[inline(always)]
pub fn weight_rate_of(xi_il: f64, rho_i: f64, s_i: f64) -> f64 {
    -s_i * xi_il / rho_i
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn basis_sums_to_one_everywhere() {
        let sets = FuzzySets::evenly_spaced(-0.5, 0.5, 0.2);
        assert!((sets.centres[0] + 0.5).abs() < 1e-15 && (sets.centres[5] - 0.5).abs() < 1e-15);
        assert!((sets.centres[1] + 0.3).abs() < 1e-15);
        for k in -1000..=1000 {
            let x = k as f64 * 0.01;
            let xi = basis(&sets, x);
            let sum: f64 = xi.iter().sum();
            assert!((sum - 1.0).abs() < 1e-14, "x = {x}: sum {sum}");
            assert!(xi.iter().all(|v| v.is_finite() && *v >= 0.0));
        }
        // Far outside every set (raw memberships underflow): still a partition of unity,
        // all weight on the nearest set.
        let xi = basis(&sets, 1e3);
        assert!((xi[5] - 1.0).abs() < 1e-12);
    }

    #[test]
    fn basis_peaks_at_its_centre() {
        let sets = FuzzySets::evenly_spaced(-0.5, 0.5, 0.2);
        for l in 0..NSETS {
            let xi = basis(&sets, sets.centres[l]);
            let argmax = (0..NSETS).max_by(|&a, &b| xi[a].total_cmp(&xi[b])).unwrap();
            assert_eq!(argmax, l);
            assert!((membership(sets.centres[l], 0.2, sets.centres[l]) - 1.0).abs() < 1e-15);
        }
        // One width away the raw membership is exp(-1/2).
        assert!((membership(0.1, 0.2, 0.3) - (-0.5f64).exp()).abs() < 1e-15);
    }

    /// xi(x) of Eqs. 38-39 to about 2^-53 relative: the exponent differences
    /// `((x - c_m)^2 - (x - c_l)^2) / (2 w^2)` in double-double (exact sums and products by
    /// fma), then `exp(hi) (1 + lo)`.
    fn basis_reference(sets: &FuzzySets, x: f64) -> [f64; NSETS] {
        let two_sum = |a: f64, b: f64| {
            let s = a + b;
            let bb = s - a;
            (s, (a - (s - bb)) + (b - bb))
        };
        let sq = |(h, l): (f64, f64)| {
            let p = h * h;
            two_sum(p, h.mul_add(h, -p) + 2.0 * h * l)
        };
        let u: [(f64, f64); NSETS] = core::array::from_fn(|l| two_sum(x, -sets.centres[l]));
        let m = (0..NSETS).min_by(|&a, &b| u[a].0.abs().total_cmp(&u[b].0.abs())).unwrap();
        let w2 = {
            let p = sets.width * sets.width;
            (2.0 * p, 2.0 * sets.width.mul_add(sets.width, -p))
        };
        let um = sq(u[m]);
        let mu: [f64; NSETS] = core::array::from_fn(|l| {
            let ul = sq(u[l]);
            let (dh, dl) = two_sum(um.0, -ul.0);
            let (dh, dl) = two_sum(dh, dl + (um.1 - ul.1));
            let q1 = dh / w2.0;
            let r = (q1.mul_add(-w2.0, dh) + dl) - q1 * w2.1;
            let (yh, yl) = two_sum(q1, r / w2.0);
            yh.exp() * (1.0 + yl)
        });
        let mut sorted = mu;
        sorted.sort_by(f64::total_cmp);
        let sum: f64 = sorted.iter().sum();
        core::array::from_fn(|l| mu[l] / sum)
    }

    /// FuzzyBasis is at least as accurate as basis against the reference (one span below the
    /// first centre to one above the last), within 8 x 2^-53 relative per unit of exponent (the normalisation alone costs a few),
    /// and falls back to basis bit for bit for uneven centres.
    #[test]
    fn fuzzy_basis_is_accurate() {
        let unit = f64::EPSILON / 2.0;
        for sets in [
            FuzzySets::evenly_spaced(-0.5, 0.5, 0.2),
            FuzzySets::evenly_spaced(-2.0, 3.0, 0.35),
            FuzzySets::evenly_spaced(0.1, 0.2, 0.05),
        ] {
            let fb = FuzzyBasis::new(sets);
            assert!(fb.even.is_some());
            let (lo, span) = (sets.centres[0], sets.centres[5] - sets.centres[0]);
            // Largest relative error in units of 2^-53, and the same per unit of the exponent
            // |ln(xi_l / max xi)| + 1 (the rounding of a large exponent is unavoidable).
            let (mut err_new, mut err_old, mut per_exp) = (0.0f64, 0.0f64, 0.0f64);
            for k in 0..=30_000 {
                let x = lo - span + 3.0 * span * k as f64 / 30_000.0;
                let (r, a, b) = (basis_reference(&sets, x), basis(&sets, x), fb.eval(x));
                let sum: f64 = b.iter().sum();
                assert!((sum - 1.0).abs() < 1e-15, "x = {x}: sum {sum}");
                let rmax = r.iter().copied().fold(0.0, f64::max);
                for l in 0..NSETS {
                    assert!(b[l] > 0.0 && b[l].is_finite(), "x = {x}, set {l}: {}", b[l]);
                    let e = (b[l] - r[l]).abs() / r[l] / unit;
                    err_new = err_new.max(e);
                    err_old = err_old.max((a[l] - r[l]).abs() / r[l] / unit);
                    per_exp = per_exp.max(e / (1.0 + (r[l] / rmax).ln().abs()));
                }
            }
            println!(
                "{:?}: largest relative error / 2^-53: FuzzyBasis {err_new:.1} ({per_exp:.2} per unit of exponent), basis {err_old:.1}",
                sets.centres
            );
            assert!(per_exp <= 8.0 && err_new <= err_old, "{err_new} ({per_exp}) vs {err_old}");
        }
        // Far outside every set: all weight on the nearest one.
        let fb = FuzzyBasis::new(FuzzySets::evenly_spaced(-0.5, 0.5, 0.2));
        assert_eq!(fb.eval(1e3), [0.0, 0.0, 0.0, 0.0, 0.0, 1.0]);
        assert_eq!(fb.eval(-1e3), [1.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
        // Uneven centres: basis itself, bit for bit.
        let uneven = FuzzySets { centres: [-0.5, -0.3, -0.05, 0.1, 0.3, 0.5], width: 0.2 };
        let fb = FuzzyBasis::new(uneven);
        assert!(fb.even.is_none());
        for k in -1000..=1000 {
            let x = k as f64 * 1e-3;
            assert_eq!(fb.eval(x).map(f64::to_bits), basis(&uneven, x).map(f64::to_bits));
        }
    }

    /// The nearest centre by counting is the clamped rounding `(u + 0.5) as i32`, for x swept
    /// over and beyond the sets, at the midpoints between centres (and one ulp either side),
    /// and for infinities and NaN.
    #[test]
    fn nearest_is_the_clamped_rounding() {
        for sets in [FuzzySets::evenly_spaced(-0.5, 0.5, 0.2), FuzzySets::evenly_spaced(-2.0, 3.0, 0.35)] {
            let fb = FuzzyBasis::new(sets);
            let (s, _) = fb.even.unwrap();
            let c = &sets.centres;
            let rounded = |x: f64| {
                let u = (x - c[0]) / (s * sets.width);
                let m = if u >= (NSETS - 1) as f64 {
                    NSETS - 1
                } else if u > 0.0 {
                    (u + 0.5) as i32 as usize
                } else {
                    0
                };
                (m, s * ((x - c[m]) / sets.width))
            };
            let mut xs: Vec<f64> =
                (0..=40_000).map(|k| c[0] - 2.0 + (c[5] - c[0] + 4.0) * k as f64 / 40_000.0).collect();
            for l in 0..NSETS - 1 {
                let mid = 0.5 * (c[l] + c[l + 1]);
                xs.extend([mid, mid.next_up(), mid.next_down(), c[l], c[l].next_up(), c[l].next_down()]);
            }
            xs.extend([
                c[5],
                c[5].next_up(),
                c[5].next_down(),
                f64::INFINITY,
                f64::NEG_INFINITY,
                f64::NAN,
                1e300,
                -1e300,
            ]);
            for x in xs {
                let (got, want) = (fb.nearest(x).unwrap(), rounded(x));
                assert_eq!((got.0, got.1.to_bits()), (want.0, want.1.to_bits()), "x = {x}");
            }
        }
    }

    /// The normalised powers selected set by set, `E^(l-m) Q_(l-m)` or `E^-(m-l) Q_(m-l)`: the
    /// readable form of `normalised` (the reference of the test below).
    fn normalised_by_set(q: &[f64; NSETS], m: usize, e: f64) -> [f64; NSETS] {
        let mut up = [1.0; NSETS];
        let mut down = [1.0; NSETS];
        let e_inv = 1.0 / e;
        for k in 1..NSETS {
            up[k] = up[k - 1] * e;
            down[k] = down[k - 1] * e_inv;
        }
        let mut mu = [0.0; NSETS];
        for l in 0..NSETS {
            mu[l] = if l >= m { up[l - m] * q[l - m] } else { down[m - l] * q[m - l] };
        }
        let sum: f64 = mu.iter().sum();
        core::array::from_fn(|l| mu[l] / sum)
    }

    /// `normalised` (the powers by repeated products, one row indexed by l - m) is the set-by-set selection
    /// bit for bit: along x for three set shapes, and for every m with arbitrary E.
    #[test]
    fn normalised_is_the_set_by_set_selection_bit_for_bit() {
        let bits = |v: [f64; NSETS]| v.map(f64::to_bits);
        for sets in [
            FuzzySets::evenly_spaced(-0.5, 0.5, 0.2),
            FuzzySets::evenly_spaced(-2.0, 3.0, 0.35),
            FuzzySets::evenly_spaced(0.1, 0.2, 0.05),
        ] {
            let fb = FuzzyBasis::new(sets);
            let q = fb.even.unwrap().1;
            let (lo, span) = (sets.centres[0], sets.centres[5] - sets.centres[0]);
            for k in 0..=30_000 {
                let x = lo - span + 3.0 * span * k as f64 / 30_000.0;
                let (m, a) = fb.nearest(x).unwrap();
                let e = hydroarm_model::simd::exp(a);
                assert_eq!(bits(fb.normalised(m, e)), bits(normalised_by_set(&q, m, e)), "x = {x}");
            }
            for m in 0..NSETS {
                for k in -2000..=2000 {
                    let e = (k as f64 * 1e-3).exp();
                    assert_eq!(bits(fb.normalised(m, e)), bits(normalised_by_set(&q, m, e)), "m = {m}, E = {e}");
                }
            }
        }
    }

    #[test]
    fn adaptation_moves_output_against_s() {
        let sets = [FuzzySets::evenly_spaced(-0.5, 0.5, 0.2); N];
        let eta: FuzzyWeights = [[0.0; NSETS]; N];
        let dq = Vec7::repeat(0.1);
        assert_eq!(output(&sets, &eta, &dq), Vec7::zeros());
        let s = Vec7::from([1.0, -1.0, 0.0, 2.0, -2.0, 0.5, 0.0]);
        let rate = weight_rate(&sets, &Vec7::repeat(0.5), &s, &dq);
        let mut eta2 = eta;
        for i in 0..N {
            for l in 0..NSETS {
                eta2[i][l] += 0.1 * rate[i][l];
            }
        }
        let f = output(&sets, &eta2, &dq);
        for i in 0..N {
            // d F_fuzzy = -(h/rho) s |xi|^2: opposite sign to s.
            assert!(f[i] * s[i] <= 0.0);
            if s[i] != 0.0 {
                assert!(f[i] != 0.0);
            }
        }
    }
}
