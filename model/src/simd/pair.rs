//! Two f64 lanes operated on together: the angular and linear part of one coordinate of a
//! spatial vector ([`crate::dynamics::spatial::Spatial`]), or an entry of an inertia's A and M blocks,
//! which the link rotations transform alike.
//!
//! On x86-64 a [`Pair`] is an SSE2 register (`__m128d`, baseline on every x86-64 CPU) and each
//! operator one packed instruction. A plain `[f64; 2]` with element-wise operators (the
//! portable version, used on every other target, e.g. aarch64) gives the same results bit for
//! bit (tested), but LLVM splits such arrays into scalars and packs them again only here and
//! there.

#[cfg(target_arch = "x86_64")]
pub use sse2::Pair;

#[cfg(not(target_arch = "x86_64"))]
pub use portable::Pair;

/// `+=` and `-=` from `+` and `-`, the same for both lane types.
macro_rules! assign_ops {
    () => {
        impl AddAssign for Pair {
            #[inline(always)]
            fn add_assign(&mut self, o: Pair) {
                *self = *self + o;
            }
        }

        impl SubAssign for Pair {
            #[inline(always)]
            fn sub_assign(&mut self, o: Pair) {
                *self = *self - o;
            }
        }
    };
}

/// Lanes `[lo, hi]` as a plain array (every target; on x86-64 for the tests only).
#[cfg_attr(target_arch = "x86_64", allow(dead_code))]
mod portable {
    use core::ops::{Add, AddAssign, Mul, Neg, Sub, SubAssign};

    /// Lanes `[lo, hi]` (for a spatial vector: `[angular, linear]`).
    #[derive(Debug, Clone, Copy, PartialEq, Default)]
    #[repr(C, align(16))]
    pub struct Pair([f64; 2]);

    impl Pair {
        pub const ZERO: Pair = Pair([0.0, 0.0]);

        #[inline(always)]
        pub fn new(lo: f64, hi: f64) -> Pair {
            Pair([lo, hi])
        }

        #[inline(always)]
        pub fn lo(self) -> f64 {
            self.0[0]
        }

        #[inline(always)]
        pub fn hi(self) -> f64 {
            self.0[1]
        }

        /// `[lo, lo]`.
        #[inline(always)]
        pub fn dup_lo(self) -> Pair {
            Pair([self.0[0], self.0[0]])
        }

        /// `[hi, hi]`.
        #[inline(always)]
        pub fn dup_hi(self) -> Pair {
            Pair([self.0[1], self.0[1]])
        }

        /// `[hi, lo]`.
        #[inline(always)]
        pub fn swap(self) -> Pair {
            Pair([self.0[1], self.0[0]])
        }

        /// `lo + hi`.
        #[inline(always)]
        pub fn sum(self) -> f64 {
            self.0[0] + self.0[1]
        }

        /// `[lo + x, hi]`.
        #[inline(always)]
        pub fn add_lo(self, x: f64) -> Pair {
            Pair([self.0[0] + x, self.0[1]])
        }

        /// `[a.lo, b.lo]`.
        #[inline(always)]
        pub fn lo_of(a: Pair, b: Pair) -> Pair {
            Pair([a.0[0], b.0[0]])
        }

        /// `[a.hi, b.hi]`.
        #[inline(always)]
        pub fn hi_of(a: Pair, b: Pair) -> Pair {
            Pair([a.0[1], b.0[1]])
        }
    }

    impl Add for Pair {
        type Output = Pair;
        #[inline(always)]
        fn add(self, o: Pair) -> Pair {
            Pair([self.0[0] + o.0[0], self.0[1] + o.0[1]])
        }
    }

    impl Sub for Pair {
        type Output = Pair;
        #[inline(always)]
        fn sub(self, o: Pair) -> Pair {
            Pair([self.0[0] - o.0[0], self.0[1] - o.0[1]])
        }
    }

    impl Mul for Pair {
        type Output = Pair;
        #[inline(always)]
        fn mul(self, o: Pair) -> Pair {
            Pair([self.0[0] * o.0[0], self.0[1] * o.0[1]])
        }
    }

    impl Mul<f64> for Pair {
        type Output = Pair;
        #[inline(always)]
        fn mul(self, k: f64) -> Pair {
            Pair([self.0[0] * k, self.0[1] * k])
        }
    }

    impl Neg for Pair {
        type Output = Pair;
        #[inline(always)]
        fn neg(self) -> Pair {
            Pair([-self.0[0], -self.0[1]])
        }
    }

    assign_ops!();
}

/// The same API on an SSE2 register.
///
/// SAFETY (every `unsafe` block below): the blocks only call SSE2 arithmetic, shuffle and
/// conversion intrinsics (no memory access); they are `unsafe` only because they are
/// `#[target_feature(enable = "sse2")]` functions, and SSE2 is part of the x86-64 baseline,
/// so it is enabled on every x86-64 target.
#[cfg(target_arch = "x86_64")]
mod sse2 {
    use core::arch::x86_64::{
        __m128d, _mm_add_pd, _mm_add_sd, _mm_cvtsd_f64, _mm_mul_pd, _mm_set1_pd, _mm_set_pd, _mm_set_sd,
        _mm_shuffle_pd, _mm_sub_pd, _mm_unpackhi_pd, _mm_unpacklo_pd, _mm_xor_pd,
    };
    use core::ops::{Add, AddAssign, Mul, Neg, Sub, SubAssign};

    /// Lanes `[lo, hi]` (for a spatial vector: `[angular, linear]`).
    #[derive(Clone, Copy)]
    pub struct Pair(__m128d);

    impl core::fmt::Debug for Pair {
        fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
            f.debug_tuple("Pair").field(&self.lo()).field(&self.hi()).finish()
        }
    }

    impl PartialEq for Pair {
        fn eq(&self, o: &Pair) -> bool {
            self.lo() == o.lo() && self.hi() == o.hi()
        }
    }

    impl Default for Pair {
        fn default() -> Pair {
            Pair::ZERO
        }
    }

    impl Pair {
        // SAFETY: every bit pattern is a valid __m128d; this one is [0.0, 0.0].
        pub const ZERO: Pair = Pair(unsafe { core::mem::transmute::<[f64; 2], __m128d>([0.0, 0.0]) });

        #[inline(always)]
        pub fn new(lo: f64, hi: f64) -> Pair {
            Pair(unsafe { _mm_set_pd(hi, lo) })
        }

        #[inline(always)]
        pub fn lo(self) -> f64 {
            unsafe { _mm_cvtsd_f64(self.0) }
        }

        #[inline(always)]
        pub fn hi(self) -> f64 {
            unsafe { _mm_cvtsd_f64(_mm_unpackhi_pd(self.0, self.0)) }
        }

        /// `[lo, lo]`.
        #[inline(always)]
        pub fn dup_lo(self) -> Pair {
            Pair(unsafe { _mm_unpacklo_pd(self.0, self.0) })
        }

        /// `[hi, hi]`.
        #[inline(always)]
        pub fn dup_hi(self) -> Pair {
            Pair(unsafe { _mm_unpackhi_pd(self.0, self.0) })
        }

        /// `[hi, lo]`.
        #[inline(always)]
        pub fn swap(self) -> Pair {
            Pair(unsafe { _mm_shuffle_pd::<1>(self.0, self.0) })
        }

        /// `lo + hi`.
        #[inline(always)]
        pub fn sum(self) -> f64 {
            unsafe { _mm_cvtsd_f64(_mm_add_sd(self.0, _mm_unpackhi_pd(self.0, self.0))) }
        }

        /// `[lo + x, hi]`.
        #[inline(always)]
        pub fn add_lo(self, x: f64) -> Pair {
            Pair(unsafe { _mm_add_sd(self.0, _mm_set_sd(x)) })
        }

        /// `[a.lo, b.lo]`.
        #[inline(always)]
        pub fn lo_of(a: Pair, b: Pair) -> Pair {
            Pair(unsafe { _mm_unpacklo_pd(a.0, b.0) })
        }

        /// `[a.hi, b.hi]`.
        #[inline(always)]
        pub fn hi_of(a: Pair, b: Pair) -> Pair {
            Pair(unsafe { _mm_unpackhi_pd(a.0, b.0) })
        }
    }

    impl Add for Pair {
        type Output = Pair;
        #[inline(always)]
        fn add(self, o: Pair) -> Pair {
            Pair(unsafe { _mm_add_pd(self.0, o.0) })
        }
    }

    impl Sub for Pair {
        type Output = Pair;
        #[inline(always)]
        fn sub(self, o: Pair) -> Pair {
            Pair(unsafe { _mm_sub_pd(self.0, o.0) })
        }
    }

    impl Mul for Pair {
        type Output = Pair;
        #[inline(always)]
        fn mul(self, o: Pair) -> Pair {
            Pair(unsafe { _mm_mul_pd(self.0, o.0) })
        }
    }

    impl Mul<f64> for Pair {
        type Output = Pair;
        #[inline(always)]
        fn mul(self, k: f64) -> Pair {
            Pair(unsafe { _mm_mul_pd(self.0, _mm_set1_pd(k)) })
        }
    }

    impl Neg for Pair {
        type Output = Pair;
        #[inline(always)]
        fn neg(self) -> Pair {
            Pair(unsafe { _mm_xor_pd(self.0, _mm_set1_pd(-0.0)) })
        }
    }

    assign_ops!();
}

#[cfg(test)]
mod tests {
    /// The SSE2 and the portable pair agree bit for bit on every operation.
    #[cfg(target_arch = "x86_64")]
    #[test]
    fn sse2_equals_portable() {
        use super::{portable::Pair as P, sse2::Pair as S};
        let bits = |s: S| (s.lo().to_bits(), s.hi().to_bits());
        let pbits = |p: P| (p.lo().to_bits(), p.hi().to_bits());
        let v = [1.5, -0.3, 7e-12, -2.25e3, 0.0, -0.0];
        for &a in &v {
            for &b in &v {
                for &k in &v {
                    let (s, t, p, q) = (S::new(a, b), S::new(k, a), P::new(a, b), P::new(k, a));
                    assert_eq!(bits(s + t), pbits(p + q));
                    assert_eq!(bits(s - t), pbits(p - q));
                    assert_eq!(bits(s * t), pbits(p * q));
                    assert_eq!(bits(s * k), pbits(p * k));
                    assert_eq!(bits(-s), pbits(-p));
                    assert_eq!(bits(s.dup_lo()), pbits(p.dup_lo()));
                    assert_eq!(bits(s.dup_hi()), pbits(p.dup_hi()));
                    assert_eq!(bits(s.swap()), pbits(p.swap()));
                    assert_eq!(bits(s.add_lo(k)), pbits(p.add_lo(k)));
                    assert_eq!(s.sum().to_bits(), p.sum().to_bits());
                    assert_eq!(bits(S::lo_of(s, t)), pbits(P::lo_of(p, q)));
                    assert_eq!(bits(S::hi_of(s, t)), pbits(P::hi_of(p, q)));
                }
            }
        }
        assert_eq!(bits(S::ZERO), pbits(P::ZERO));
    }
}
