//! Symmetric 3x3 matrices by their six distinct entries (the A and M blocks of an inertia,
//! the CRBA's composite second moment).

use super::transform::Rot;
#[cfg(test)]
use crate::Mat3;
use crate::Vec3;

/// Symmetric 3x3 matrix, its six distinct entries.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Sym3 {
    pub xx: f64,
    pub yy: f64,
    pub zz: f64,
    pub xy: f64,
    pub xz: f64,
    pub yz: f64,
}

impl Sym3 {
    /// The symmetric part's entries of `m` (m assumed symmetric).
    #[cfg(test)]
    pub fn from_mat(m: &Mat3) -> Sym3 {
        Sym3 { xx: m[(0, 0)], yy: m[(1, 1)], zz: m[(2, 2)], xy: m[(0, 1)], xz: m[(0, 2)], yz: m[(1, 2)] }
    }

    #[cfg(test)]
    pub fn to_mat(&self) -> Mat3 {
        Mat3::new(self.xx, self.xy, self.xz, self.xy, self.yy, self.yz, self.xz, self.yz, self.zz)
    }

    #[inline(always)]
    pub fn mul_vec(&self, v: &Vec3) -> Vec3 {
        Vec3::new(
            self.xx * v.x + self.xy * v.y + self.xz * v.z,
            self.xy * v.x + self.yy * v.y + self.yz * v.z,
            self.xz * v.x + self.yz * v.y + self.zz * v.z,
        )
    }

    /// `R S R^T` for R = RotX(r) (by the double angle, as a rotation about z relabelled).
    #[inline(always)]
    pub(super) fn rot_x(&self, r: &Rot) -> Sym3 {
        let (m, h) = (0.5 * (self.yy + self.zz), 0.5 * (self.yy - self.zz));
        Sym3 {
            xx: self.xx,
            yy: m + r.c2 * h - r.s2 * self.yz,
            zz: m - r.c2 * h + r.s2 * self.yz,
            yz: r.s2 * h + r.c2 * self.yz,
            xy: r.c * self.xy - r.s * self.xz,
            xz: r.s * self.xy + r.c * self.xz,
        }
    }
}
