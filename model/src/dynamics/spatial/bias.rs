//! A link's velocity-product (bias) force `p = v x* (I v)` (Featherstone Eq. 2.32) in the lane
//! layout.

use super::Spatial;
use crate::params::LinkInertia;
use crate::simd::Pair;

/// What the rigid-body bias force `p = v x* (I v)` needs of a link, laid out for [`Pair`]
/// lanes: with CoM velocity `v_c = v + w x c`, `(I_c w, m v_c) = sum_k K_jk (w_k | v_k)` row by
/// row (`k[j][k]`, `(I_c,jk, m or +-m c_l)`), then `(n', f) = w x (I_c w, m v_c)` in both lanes
/// and `n = n' + c x f`. Constant for a link.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct BiasForce {
    k: [[Pair; 3]; 3],
    /// `(c_x, 0)`, `(c_y, 0)`, `(c_z, 0)` (m).
    c: [Pair; 3],
}

impl BiasForce {
    /// Of a link's mass m, centre of mass c and inertia I_c about c, in its own frame.
    pub fn new(l: &LinkInertia) -> BiasForce {
        let (m, c, ic) = (l.mass, l.com, &l.inertia_com);
        let mc = c * m;
        let p = Pair::new;
        BiasForce {
            // m v_c = m v + w x (m c).
            k: [
                [p(ic[(0, 0)], m), p(ic[(0, 1)], mc.z), p(ic[(0, 2)], -mc.y)],
                [p(ic[(1, 0)], -mc.z), p(ic[(1, 1)], m), p(ic[(1, 2)], mc.x)],
                [p(ic[(2, 0)], mc.y), p(ic[(2, 1)], -mc.x), p(ic[(2, 2)], m)],
            ],
            c: [p(c.x, 0.0), p(c.y, 0.0), p(c.z, 0.0)],
        }
    }

    /// `p = v x* (I v)` (N m, N) for the link's velocity `v` (rad/s, m/s) in its own frame.
    #[inline(always)]
    pub fn at(&self, v: &Spatial) -> Spatial {
        let k = &self.k;
        let (wx, wy, wz) = (v.x.dup_lo(), v.y.dup_lo(), v.z.dup_lo());
        let gx = k[0][0] * v.x + k[0][1] * wy + k[0][2] * wz;
        let gy = k[1][0] * wx + k[1][1] * v.y + k[1][2] * wz;
        let gz = k[2][0] * wx + k[2][1] * wy + k[2][2] * v.z;
        let (fx, fy, fz) = (wy * gz - wz * gy, wz * gx - wx * gz, wx * gy - wy * gx);
        let (c, hx, hy, hz) = (&self.c, fx.dup_hi(), fy.dup_hi(), fz.dup_hi());
        Spatial { x: fx + c[1] * hz - c[2] * hy, y: fy + c[2] * hx - c[0] * hz, z: fz + c[0] * hy - c[1] * hx }
    }
}

#[cfg(test)]
mod tests {
    use super::super::testing::v6;
    use super::*;
    use crate::dynamics::reference::spatial::{cross_force, rigid_inertia};
    use crate::Vec3;
    use rand::{Rng, SeedableRng};

    /// The bias force is the reference's `v x* (I v)` (force cross product, rigid inertia).
    #[test]
    fn bias_force_is_v_crossf_i_v() {
        let mut r = rand::rngs::SmallRng::seed_from_u64(3);
        for l in crate::params::paper_links() {
            for _ in 0..20 {
                let mut g = || Vec3::new(r.gen_range(-3.0..3.0), r.gen_range(-3.0..3.0), r.gen_range(-3.0..3.0));
                let v = Spatial::new(&g(), &g());
                let want = cross_force(&v6(&v)) * rigid_inertia::<f64>(&l) * v6(&v);
                let got = v6(&BiasForce::new(&l).at(&v));
                assert!((got - want).abs().max() < 1e-13 * want.abs().max(), "{got} {want}");
            }
        }
    }
}
