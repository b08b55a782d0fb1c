//! Two f64 lanes operated on together: the angular and linear part of one coordinate of a
//! spatial vector ([`super::spatial::Spatial`]), which the link rotations transform alike. A
//! plain `[f64; 2]`, 16-byte aligned, with element-wise operators that the compiler emits as
//! one packed SSE2 (x86-64) or NEON (aarch64) instruction each; no intrinsics, no unsafe.

use core::ops::{Add, AddAssign, Mul, Neg, Sub, SubAssign};

/// Lanes `[lo, hi]` (for a spatial vector: `[angular, linear]`).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[repr(C, align(16))]
pub struct Pair(pub [f64; 2]);

impl Pair {
    pub const ZERO: Pair = Pair([0.0, 0.0]);

    #[inline(always)]
    pub const fn new(lo: f64, hi: f64) -> Pair {
        Pair([lo, hi])
    }

    #[inline(always)]
    pub const fn splat(x: f64) -> Pair {
        Pair([x, x])
    }

    #[inline(always)]
    pub const fn lo(self) -> f64 {
        self.0[0]
    }

    #[inline(always)]
    pub const fn hi(self) -> f64 {
        self.0[1]
    }

    /// `[lo, lo]`.
    #[inline(always)]
    pub const fn dup_lo(self) -> Pair {
        Pair([self.0[0], self.0[0]])
    }

    /// `[hi, hi]`.
    #[inline(always)]
    pub const fn dup_hi(self) -> Pair {
        Pair([self.0[1], self.0[1]])
    }

    /// `[hi, lo]`.
    #[inline(always)]
    pub const fn swap(self) -> Pair {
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
