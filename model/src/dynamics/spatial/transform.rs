//! The transform between link frame {i} and its parent {i-1} (modified D-H, Sec. 2.1) of
//! motion vectors, force vectors and projected inertias.
//!
//! `T(i-1,i) = RotX(alpha) TransX(a) RotZ(q) TransZ(d)` is applied as the chain TransX(a),
//! RotX(alpha), TransZ(d), RotZ(q) (RotX and TransX commute, RotZ and TransZ too), each factor
//! written out: a rotation about a coordinate axis mixes two coordinates, a translation along
//! one axis touches a few entries (Featherstone Eq. 2.66 for an inertia); alpha = 0 skips its
//! factor and +-90 deg (the paper's arm has alpha in {0, +-90 deg}) is a signed permutation. A
//! vector's translations are applied also for a = 0 or d = 0 unless the link's [`Shape`] is
//! known ahead (a constant, so that no branch is left); an inertia's are skipped there.

use super::{ArticulatedInertia, Inertia, ProjectedInertia, Spatial};
use crate::params::DhRow;
use crate::simd::Pair;
use crate::Mat3;

/// cos, sin of an angle and of twice the angle; cos and sin also in both lanes of a
/// [`Pair`] (the vector rotations' factors, built once per angle).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rot {
    pub c: f64,
    pub s: f64,
    pub c2: f64,
    pub s2: f64,
    /// `(c, c)`, `(s, s)`.
    pub cp: Pair,
    pub sp: Pair,
}

impl Rot {
    #[inline(always)]
    pub fn new(s: f64, c: f64) -> Rot {
        Rot { c, s, c2: c * c - s * s, s2: 2.0 * s * c, cp: Pair::new(c, c), sp: Pair::new(s, s) }
    }
}

/// `R H R^T` for R = RotX(r) and a general H: rows 1, 2 mixed, then columns 1, 2.
#[inline(always)]
fn mat_rot_x(h: &Mat3, r: &Rot) -> Mat3 {
    let (c, s) = (r.c, r.s);
    let mut b = *h;
    for j in 0..3 {
        let (h1, h2) = (h[(1, j)], h[(2, j)]);
        b[(1, j)] = c * h1 - s * h2;
        b[(2, j)] = s * h1 + c * h2;
    }
    let mut o = b;
    for i in 0..3 {
        let (b1, b2) = (b[(i, 1)], b[(i, 2)]);
        o[(i, 1)] = c * b1 - s * b2;
        o[(i, 2)] = s * b1 + c * b2;
    }
    o
}

/// A D-H twist: 0 and +-90 deg (most arms) rotate without products.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Twist {
    Zero,
    /// +-90 deg, with sin alpha = +-1: `s`, and `(s, s)`, `(-s, -s)` for the vector
    /// transforms' lanes.
    Half {
        s: f64,
        sp: Pair,
        nsp: Pair,
    },
    Any(Rot),
}

impl Twist {
    #[inline(always)]
    fn half(s: f64) -> Twist {
        Twist::Half { s, sp: Pair::new(s, s), nsp: Pair::new(-s, -s) }
    }

    /// Of the twist angle `alpha` (rad).
    #[inline(always)]
    pub fn new(alpha: f64) -> Twist {
        const H: f64 = core::f64::consts::FRAC_PI_2;
        if alpha == 0.0 {
            Twist::Zero
        } else if alpha == H {
            Twist::half(1.0)
        } else if alpha == -H {
            Twist::half(-1.0)
        } else {
            let (sa, ca) = alpha.sin_cos();
            Twist::Any(Rot::new(sa, ca))
        }
    }
}

/// What is known of a link's transform ahead of time, for the transforms' branches to fold
/// where it is a constant ([`LinkFrame::motion_to_child_as`]): the twist 0 or +-90 deg,
/// a = 0, d = 0 (each a flag; with [`Shape::KNOWN`] their absence says the opposite, for the
/// inertia's translations; [`Shape::NONE`] knows nothing and is
/// [`LinkFrame::motion_to_child`] itself). A translation by zero is skipped: with finite
/// operands it adds a zero, which leaves every nonzero lane as it is (only a zero lane's sign
/// can differ, and the rate passes divide by none of theirs).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shape(pub u8);

impl Shape {
    pub const NONE: Shape = Shape(0);
    /// Twist zero.
    pub const ZERO_TWIST: u8 = 1;
    /// Twist +-90 deg.
    pub const HALF_TWIST: u8 = 2;
    /// a = 0.
    pub const NO_A: u8 = 4;
    /// d = 0.
    pub const NO_D: u8 = 8;
    /// The flags above are the row's (a != 0 where `NO_A` is not set, and so on).
    pub const KNOWN: u8 = 16;

    /// Of a D-H row and its twist.
    pub fn of(row: &DhRow, twist: Twist) -> Shape {
        let t = match twist {
            Twist::Zero => Shape::ZERO_TWIST,
            Twist::Half { .. } => Shape::HALF_TWIST,
            Twist::Any(_) => 0,
        };
        let a = if row.a_prev == 0.0 { Shape::NO_A } else { 0 };
        let d = if row.d == 0.0 { Shape::NO_D } else { 0 };
        Shape(Shape::KNOWN | t | a | d)
    }

    #[inline(always)]
    pub fn has(self, flag: u8) -> bool {
        self.0 & flag != 0
    }
}

/// The constant part of the transform between link frame {i} and its parent {i-1}: the D-H
/// row's a, d and twist, laid out for the lanes; with the joint's rotation ([`Rot`] of q) it
/// is the whole transform.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinkFrame {
    a: f64,
    d: f64,
    /// `(0, a)`, `(a, 0)`, `(0, d)`, `(d, 0)`: the translations' lane factors (m), built once.
    a_lin: Pair,
    a_ang: Pair,
    d_lin: Pair,
    d_ang: Pair,
    twist: Twist,
    /// The twist's `(s, s)`, `(-s, -s)` where it is +-90 deg (zero otherwise), for the
    /// transforms whose [`Shape`] knows the twist.
    half_sp: Pair,
    half_nsp: Pair,
}

impl LinkFrame {
    /// Of a D-H row.
    #[inline(always)]
    pub fn new(row: &DhRow) -> LinkFrame {
        let twist = Twist::new(row.alpha_prev);
        let (half_sp, half_nsp) = match twist {
            Twist::Half { sp, nsp, .. } => (sp, nsp),
            _ => (Pair::ZERO, Pair::ZERO),
        };
        LinkFrame {
            a: row.a_prev,
            d: row.d,
            a_lin: Pair::new(0.0, row.a_prev),
            a_ang: Pair::new(row.a_prev, 0.0),
            d_lin: Pair::new(0.0, row.d),
            d_ang: Pair::new(row.d, 0.0),
            twist,
            half_sp,
            half_nsp,
        }
    }

    /// The row's twist.
    #[inline(always)]
    pub fn twist(&self) -> Twist {
        self.twist
    }

    /// A motion vector of frame {i-1} expressed in frame {i} (`X_i m`), `q` the joint's
    /// rotation.
    #[inline(always)]
    pub fn motion_to_child(&self, q: &Rot, m: &Spatial) -> Spatial {
        self.motion_to_child_as(q, m, Shape::NONE)
    }

    /// [`LinkFrame::motion_to_child`] for a link of shape `k` (this link's [`Shape::of`], or
    /// less).
    #[inline(always)]
    pub fn motion_to_child_as(&self, q: &Rot, m: &Spatial, k: Shape) -> Spatial {
        let (x, mut y, mut z) = (m.x, m.y, m.z);
        // v -= (a e_x) x w: v_y += a w_z, v_z -= a w_y (angular lane into linear).
        if !k.has(Shape::NO_A) {
            let a = self.a_lin;
            let wy = y.dup_lo();
            y += z.dup_lo() * a;
            z -= wy * a;
        }
        let (mut x, mut y, z) = if k.has(Shape::ZERO_TWIST) {
            (x, y, z)
        } else if k.has(Shape::HALF_TWIST) {
            (x, z * self.half_sp, y * self.half_nsp)
        } else {
            match self.twist {
                Twist::Zero => (x, y, z),
                // RotX^T: (x, y, z) -> (x, s z, -s y).
                Twist::Half { sp, nsp, .. } => (x, z * sp, y * nsp),
                Twist::Any(r) => (x, y * r.c + z * r.s, z * r.c - y * r.s),
            }
        };
        // v -= (d e_z) x w: v_x += d w_y, v_y -= d w_x.
        if !k.has(Shape::NO_D) {
            let d = self.d_lin;
            let wx = x.dup_lo();
            x += y.dup_lo() * d;
            y -= wx * d;
        }
        let r = q;
        Spatial { x: x * r.cp + y * r.sp, y: y * r.cp - x * r.sp, z }
    }

    /// A force vector of frame {i} expressed in frame {i-1} (`X_i^T f`), `q` the joint's
    /// rotation.
    #[inline(always)]
    pub fn force_to_parent(&self, q: &Rot, f: &Spatial) -> Spatial {
        self.force_to_parent_as(q, f, Shape::NONE)
    }

    /// [`LinkFrame::force_to_parent`] for a link of shape `k` (as
    /// [`LinkFrame::motion_to_child_as`]).
    #[inline(always)]
    pub fn force_to_parent_as(&self, q: &Rot, f: &Spatial, k: Shape) -> Spatial {
        let r = q;
        let (mut x, mut y) = (f.x * r.cp - f.y * r.sp, f.x * r.sp + f.y * r.cp);
        // n += (d e_z) x f: n_x -= d f_y, n_y += d f_x (linear lane into angular).
        if !k.has(Shape::NO_D) {
            let d = self.d_ang;
            let fx = x.dup_hi();
            x -= y.dup_hi() * d;
            y += fx * d;
        }
        let (x, mut y, mut z) = if k.has(Shape::ZERO_TWIST) {
            (x, y, f.z)
        } else if k.has(Shape::HALF_TWIST) {
            (x, f.z * self.half_nsp, y * self.half_sp)
        } else {
            match self.twist {
                Twist::Zero => (x, y, f.z),
                // RotX: (x, y, z) -> (x, -s z, s y).
                Twist::Half { sp, nsp, .. } => (x, f.z * nsp, y * sp),
                Twist::Any(r) => (x, y * r.c - f.z * r.s, y * r.s + f.z * r.c),
            }
        };
        // n += (a e_x) x f: n_y -= a f_z, n_z += a f_y.
        if !k.has(Shape::NO_A) {
            let a = self.a_ang;
            let fy = y.dup_hi();
            y -= z.dup_hi() * a;
            z += fy * a;
        }
        Spatial { x, y, z }
    }

    /// `X_i^T I X_i`: a projected inertia about o_i in frame {i}, about o_{i-1} in frame
    /// {i-1}, `q` the joint's rotation.
    #[inline(always)]
    pub fn inertia_to_parent(&self, q: &Rot, i: &ProjectedInertia) -> ArticulatedInertia {
        self.inertia_to_parent_as(q, i, Shape::NONE)
    }

    /// [`LinkFrame::inertia_to_parent`] for a link of shape `k` (the same operations: the
    /// translations are skipped exactly where a or d is zero, known or tested).
    #[inline(always)]
    pub fn inertia_to_parent_as(&self, q: &Rot, i: &ProjectedInertia, k: Shape) -> ArticulatedInertia {
        let known = k.has(Shape::KNOWN);
        let mut o = i.rot_z(q);
        if if known { !k.has(Shape::NO_D) } else { self.d != 0.0 } {
            o = o.trans_z(self.d);
        }
        let full = if k.has(Shape::ZERO_TWIST) {
            o.to_full()
        } else if k.has(Shape::HALF_TWIST) {
            o.rot_x_half(self.half_sp.lo())
        } else {
            match self.twist {
                Twist::Zero => o.to_full(),
                Twist::Half { s, .. } => o.rot_x_half(s),
                Twist::Any(r) => rot_x_any(&o, &r),
            }
        };
        if if known { !k.has(Shape::NO_A) } else { self.a != 0.0 } {
            full.translated_x(self.a)
        } else {
            full
        }
    }
}

/// The full inertia of `o`, rotated by RotX(r) for a general twist (out of line: none of this
/// repository's arms has one).
#[cold]
#[inline(never)]
fn rot_x_any(o: &ProjectedInertia, r: &Rot) -> ArticulatedInertia {
    let f = o.to_full().to_inertia();
    ArticulatedInertia::from_inertia(&Inertia { a: f.a.rot_x(r), h: mat_rot_x(&f.h, r), m: f.m.rot_x(r) })
}

#[cfg(test)]
mod tests {
    use super::super::testing::{m6, random_inertia, v6};
    use super::*;
    use crate::dynamics::reference::spatial::link_transform;
    use crate::Vec3;
    use rand::{Rng, SeedableRng};

    /// The transforms of vectors, projected inertias and their products, for every shape a
    /// link can be declared (none, or its own), against the reference's Plucker matrices, for
    /// each twist kind with a = 0, d = 0, both and neither; and a shape gives the general
    /// transform's values bit for bit (zero lanes up to their sign).
    #[test]
    fn link_frames_match_the_reference_transforms() {
        let mut r = rand::rngs::SmallRng::seed_from_u64(7);
        let h = core::f64::consts::FRAC_PI_2;
        for alpha in [0.0, h, -h, 0.3, -2.0] {
            for (a, d) in [(0.0, 0.0), (0.87, 0.0), (0.0, 0.76), (0.21, -0.13)] {
                let row = DhRow { alpha_prev: alpha, a_prev: a, d };
                let frame = LinkFrame::new(&row);
                let own = Shape::of(&row, frame.twist());
                assert_eq!(own.has(Shape::NO_A), a == 0.0);
                assert_eq!(own.has(Shape::NO_D), d == 0.0);
                assert_eq!(own.has(Shape::ZERO_TWIST), alpha == 0.0);
                assert_eq!(own.has(Shape::HALF_TWIST), alpha.abs() == h);
                for _ in 0..20 {
                    let q: f64 = r.gen_range(-4.0..4.0);
                    let rot = Rot::new(q.sin(), q.cos());
                    let x = link_transform(&row, q);
                    let mut g = || Vec3::new(r.gen_range(-3.0..3.0), r.gen_range(-3.0..3.0), r.gen_range(-3.0..3.0));
                    let m = Spatial::new(&g(), &g());
                    let i = random_inertia(&mut r);
                    let ai = ArticulatedInertia::from_inertia(&i);
                    assert_eq!(ai.to_inertia(), i);
                    // Projection: I - U U^T / D with U = I e_z.
                    let u = ai.column_z();
                    assert_eq!(v6(&u), m6(&i).column(2));
                    let p = ai.project_z(&u, 1.0 / u.z.lo());
                    let full = m6(&p.to_full().to_inertia());
                    let want = m6(&i) - v6(&u) * v6(&u).transpose() / u.z.lo();
                    assert!((full - want).abs().max() < 1e-13 * want.abs().max());
                    // (I - U U^T / D) c for c without z components.
                    let c = Spatial { z: Pair::ZERO, ..m };
                    assert!((v6(&p.mul_xy(&c)) - full * v6(&c)).abs().max() < 1e-13 * full.abs().max());
                    let want_i = x.transpose() * full * x;
                    for k in [Shape::NONE, own] {
                        let e = (v6(&frame.motion_to_child_as(&rot, &m, k)) - x * v6(&m)).abs().max();
                        assert!(e < 1e-14, "motion alpha {alpha} a {a} d {d}: {e:e}");
                        let e = (v6(&frame.force_to_parent_as(&rot, &m, k)) - x.transpose() * v6(&m)).abs().max();
                        assert!(e < 1e-14, "force alpha {alpha} a {a} d {d}: {e:e}");
                        let got = m6(&frame.inertia_to_parent_as(&rot, &p, k).to_inertia());
                        let e = (got - want_i).abs().max() / want_i.abs().max();
                        assert!(e < 1e-14, "inertia alpha {alpha} a {a} d {d}: {e:e}");
                    }
                    assert_eq!(frame.motion_to_child_as(&rot, &m, own), frame.motion_to_child(&rot, &m));
                    assert_eq!(frame.force_to_parent_as(&rot, &m, own), frame.force_to_parent(&rot, &m));
                    let bits = |i: &ArticulatedInertia| m6(&i.to_inertia()).map(f64::to_bits);
                    assert_eq!(
                        bits(&frame.inertia_to_parent_as(&rot, &p, own)),
                        bits(&frame.inertia_to_parent(&rot, &p))
                    );
                }
            }
        }
    }
}
