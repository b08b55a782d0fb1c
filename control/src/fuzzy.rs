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
        FuzzySets {
            centres: core::array::from_fn(|l| lo + step * l as f64),
            width,
        }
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
    core::array::from_fn(|i| core::array::from_fn(|l| -s[i] * xi[i][l] / rho[i]))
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
