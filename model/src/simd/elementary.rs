//! Branch-free `exp` and `tanh` that the compiler vectorises when they are applied in a plain
//! loop over several arguments (libm is one call per value): the seven fuzzy memberships of
//! the controller and the 21 tanh of the friction of Eq. 47.
//!
//! Both rest on one kernel: `u = k ln2 + r` (k = round(u / ln2), Cody-Waite two-part ln2,
//! |r| <= ln2 / 2), `expm1(r) = r + r^2 P(r)` with the Taylor series to r^13 (truncation below
//! 2e-17 relative), and 2^k built from its exponent bits.

const INV_LN2: f64 = core::f64::consts::LOG2_E;
// ln2 in two parts (fdlibm): k * LN2_HI is exact for |k| < 2^20. Printed as fdlibm has them.
#[allow(clippy::excessive_precision)]
const LN2_HI: f64 = 6.93147180369123816490e-01;
#[allow(clippy::excessive_precision)]
const LN2_LO: f64 = 1.90821492927058770002e-10;
// 1.5 * 2^52: adding it rounds to an integer, which then sits in the low mantissa bits.
const ROUND: f64 = 6755399441055744.0;

/// `u = k ln2 + r`: returns (`k + ROUND`, whose low mantissa bits hold the integer k, and r).
#[inline(always)]
fn reduce(u: f64) -> (f64, f64) {
    let kr = u * INV_LN2 + ROUND;
    let k = kr - ROUND;
    (kr, (u - k * LN2_HI) - k * LN2_LO)
}

/// expm1(r) for |r| <= ln2 / 2: `r + r^2 P(r)`, P(r) = sum_{n>=2} r^(n-2) / n!, n up to 13.
#[inline(always)]
fn expm1_reduced(r: f64) -> f64 {
    let mut p = 1.0 / 6227020800.0;
    p = p * r + 1.0 / 479001600.0;
    p = p * r + 1.0 / 39916800.0;
    p = p * r + 1.0 / 3628800.0;
    p = p * r + 1.0 / 362880.0;
    p = p * r + 1.0 / 40320.0;
    p = p * r + 1.0 / 5040.0;
    p = p * r + 1.0 / 720.0;
    p = p * r + 1.0 / 120.0;
    p = p * r + 1.0 / 24.0;
    p = p * r + 1.0 / 6.0;
    p = p * r + 0.5;
    r + r * r * p
}

/// expm1(r) for |r| <= ln2 / 2 as [`tanh`] takes it: `r + r^2 P(r)` with P of degree 9, the
/// Chebyshev interpolant of `(expm1(r) - r) / r^2` on that interval (mpmath `chebyfit`,
/// 50 digits; |error in P| <= 1.05e-16, so <= 0.35e-16 relative in expm1), two terms shorter
/// than [`expm1_reduced`]'s Taylor series.
#[inline(always)]
fn expm1_short(r: f64) -> f64 {
    let mut p = 2.5100375832561234e-08;
    p = p * r + 2.7620075879983367e-07;
    p = p * r + 2.7557268480310024e-06;
    p = p * r + 2.4801521322368692e-05;
    p = p * r + 0.00019841269863040545;
    p = p * r + 0.0013888888917196719;
    p = p * r + 0.008333333333330065;
    p = p * r + 0.041666666666624164;
    p = p * r + 0.16666666666666669;
    p = p * r + 0.5000000000000001;
    r + r * r * p
}

/// 2^k for the k held by `kr` (from [`reduce`]), -1022 <= k <= 1023.
#[inline(always)]
fn two_to(kr: f64) -> f64 {
    let k = kr.to_bits().wrapping_sub(ROUND.to_bits()) as i64;
    f64::from_bits(((k + 1023) as u64) << 52)
}

/// exp(x) within 1 ulp of libm's over the normal range (tested on 10^6 points); below -708
/// (where exp is subnormal, < 2.3e-308) 0, above 709 (exp > 8.2e307) +inf, NaN for NaN.
#[inline(always)]
pub fn exp(x: f64) -> f64 {
    const LO: f64 = -708.0;
    const HI: f64 = 709.0;
    // Clamped so that 2^k stays a normal number; the ends are replaced below (NaN passes).
    // Independent selects, no if-else chain: the compiler keeps them branch-free.
    let u = if x < LO { LO } else { x };
    let u = if u > HI { HI } else { u };
    let (kr, r) = reduce(u);
    let y = two_to(kr) * (1.0 + expm1_reduced(r));
    let y = if x < LO { 0.0 } else { y };
    if x > HI {
        f64::INFINITY
    } else {
        y
    }
}

/// tanh(x) to 2.3 ulp (libm: 2.0 ulp; the two differ by at most 4), exactly odd, NaN for NaN:
/// `tanh x = sign(x) t / (t + 2)` with `t = expm1(2|x|) = 2^k expm1(r) + (2^k - 1)`; `2|x|`
/// is capped at 40, where tanh rounds to 1. expm1(r) by `expm1_short` (against 40-digit
/// mpmath on 6e4 points in [1e-8, 20]: worst 2.29 ulp, as with the Taylor kernel of `exp`).
#[inline(always)]
pub fn tanh(x: f64) -> f64 {
    let u = 2.0 * x.abs();
    // NaN stays NaN (the comparison is false).
    let u = if u > 40.0 { 40.0 } else { u };
    let (kr, r) = reduce(u);
    let s = two_to(kr);
    let t = s * expm1_short(r) + (s - 1.0);
    (t / (t + 2.0)).copysign(x)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ulps_same_sign(a: f64, b: f64) -> u64 {
        assert_eq!(a.is_sign_negative(), b.is_sign_negative(), "{a} {b}");
        a.to_bits().abs_diff(b.to_bits())
    }

    /// Against libm over [1e-30, 30] (log-spaced) and [0, 6] (evenly, where friction lives).
    #[test]
    // 0.6931 is a test point just below ln 2 (the reduction's boundary), not meant as ln 2.
    #[allow(clippy::approx_constant)]
    fn tanh_is_libm_tanh_to_4_ulp() {
        let mut worst = (0, 0.0);
        let mut xs: Vec<f64> = (0..200_000).map(|k| 10f64.powf(-30.0 + 31.5 * k as f64 / 200_000.0)).collect();
        xs.extend((0..200_000).map(|k| 6.0 * k as f64 / 200_000.0));
        xs.extend([
            0.0,
            5e-324,
            1e-310,
            f64::MIN_POSITIVE,
            0.3465,
            0.3466,
            0.6931,
            19.0,
            19.1,
            20.0,
            20.1,
            40.0,
            1e10,
            1e300,
            f64::MAX,
            f64::INFINITY,
        ]);
        for &x in &xs {
            for x in [x, -x] {
                let (got, want) = (tanh(x), x.tanh());
                let d = ulps_same_sign(got, want);
                if d > worst.0 {
                    worst = (d, x);
                }
                assert!(d <= 4, "tanh({x:e}) = {got:e}, libm {want:e} ({d} ulp)");
                assert_eq!(tanh(-x).to_bits(), (-tanh(x)).to_bits(), "odd at {x:e}");
            }
        }
        eprintln!("tanh: worst {} ulp from libm at {:e}", worst.0, worst.1);
        assert!(tanh(f64::NAN).is_nan());
        assert_eq!(tanh(0.0).to_bits(), 0.0f64.to_bits());
        assert_eq!(tanh(-0.0).to_bits(), (-0.0f64).to_bits());
    }

    fn ulps(a: f64, b: f64) -> u64 {
        (a.to_bits() as i64 - b.to_bits() as i64).unsigned_abs()
    }

    /// Against libm on 10^6 points over [-708, 709] and densely over [-40, 40] (the fuzzy
    /// memberships' range), ends and special values.
    #[test]
    fn within_one_ulp_of_libm() {
        let mut worst = 0u64;
        let mut s = 0x2545_F491_4F6C_DD1Du64;
        for k in 0..1_000_000 {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            let u = (s >> 11) as f64 / (1u64 << 53) as f64;
            let x = if k % 2 == 0 { -708.0 + 1417.0 * u } else { -40.0 + 80.0 * u };
            worst = worst.max(ulps(exp(x), x.exp()));
        }
        println!("largest difference to libm exp: {worst} ulp");
        assert!(worst <= 1, "{worst} ulp");
        assert_eq!(exp(0.0), 1.0);
        assert_eq!(exp(-0.0), 1.0);
        assert_eq!(exp(-1e4), 0.0);
        assert_eq!(exp(f64::NEG_INFINITY), 0.0);
        assert_eq!(exp(1e4), f64::INFINITY);
        assert_eq!(exp(f64::INFINITY), f64::INFINITY);
        assert!(exp(f64::NAN).is_nan());
    }
}
