//! The finiteness checks of every Real a kept fmi2GetReal returns and a kept fmi2SetReal of
//! unbounded inputs accepts: a cheap sufficient test (the sum) and the exact one behind it.

/// Whether every value is finite: [`sum_is_finite`], and where it says no, [`all_finite`].
#[inline(always)]
pub(crate) fn all_finite_fast(x: &[f64]) -> bool {
    sum_is_finite(x) || all_finite(x)
}

/// A sufficient test that every value is finite: their sum (in four lanes) is. A sum with a
/// non-finite term is never finite (inf + finite = inf, inf + -inf = NaN, NaN stays), so
/// `true` means all finite; `false` means some value is not, or the finite ones overflowed,
/// which [`all_finite`] then decides. One add per value, vectorised.
#[inline(always)]
fn sum_is_finite(x: &[f64]) -> bool {
    let mut lanes = [0.0f64; 4];
    let mut blocks = x.chunks_exact(4);
    for b in &mut blocks {
        for (l, v) in lanes.iter_mut().zip(b) {
            *l += v;
        }
    }
    for (l, v) in lanes.iter_mut().zip(blocks.remainder()) {
        *l += v;
    }
    let s = (lanes[0] + lanes[1]) + (lanes[2] + lanes[3]);
    s.is_finite()
}

/// Whether every value is finite, branch-free (x - x is 0 exactly when x is finite, NaN for
/// NaN and +-inf: clippy's eq_op does not know that use): the exact test behind
/// [`sum_is_finite`].
#[inline(never)]
#[allow(clippy::eq_op)]
fn all_finite(x: &[f64]) -> bool {
    x.iter().fold(true, |ok, &x| ok & (x - x == 0.0))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The two-stage test ([`all_finite_fast`]: the lanes' sum, then the exact fold) says "all
    /// finite" exactly when every value is: a non-finite value at any position of lists of
    /// every length up to 19, among finite values whose sum overflows or not.
    #[test]
    fn finiteness_test_is_exact() {
        let check = all_finite_fast;
        for n in 0..20 {
            for fill in [0.5, -3.0, f64::MAX, -f64::MAX, 1e-310] {
                let mut x: Vec<f64> = (0..n).map(|j| if j % 3 == 1 { -fill } else { fill }).collect();
                assert!(check(&x), "n {n} fill {fill}");
                if fill.abs() == f64::MAX && n >= 2 {
                    x.iter_mut().for_each(|v| *v = fill);
                    assert!(!sum_is_finite(&x) && check(&x), "n {n}: overflowing sum of finite values");
                }
                for at in 0..n {
                    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
                        let mut y = x.clone();
                        y[at] = bad;
                        assert!(!sum_is_finite(&y) && !all_finite(&y), "n {n} fill {fill}: {bad} at {at}");
                    }
                }
            }
        }
    }
}
