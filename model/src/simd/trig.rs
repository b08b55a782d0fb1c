//! sin and cos of all joint angles at once, in one loop the compiler vectorises (libm's
//! `sincos` is a call per angle). Within 1 ulp of libm for |x| <= 1e5; larger or non-finite
//! angles are passed to libm.
//!
//! `x = k pi/2 + r` with k = round(2x / pi) and the three-part pi/2 of fdlibm (k pio2_1 and
//! k pio2_2 are exact for |k| < 2^20), |r| <= pi/4; sin r and cos r by the minimax
//! polynomials of fdlibm's `__kernel_sin` / `__kernel_cos` (as in musl), then the quadrant
//! k mod 4 swaps and negates.

// fdlibm's constants and kernel coefficients as fdlibm prints them (more digits than an f64 holds).
#![allow(clippy::excessive_precision)]

use crate::N;

/// Largest |x| (rad) for the fast path.
const FAST_MAX: f64 = 1e5;

/// Lanes of the loop: the joints padded to an even count (two f64 lanes of SSE2).
const LANES: usize = 8;
const _: () = assert!(N <= LANES);

/// `(sin x_i, cos x_i)` of every joint angle (rad).
#[inline(always)]
pub fn sin_cos(x: &[f64; N]) -> ([f64; N], [f64; N]) {
    let mut xp = [0.0; LANES];
    xp[..N].copy_from_slice(x);
    let (sp, cp) = lanes(&xp);
    let mut s = [0.0; N];
    let mut c = [0.0; N];
    s.copy_from_slice(&sp[..N]);
    c.copy_from_slice(&cp[..N]);
    slow_path(x, 0, &mut s, &mut c);
    (s, c)
}

/// [`sin_cos`] of the angles `x_1 .. x_{N-1}` only (the same values, bit for bit), with
/// `(sin, cos)` of angle 0, `(0, 1)`, in place of `x_0`'s: for a caller that does not use
/// joint 1's rotation (the plant's ABA when gravity is along joint 1's axis), six lanes
/// (three SSE2 pairs) instead of eight.
#[inline(always)]
pub fn sin_cos_after_first(x: &[f64; N]) -> ([f64; N], [f64; N]) {
    let mut xp = [0.0; N - 1];
    xp.copy_from_slice(&x[1..]);
    let (sp, cp) = lanes(&xp);
    let mut s = [0.0; N];
    let mut c = [1.0; N];
    s[1..].copy_from_slice(&sp);
    c[1..].copy_from_slice(&cp);
    slow_path(x, 1, &mut s, &mut c);
    (s, c)
}

/// The fast path on every lane (`L` even: whole SSE2 pairs); lanes beyond the fast path's
/// range hold garbage that [`slow_path`] replaces.
#[inline(always)]
fn lanes<const L: usize>(xp: &[f64; L]) -> ([f64; L], [f64; L]) {
    const TWO_OVER_PI: f64 = core::f64::consts::FRAC_2_PI;
    // pi/2 = PIO2_1 + PIO2_2 + PIO2_2T (fdlibm); the first two have 33 significant bits.
    const PIO2_1: f64 = 1.57079632673412561417e+00;
    const PIO2_2: f64 = 6.07710050630396597660e-11;
    const PIO2_2T: f64 = 2.02226624879595063154e-21;
    // 1.5 * 2^52: adding it rounds to an integer, kept in the low mantissa bits.
    const ROUND: f64 = 6755399441055744.0;
    const S1: f64 = -1.66666666666666324348e-01;
    const S2: f64 = 8.33333333332248946124e-03;
    const S3: f64 = -1.98412698298579493134e-04;
    const S4: f64 = 2.75573137070700676789e-06;
    const S5: f64 = -2.50507602534068634195e-08;
    const S6: f64 = 1.58969099521155010221e-10;
    const C1: f64 = 4.16666666666666019037e-02;
    const C2: f64 = -1.38888888888741095749e-03;
    const C3: f64 = 2.48015872894767294178e-05;
    const C4: f64 = -2.75573143513906633035e-07;
    const C5: f64 = 2.08757232129817482790e-09;
    const C6: f64 = -1.13596475577881948265e-11;
    let mut sp = [0.0; L];
    let mut cp = [0.0; L];
    for (i, &xi) in xp.iter().enumerate() {
        let kr = xi * TWO_OVER_PI + ROUND;
        let k = kr - ROUND;
        // fdlibm's __rem_pio2 medium case with its second step always taken: exact up to
        // |k| PIO2_2T's rounding, also next to a multiple of pi/2.
        let t = xi - k * PIO2_1;
        let w = k * PIO2_2;
        let r0 = t - w;
        let r = r0 - (k * PIO2_2T - ((t - r0) - w));
        let z = r * r;
        let w = z * z;
        // __kernel_sin(r, 0).
        let ps = S2 + z * (S3 + z * S4) + z * w * (S5 + z * S6);
        let sr = r + z * r * (S1 + z * ps);
        // __kernel_cos(r, 0).
        let pc = z * (C1 + z * (C2 + z * C3)) + w * w * (C4 + z * (C5 + z * C6));
        let hz = 0.5 * z;
        let one_hz = 1.0 - hz;
        let cr = one_hz + (((1.0 - one_hz) - hz) + z * pc);
        // Quadrant n = k mod 4: (sin, cos) = (s, c), (c, -s), (-s, -c), (-c, s).
        let n = kr.to_bits().wrapping_sub(ROUND.to_bits());
        // Branch-free (so the loop vectorises): swap = all ones for odd n.
        let swap = 0u64.wrapping_sub(n & 1);
        let (sb, cb) = (sr.to_bits(), cr.to_bits());
        let (a, b) = ((sb & !swap) | (cb & swap), (cb & !swap) | (sb & swap));
        sp[i] = f64::from_bits(a ^ ((n & 2) << 62));
        cp[i] = f64::from_bits(b ^ ((n.wrapping_add(1) & 2) << 62));
    }
    (sp, cp)
}

/// One test for the angles `x[from..]` (branch-free), then libm for those outside the fast
/// path.
#[inline(always)]
fn slow_path(x: &[f64; N], from: usize, s: &mut [f64; N], c: &mut [f64; N]) {
    let mut fast = true;
    for &xi in &x[from..] {
        fast &= xi.abs() <= FAST_MAX;
    }
    if !fast {
        libm_where_slow(x, from, s, c);
    }
}

/// libm's sin and cos for the angles `x[from..]` beyond the fast path (|x| > FAST_MAX or not
/// finite).
#[cold]
#[inline(never)]
fn libm_where_slow(x: &[f64; N], from: usize, s: &mut [f64; N], c: &mut [f64; N]) {
    for i in from..N {
        if !(x[i].abs() <= FAST_MAX) {
            (s[i], c[i]) = x[i].sin_cos();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ulps(a: f64, b: f64) -> u64 {
        if a == b {
            return 0;
        }
        if a.is_sign_negative() != b.is_sign_negative() {
            // Across zero: both tiny.
            return a.abs().to_bits() + b.abs().to_bits();
        }
        a.to_bits().abs_diff(b.to_bits())
    }

    #[test]
    // 1.5708 and 3.14 are test points near pi/2 and pi, not meant as the constants.
    #[allow(clippy::approx_constant)]
    fn sin_cos_is_libm_to_1_ulp() {
        let mut xs: Vec<f64> = (0..400_000).map(|k| -7.0 + 14.0 * k as f64 / 400_000.0).collect();
        xs.extend((0..100_000).map(|k| 10f64.powf(-20.0 + 25.0 * k as f64 / 100_000.0)));
        let h = core::f64::consts::FRAC_PI_2;
        for m in -8..=8 {
            let m = m as f64;
            xs.extend([m * h, (m * h).next_up(), (m * h).next_down(), m * h + 1e-9, m * h - 3e-7]);
        }
        xs.extend([0.0, -0.0, 5e-324, 1.5708, 3.14, -3.14, 99_999.9, 1e5, 1.0000001e5, 1e22]);
        let mut worst = (0, 0.0);
        for chunk in xs.chunks(N) {
            let mut a = [0.0; N];
            a[..chunk.len()].copy_from_slice(chunk);
            let (s, c) = sin_cos(&a);
            for i in 0..N {
                let x = a[i];
                for x in [x, -x] {
                    let (s, c) = if x == a[i] {
                        (s[i], c[i])
                    } else {
                        let (s, c) = sin_cos(&[x; 7]);
                        (s[3], c[3])
                    };
                    let (ws, wc) = x.sin_cos();
                    let d = ulps(s, ws).max(ulps(c, wc));
                    if d > worst.0 {
                        worst = (d, x);
                    }
                    assert!(d <= 1, "sin_cos({x:e}) = ({s:e}, {c:e}), libm ({ws:e}, {wc:e}), {d} ulp");
                    assert!((s * s + c * c - 1.0).abs() < 4e-16);
                }
            }
        }
        eprintln!("sin_cos: worst {} ulp from libm at {:e}", worst.0, worst.1);
        // sin_cos_after_first: the same bits on lanes 1.., the angle 0's on lane 0, also where
        // some lanes take the slow path (and lane 0 would).
        for chunk in xs.chunks(N).chain([&[f64::NAN, 1e22, 0.3, f64::INFINITY, -2.0, 1e5, 1.0000001e5][..]]) {
            let mut a = [0.0; N];
            a[..chunk.len()].copy_from_slice(chunk);
            for first in [a[0], f64::NAN, 3e7] {
                a[0] = first;
                let ((s, c), (s1, c1)) = (sin_cos(&a), sin_cos_after_first(&a));
                assert_eq!((s1[0].to_bits(), c1[0].to_bits()), (0.0f64.to_bits(), 1.0f64.to_bits()));
                for i in 1..N {
                    assert_eq!((s1[i].to_bits(), c1[i].to_bits()), (s[i].to_bits(), c[i].to_bits()), "{a:?} lane {i}");
                }
            }
        }
        let (s, c) = sin_cos(&[f64::NAN, f64::INFINITY, -f64::INFINITY, f64::NAN, 1e300, -f64::INFINITY, f64::NAN]);
        let (s, c) = (&s[..3], &c[..3]);
        assert!(s.iter().chain(c.iter()).all(|v| v.is_nan()));
    }
}
