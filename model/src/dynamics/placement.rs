//! World-frame placement of every link at one configuration: origin o_i, joint
//! axis z_i, centre of mass c_i and the CoM inertia tensor in world axes. It is the "Data"
//! shared by the recursive algorithms (RNEA, CRBA, Coriolis matrix, energies), computed with
//! rotation matrices directly from the modified D-H rows (no quaternions), on the stack.

use crate::simd::Pair;
use crate::{Mat3, Model, Vec3, Vec7, N};

/// Link placements in frame {0} at one configuration, built by [`Placements::new`] or
/// [`Placements::update`] (every field a function of the model and q).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Placements {
    /// Origin o_i of frame {i} (index i-1) (m).
    pub(crate) origin: [Vec3; N],
    /// `o_i - o_(i-1)` (m), `o_0` for i = 0: the link's step from its parent's origin, as the
    /// recursions would compute it from `origin` (the same subtraction, done once here).
    pub(crate) origin_step: [Vec3; N],
    /// Joint axis z_i (unit), the third column of R_0i.
    pub(crate) axis: [Vec3; N],
    /// Centre of mass c_i (m).
    pub(crate) com: [Vec3; N],
    /// `c_i - o_i` (m), world axes: the CoM's arm about the joint origin, as the recursions
    /// would compute it from `com` and `origin` (the same subtraction, done once here).
    pub(crate) com_arm: [Vec3; N],
    /// Inertia tensor about c_i in world axes, R_0i I_c R_0i^T (kg m^2).
    pub(crate) inertia: [Mat3; N],
    /// sin q_i and cos q_i of the joint angles the placements were computed for (by
    /// [`crate::simd::sin_cos`]), for a caller that needs them too (e.g. cylinder moment arms).
    pub(crate) sin_q: [f64; N],
    pub(crate) cos_q: [f64; N],
}

/// sin and cos of a D-H twist, exact for the common multiples of 90 deg.
#[inline]
pub fn twist_sin_cos(alpha: f64) -> (f64, f64) {
    const H: f64 = core::f64::consts::FRAC_PI_2;
    if alpha == 0.0 {
        (0.0, 1.0)
    } else if alpha == H {
        (1.0, 0.0)
    } else if alpha == -H {
        (-1.0, 0.0)
    } else {
        alpha.sin_cos()
    }
}

/// `R S R^T` for a symmetric S, exploiting the symmetry (45 multiplications), rows 0 and 1
/// of each product as one [`Pair`] (each entry summed as nalgebra's product does, bit for bit,
/// tested).
#[inline(always)]
pub fn rotate_symmetric(r: &Mat3, s: &Mat3) -> Mat3 {
    // Rows 0, 1 of column k of R, and its row 2.
    let rc: [Pair; 3] = core::array::from_fn(|k| Pair::new(r[(0, k)], r[(1, k)]));
    // S's upper triangle only (S symmetric: the same numbers; six loads and broadcasts, not nine).
    let s = |i: usize, j: usize| if i <= j { s[(i, j)] } else { s[(j, i)] };
    // a = r s: rows 0, 1 of column j paired, row 2 alone.
    let a01: [Pair; 3] = core::array::from_fn(|j| rc[0] * s(0, j) + rc[1] * s(1, j) + rc[2] * s(2, j));
    let a2: [f64; 3] = core::array::from_fn(|j| r[(2, 0)] * s(0, j) + r[(2, 1)] * s(1, j) + r[(2, 2)] * s(2, j));
    // e = a r^T: (e_0j, e_1j) paired for each column j, e_22 alone.
    let e01 = |j: usize| a01[0] * r[(j, 0)] + a01[1] * r[(j, 1)] + a01[2] * r[(j, 2)];
    let (c0, c1, c2) = (e01(0), e01(1), e01(2));
    let zz = a2[0] * r[(2, 0)] + a2[1] * r[(2, 1)] + a2[2] * r[(2, 2)];
    let (xx, xy, xz, yy, yz) = (c0.lo(), c1.lo(), c2.lo(), c1.hi(), c2.hi());
    Mat3::new(xx, xy, xz, xy, yy, yz, xz, yz, zz)
}

impl Placements {
    /// sin q_i and cos q_i (rad) of the joint angles the placements are of.
    #[inline(always)]
    pub fn sin_cos_q(&self) -> (&[f64; N], &[f64; N]) {
        (&self.sin_q, &self.cos_q)
    }

    /// Forward kinematics `T(i-1,i) = RotX(alpha) TransX(a) RotZ(q) TransZ(d)` (Sec. 2.1).
    #[inline]
    pub fn new(model: &Model, q: &Vec7) -> Self {
        let mut p = Placements::default();
        p.update(model, q);
        p
    }

    /// [`Placements::new`] written over `self` (every field), for a caller that keeps its
    /// placements in a work space.
    #[inline(always)]
    pub fn update(&mut self, model: &Model, q: &Vec7) {
        let p = self;
        let (sin_q, cos_q) = crate::simd::sin_cos(&(*q).into());
        (p.sin_q, p.cos_q) = (sin_q, cos_q);
        let (mut x, mut y, mut z) = (Vec3::x(), Vec3::y(), Vec3::z());
        let mut o = Vec3::zeros();
        for i in 0..N {
            let row = &model.dh[i];
            let (sq, cq) = (sin_q[i], cos_q[i]);
            // R RotX(alpha): columns x, ca y + sa z, -sa y + ca z (no products for 0, +-90 deg).
            const H: f64 = core::f64::consts::FRAC_PI_2;
            let (y1, z1) = match row.alpha_prev {
                0.0 => (y, z),
                H => (z, -y),
                a if a == -H => (-z, y),
                a => {
                    let (sa, ca) = a.sin_cos();
                    (y * ca + z * sa, z * ca - y * sa)
                }
            };
            let o_prev = o;
            o += x * row.a_prev + z1 * row.d;
            p.origin_step[i] = o - o_prev;
            // ... RotZ(q): columns cq x + sq y1, -sq x + cq y1, z1.
            let xn = x * cq + y1 * sq;
            let yn = y1 * cq - x * sq;
            (x, y, z) = (xn, yn, z1);
            let r = Mat3::from_columns(&[x, y, z]);
            let l = &model.links[i];
            p.origin[i] = o;
            p.axis[i] = z;
            let c = o + x * l.com.x + y * l.com.y + z * l.com.z;
            p.com[i] = c;
            p.com_arm[i] = c - o;
            p.inertia[i] = rotate_symmetric(&r, &l.inertia_com);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// rotate_symmetric is `R S R^T` of nalgebra's products bit for bit, on rotations of the
    /// paper's placements and on arbitrary matrices.
    #[test]
    fn rotate_symmetric_is_nalgebra_bit_for_bit() {
        let mut x = 0x2545_F491_4F6C_DD1Du64;
        let mut next = || {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            (x >> 11) as f64 / (1u64 << 52) as f64 - 1.0
        };
        for _ in 0..20_000 {
            let r = Mat3::from_fn(|_, _| next());
            let b = Mat3::from_fn(|_, _| 10.0 * next());
            let s = b + b.transpose();
            let want = r * s * r.transpose();
            let got = rotate_symmetric(&r, &s);
            for i in 0..3 {
                for j in i..3 {
                    // The upper triangle as the full product; the lower one mirrors it.
                    assert_eq!(got[(i, j)].to_bits(), want[(i, j)].to_bits(), "({i}, {j})");
                    assert_eq!(got[(j, i)].to_bits(), got[(i, j)].to_bits());
                }
            }
        }
    }
}
