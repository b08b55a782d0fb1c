//! exp(x) written out branch-free, so that a loop over several arguments (the seven fuzzy
//! memberships of one evaluation, [`crate::fuzzy::bases_with`]) is vectorised by the compiler
//! instead of calling libm once per value.
//!
//! `x = k ln2 + r` (k = round(x / ln2), Cody-Waite two-part ln2, |r| <= ln2 / 2),
//! `exp(r) = 1 + (r + r^2 P(r))` with the Taylor series to r^13 (truncation below 2e-17
//! relative, the same kernel as `hydroarm_model::friction::tanh`'s expm1) and
//! `exp(x) = 2^k exp(r)`, 2^k built from its exponent bits. Within 1 ulp of libm's exp over
//! the normal range (tested on 10^6 points); below -708 (where exp is subnormal, < 2.3e-308)
//! it returns 0, above 709 (exp > 8.2e307) +inf, NaN for NaN.

/// exp(x) (see the module docs for the accuracy and the range).
#[inline(always)]
pub fn exp(x: f64) -> f64 {
    const INV_LN2: f64 = core::f64::consts::LOG2_E;
    // ln2 in two parts (fdlibm): k * LN2_HI is exact for |k| < 2^20. Printed as fdlibm has them.
    #[allow(clippy::excessive_precision)]
    const LN2_HI: f64 = 6.93147180369123816490e-01;
    #[allow(clippy::excessive_precision)]
    const LN2_LO: f64 = 1.90821492927058770002e-10;
    // 1.5 * 2^52: adding it rounds to an integer, which then sits in the low mantissa bits.
    const ROUND: f64 = 6755399441055744.0;
    const LO: f64 = -708.0;
    const HI: f64 = 709.0;
    // Clamped so that 2^k stays a normal number; the ends are replaced below (NaN passes).
    // Independent selects, no if-else chain: the compiler keeps them branch-free.
    let u = if x < LO { LO } else { x };
    let u = if u > HI { HI } else { u };
    let kr = u * INV_LN2 + ROUND;
    let k = kr - ROUND;
    let r = (u - k * LN2_HI) - k * LN2_LO;
    // P(r) = sum_{n>=2} r^(n-2) / n!, n up to 13.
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
    let e_r = 1.0 + (r + r * r * p);
    // 2^k from the integer k (-1022..=1023) in the low bits of kr.
    let ki = kr.to_bits().wrapping_sub(ROUND.to_bits()) as i64;
    let s = f64::from_bits(((ki + 1023) as u64) << 52);
    let y = s * e_r;
    let y = if x < LO { 0.0 } else { y };
    if x > HI {
        f64::INFINITY
    } else {
        y
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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
