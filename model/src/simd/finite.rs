//! Finiteness of a whole vector in one test (the plant's and the controller's check of every
//! step).

use super::Pair;

/// Every entry finite: `x - x` is +0 for a finite x and NaN otherwise (inf - inf, NaN - NaN),
/// so the sum of the `x - x` is 0 exactly when every entry is finite (a sum with a NaN term is
/// NaN; +0 + +0 = +0). Summed in two lanes (pairs of entries, one SSE2 [`Pair`]) and compared
/// once, so that the caller's test is one branch, not one per lane pair. The plant's and the
/// controller's finiteness checks of every step.
#[inline(always)]
#[allow(clippy::eq_op)]
pub fn all_finite(v: &[f64]) -> bool {
    let (pairs, rest) = v.as_chunks::<2>();
    let mut s = Pair::ZERO;
    for p in pairs {
        let p = Pair::new(p[0], p[1]);
        s += p - p;
    }
    let mut r = 0.0;
    for &x in rest {
        r += x - x;
    }
    s.sum() + r == 0.0
}

/// Every entry within `bound` in magnitude (`|x| <= bound`; NaN never is): the plant's
/// physical-range test of the joint rates, which is also their finiteness test for a finite
/// `bound`. Compared lane by lane without branches, one test for the caller.
#[inline(always)]
pub fn all_within(v: &[f64], bound: f64) -> bool {
    let mut ok = true;
    for &x in v {
        ok &= x.abs() <= bound;
    }
    ok
}

#[cfg(test)]
mod tests {
    use super::*;

    /// all_finite is "every entry is_finite" for every mix of special values in any position.
    #[test]
    fn all_finite_is_every_entry_finite() {
        let specials = [
            0.0,
            -0.0,
            1.0,
            -3.5e300,
            f64::MAX,
            f64::MIN,
            f64::MIN_POSITIVE,
            5e-324,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
        ];
        for n in [1, 2, 7, 14] {
            for (k, &a) in specials.iter().enumerate() {
                for &b in &specials[k..] {
                    for pos in 0..n {
                        let mut v: Vec<f64> = (0..n).map(|i| 0.25 * i as f64 - 1.0).collect();
                        v[pos] = a;
                        v[(pos + 3) % n] = b;
                        assert_eq!(all_finite(&v), v.iter().all(|x| x.is_finite()), "{v:?}");
                    }
                }
            }
        }
        assert!(all_finite(&[f64::MAX; 7]) && all_finite(&[]));
    }

    /// all_within is "every |x| <= bound" with NaN outside, for specials in any position.
    #[test]
    fn all_within_is_every_magnitude_within() {
        let specials = [0.0, -0.0, 1.0, -1.0, 2.0, -2.0, f64::INFINITY, f64::NEG_INFINITY, f64::NAN, 5e-324];
        for bound in [1.0, 2.0, f64::INFINITY] {
            for (i, &a) in specials.iter().enumerate() {
                for &b in &specials[i..] {
                    let v = [0.5, a, -0.25, b, 0.0, 1.0, a];
                    let want = v.iter().all(|x| x.abs() <= bound);
                    assert_eq!(all_within(&v, bound), want, "{v:?} within {bound}");
                }
            }
        }
    }
}
