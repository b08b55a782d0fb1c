//! Motion and force vectors in the lane layout: one [`Pair`] `(angular, linear)` per
//! coordinate, since a rotation transforms both parts alike.

use crate::simd::Pair;
use crate::Vec3;

/// A motion vector `(w, v)` or force vector `(n, f)` (module docs of [`super`]), one [`Pair`]
/// `[angular, linear]` per coordinate: x, y, z.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Spatial {
    pub x: Pair,
    pub y: Pair,
    pub z: Pair,
}

impl Spatial {
    pub const ZERO: Spatial = Spatial { x: Pair::ZERO, y: Pair::ZERO, z: Pair::ZERO };

    #[inline(always)]
    pub fn new(ang: &Vec3, lin: &Vec3) -> Spatial {
        Spatial { x: Pair::new(ang.x, lin.x), y: Pair::new(ang.y, lin.y), z: Pair::new(ang.z, lin.z) }
    }

    /// The angular part (w or n).
    #[inline(always)]
    pub fn ang(&self) -> Vec3 {
        Vec3::new(self.x.lo(), self.y.lo(), self.z.lo())
    }

    /// The linear part (v or f).
    #[inline(always)]
    pub fn lin(&self) -> Vec3 {
        Vec3::new(self.x.hi(), self.y.hi(), self.z.hi())
    }

    /// Scalar product (a power when one is motion and the other force).
    #[inline(always)]
    pub fn dot(&self, o: &Spatial) -> f64 {
        (self.x * o.x + self.y * o.y + self.z * o.z).sum()
    }
}

impl core::ops::Add for Spatial {
    type Output = Spatial;
    #[inline(always)]
    fn add(self, o: Spatial) -> Spatial {
        Spatial { x: self.x + o.x, y: self.y + o.y, z: self.z + o.z }
    }
}

impl core::ops::AddAssign for Spatial {
    #[inline(always)]
    fn add_assign(&mut self, o: Spatial) {
        *self = *self + o;
    }
}

impl core::ops::Mul<f64> for Spatial {
    type Output = Spatial;
    #[inline(always)]
    fn mul(self, k: f64) -> Spatial {
        Spatial { x: self.x * k, y: self.y * k, z: self.z * k }
    }
}
