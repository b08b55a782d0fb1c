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

/// Every entry of `a` finite and every entry of `b` within `f64::MAX / scale` in magnitude (to
/// within one rounding; `scale` finite and > 0): `x * scale` overflows to an infinity exactly
/// beyond that bound, so the test is [`all_finite`]'s on `a` and the scaled `b`, summed together
/// and compared once. The plant's physical-range test of a state (finite angles, bounded
/// rates), at the cost of its finiteness test.
#[inline(always)]
#[allow(clippy::eq_op)]
pub fn all_finite_and_within(a: &[f64], b: &[f64], scale: f64) -> bool {
    let mut s = Pair::ZERO;
    let mut r = 0.0;
    let (pairs, rest) = a.as_chunks::<2>();
    for p in pairs {
        let p = Pair::new(p[0], p[1]);
        s += p - p;
    }
    for &x in rest {
        r += x - x;
    }
    let (pairs, rest) = b.as_chunks::<2>();
    for p in pairs {
        let p = Pair::new(p[0], p[1]) * scale;
        s += p - p;
    }
    for &x in rest {
        let x = x * scale;
        r += x - x;
    }
    s.sum() + r == 0.0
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

    /// all_finite_and_within is "every a finite, every |b| <= bound" (bound = MAX / scale) for
    /// specials in any position, values two ulps inside and beyond the bound included.
    #[test]
    fn all_finite_and_within_is_every_entry_checked() {
        for bound in [1.0, 1e3, 3.5] {
            let scale = f64::MAX / bound;
            // Two ulps inside and beyond the bound (at it, the rounding of the scale decides).
            let (inside, beyond) = (f64::from_bits(bound.to_bits() - 2), f64::from_bits(bound.to_bits() + 2));
            let specials = [0.0, -0.0, 1e-3, -inside, inside, beyond, -beyond, f64::INFINITY, f64::NAN, 5e-324, 1e300];
            for (i, &x) in specials.iter().enumerate() {
                for &y in &specials[i..] {
                    let a = [0.5, x, -0.25];
                    let b = [0.0, y, x, 0.1, -0.2, 0.3, y];
                    let want = a.iter().all(|v| v.is_finite()) && b.iter().all(|v| v.abs() <= bound);
                    assert_eq!(all_finite_and_within(&a, &b, scale), want, "{a:?} {b:?} within {bound}");
                    let (a, b) = (b, a);
                    let want = a.iter().all(|v| v.is_finite()) && b.iter().all(|v| v.abs() <= bound);
                    assert_eq!(all_finite_and_within(&a, &b, scale), want, "{a:?} {b:?} within {bound}");
                }
            }
        }
    }
}
