//! Spatial (6-D) vectors and inertias in the link frames of the modified D-H convention, and
//! the transform of each between link frame {i} and its parent {i-1} (Featherstone, *Rigid
//! Body Dynamics Algorithms*, 2008, Ch. 2; the link frames are those of Sec. 2.1).
//!
//! Conventions: a motion vector is (angular velocity w, velocity v of the frame origin), a
//! force vector (moment n about the frame origin, force f), both in the frame's axes. A
//! spatial inertia is `[[A, H], [H^T, M]]` so that the momentum of motion (w, v) is
//! `(A w + H v, H^T w + M v)`; for a rigid body of mass m, CoM c and CoM inertia I_c
//! (Featherstone Eq. 2.63): `A = I_c + m (|c|^2 1 - c c^T)`, `H = m [c]x`, `M = m 1`.
//!
//! Layout, in two-lane [`Pair`]s: a spatial vector ([`Spatial`]) as `(w_x, v_x)`,
//! `(w_y, v_y)`, `(w_z, v_z)`, since a rotation transforms both parts alike; an articulated
//! inertia ([`PairInertia`], projected [`PairProjected`]) as `(A_jk, M_jk)` for the same
//! reason, H's rows 0 and 1 as column pairs `(H_0k, H_1k)` (a rotation about z mixes them
//! within the pair), its row 2 as plain entries. Rotations are then lane by lane; the
//! translations, which carry angular into linear parts (or M into A), are the only lane
//! crossings. [`Inertia`] is the plain layout (rigid inertias, tests, the general twist).
//!
//! The D-H transform `T(i-1,i) = RotX(alpha) TransX(a) RotZ(q) TransZ(d)` is applied as the
//! chain TransX(a), RotX(alpha), TransZ(d), RotZ(q) (RotX and TransX commute, RotZ and TransZ
//! too), each factor written out: a rotation about a coordinate axis mixes two coordinates, a
//! translation along one axis touches a few entries (Eq. 2.66 for an inertia); alpha = 0 skips
//! its factor and +-90 deg (the paper's arm has alpha in {0, +-90 deg}) is a signed
//! permutation. A vector's translations are applied also for a = 0 or d = 0 (a branch costs
//! more than their products) unless the link's [`Shape`] is known ahead (a constant, so that
//! no branch is left); an inertia's are skipped there (about 25 flops each).

use crate::params::{DhRow, LinkInertia};
use crate::simd::Pair;
use crate::{Mat3, Vec3};

/// A motion or force vector (see the module docs for which part is which), one [`Pair`]
/// `[angular, linear]` per coordinate: x, y, z.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Spatial {
    pub x: Pair,
    pub y: Pair,
    pub z: Pair,
}

impl Spatial {
    pub const ZERO: Spatial = Spatial {
        x: Pair::ZERO,
        y: Pair::ZERO,
        z: Pair::ZERO,
    };

    #[inline(always)]
    pub fn new(ang: &Vec3, lin: &Vec3) -> Spatial {
        Spatial {
            x: Pair::new(ang.x, lin.x),
            y: Pair::new(ang.y, lin.y),
            z: Pair::new(ang.z, lin.z),
        }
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
        Spatial {
            x: self.x + o.x,
            y: self.y + o.y,
            z: self.z + o.z,
        }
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
        Spatial {
            x: self.x * k,
            y: self.y * k,
            z: self.z * k,
        }
    }
}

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
    #[inline(always)]
    pub fn from_mat(m: &Mat3) -> Sym3 {
        Sym3 {
            xx: m[(0, 0)],
            yy: m[(1, 1)],
            zz: m[(2, 2)],
            xy: m[(0, 1)],
            xz: m[(0, 2)],
            yz: m[(1, 2)],
        }
    }

    #[inline(always)]
    pub fn to_mat(&self) -> Mat3 {
        Mat3::new(
            self.xx, self.xy, self.xz, self.xy, self.yy, self.yz, self.xz, self.yz, self.zz,
        )
    }

    #[inline(always)]
    pub fn mul_vec(&self, v: &Vec3) -> Vec3 {
        Vec3::new(
            self.xx * v.x + self.xy * v.y + self.xz * v.z,
            self.xy * v.x + self.yy * v.y + self.yz * v.z,
            self.xz * v.x + self.yz * v.y + self.zz * v.z,
        )
    }

    /// `R S R^T` for R = RotX (the same as [`Sym3::rot_z`] with x, y, z relabelled y, z, x).
    #[inline(always)]
    fn rot_x(&self, r: &Rot) -> Sym3 {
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
        Rot {
            c,
            s,
            c2: c * c - s * s,
            s2: 2.0 * s * c,
            cp: Pair::new(c, c),
            sp: Pair::new(s, s),
        }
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

/// Spatial inertia `[[A, H], [H^T, M]]` about the frame origin (kg m^2, kg m, kg).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Inertia {
    pub a: Sym3,
    pub h: Mat3,
    pub m: Sym3,
}

impl Inertia {
    /// A rigid link (mass, CoM and CoM inertia in its own frame), Featherstone Eq. 2.63.
    #[inline(always)]
    pub fn rigid(l: &LinkInertia) -> Inertia {
        let mut i = Inertia::default();
        i.add_rigid(l);
        i
    }

    /// `self += ` the rigid inertia of link `l`.
    #[inline(always)]
    pub fn add_rigid(&mut self, l: &LinkInertia) {
        self.add_rigid_terms(&RigidTerms::new(l));
    }

    /// `self += ` the rigid inertia of a link from its precomputed terms (the same operations
    /// as [`Inertia::add_rigid`], bit for bit).
    #[inline(always)]
    pub fn add_rigid_terms(&mut self, r: &RigidTerms) {
        let a = &mut self.a;
        a.xx += r.a.xx;
        a.yy += r.a.yy;
        a.zz += r.a.zz;
        a.xy += r.a.xy;
        a.xz += r.a.xz;
        a.yz += r.a.yz;
        // H = m [c]x.
        let (mc, h) = (&r.mc, &mut self.h);
        h[(0, 1)] -= mc.z;
        h[(0, 2)] += mc.y;
        h[(1, 0)] += mc.z;
        h[(1, 2)] -= mc.x;
        h[(2, 0)] -= mc.y;
        h[(2, 1)] += mc.x;
        self.m.xx += r.m;
        self.m.yy += r.m;
        self.m.zz += r.m;
    }

    /// Momentum `I v` of motion `v` (or the force `I a`).
    #[inline(always)]
    pub fn mul(&self, v: &Spatial) -> Spatial {
        let (w, u) = (v.ang(), v.lin());
        Spatial::new(
            &(self.a.mul_vec(&w) + self.h * u),
            &(self.h.tr_mul(&w) + self.m.mul_vec(&u)),
        )
    }
}

/// A link's rigid spatial inertia (Featherstone Eq. 2.63) as [`Inertia::add_rigid_terms`]
/// adds it: `A = I_c + m (|c|^2 1 - c c^T)` entry by entry, `m c` (H = [m c]x) and m. Constant
/// for a link, so the articulated-body algorithm can take it precomputed.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RigidTerms {
    /// A (kg m^2).
    pub a: Sym3,
    /// m c (kg m).
    pub mc: Vec3,
    /// m (kg).
    pub m: f64,
}

impl RigidTerms {
    #[inline(always)]
    pub fn new(l: &LinkInertia) -> RigidTerms {
        let (m, c) = (l.mass, l.com);
        let mc = c * m;
        let ic = &l.inertia_com;
        RigidTerms {
            a: Sym3 {
                xx: ic[(0, 0)] + mc.y * c.y + mc.z * c.z,
                yy: ic[(1, 1)] + mc.x * c.x + mc.z * c.z,
                zz: ic[(2, 2)] + mc.x * c.x + mc.y * c.y,
                xy: ic[(0, 1)] - mc.x * c.y,
                xz: ic[(0, 2)] - mc.x * c.z,
                yz: ic[(1, 2)] - mc.y * c.z,
            },
            mc,
            m,
        }
    }
}

/// What the rigid-body bias force `p = v x* (I v)` (Featherstone Eq. 2.32, a link's velocity
/// product force) needs of a link, laid out for [`Pair`] lanes: with CoM velocity
/// `v_c = v + w x c`, `(I_c w, m v_c) = sum_k K_jk (w_k | v_k)` row by row (`k[j][k]`,
/// `(I_c,jk, m or +-m c_l)`), then `(n', f) = w x (I_c w, m v_c)` in both lanes and
/// `n = n' + c x f`. Constant for a link.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct BiasTerms {
    k: [[Pair; 3]; 3],
    /// `(c_x, 0)`, `(c_y, 0)`, `(c_z, 0)` (m).
    c: [Pair; 3],
}

impl BiasTerms {
    pub fn new(l: &LinkInertia) -> BiasTerms {
        let (m, c, ic) = (l.mass, l.com, &l.inertia_com);
        let mc = c * m;
        let p = Pair::new;
        BiasTerms {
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
    pub fn bias(&self, v: &Spatial) -> Spatial {
        let k = &self.k;
        let (wx, wy, wz) = (v.x.dup_lo(), v.y.dup_lo(), v.z.dup_lo());
        let gx = k[0][0] * v.x + k[0][1] * wy + k[0][2] * wz;
        let gy = k[1][0] * wx + k[1][1] * v.y + k[1][2] * wz;
        let gz = k[2][0] * wx + k[2][1] * wy + k[2][2] * v.z;
        let (fx, fy, fz) = (wy * gz - wz * gy, wz * gx - wx * gz, wx * gy - wy * gx);
        let (c, hx, hy, hz) = (&self.c, fx.dup_hi(), fy.dup_hi(), fz.dup_hi());
        Spatial {
            x: fx + c[1] * hz - c[2] * hy,
            y: fy + c[2] * hx - c[0] * hz,
            z: fz + c[0] * hy - c[1] * hx,
        }
    }
}

/// A spatial inertia `[[A, H], [H^T, M]]` in lane pairs, the layout of the articulated
/// inertias of the algorithm's pass 2: A and M entry by entry, `(A_jk, M_jk)` (they rotate
/// alike); H's rows 0 and 1 column by column, `(H_0k, H_1k)` (a rotation about z mixes them
/// within a pair), its row 2 as plain entries.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PairInertia {
    pub xx: Pair,
    pub yy: Pair,
    pub zz: Pair,
    pub xy: Pair,
    pub xz: Pair,
    pub yz: Pair,
    /// `(H_0k, H_1k)`.
    pub hc: [Pair; 3],
    /// `H_2k`.
    pub h2: [f64; 3],
}

impl PairInertia {
    pub fn from_inertia(i: &Inertia) -> PairInertia {
        let (a, m, h) = (&i.a, &i.m, &i.h);
        PairInertia {
            xx: Pair::new(a.xx, m.xx),
            yy: Pair::new(a.yy, m.yy),
            zz: Pair::new(a.zz, m.zz),
            xy: Pair::new(a.xy, m.xy),
            xz: Pair::new(a.xz, m.xz),
            yz: Pair::new(a.yz, m.yz),
            hc: core::array::from_fn(|k| Pair::new(h[(0, k)], h[(1, k)])),
            h2: [h[(2, 0)], h[(2, 1)], h[(2, 2)]],
        }
    }

    pub fn to_inertia(&self) -> Inertia {
        let sym = |f: fn(Pair) -> f64| Sym3 {
            xx: f(self.xx),
            yy: f(self.yy),
            zz: f(self.zz),
            xy: f(self.xy),
            xz: f(self.xz),
            yz: f(self.yz),
        };
        let (c, h2) = (&self.hc, &self.h2);
        Inertia {
            a: sym(Pair::lo),
            h: Mat3::new(
                c[0].lo(),
                c[1].lo(),
                c[2].lo(),
                c[0].hi(),
                c[1].hi(),
                c[2].hi(),
                h2[0],
                h2[1],
                h2[2],
            ),
            m: sym(Pair::hi),
        }
    }

    /// `self += ` a link's rigid inertia ([`RigidPairs`]).
    #[inline(always)]
    pub fn add_rigid(&mut self, r: &RigidPairs) {
        self.xx += r.am[0];
        self.yy += r.am[1];
        self.zz += r.am[2];
        self.xy += r.am[3];
        self.xz += r.am[4];
        self.yz += r.am[5];
        for k in 0..3 {
            self.hc[k] += r.hc[k];
            self.h2[k] += r.h2[k];
        }
    }

    /// Column of angular z (`I e_z`, the joint's motion subspace in its own frame).
    #[inline(always)]
    pub fn column_z(&self) -> Spatial {
        Spatial {
            x: Pair::new(self.xz.lo(), self.h2[0]),
            y: Pair::new(self.yz.lo(), self.h2[1]),
            z: Pair::new(self.zz.lo(), self.h2[2]),
        }
    }

    /// `I - U U^T / D` with `U = I e_z`, `D = U_z` and `inv_d = 1 / D` (Featherstone Eq. 7.43
    /// for a revolute-z joint): A and M lane by lane, `H -= U_ang U_lin^T / D`.
    #[inline(always)]
    pub fn project_z(&self, u: &Spatial, inv_d: f64) -> PairProjected {
        let (wx, wy, wz) = (u.x * inv_d, u.y * inv_d, u.z * inv_d);
        let hi = |p: Pair| Pair::new(0.0, p.hi());
        // (U_ang,0 / D, U_ang,1 / D)
        let w01 = Pair::lo_of(wx, wy);
        PairProjected {
            xx: self.xx - wx * u.x,
            yy: self.yy - wy * u.y,
            xy: self.xy - wx * u.y,
            xz: hi(self.xz - wx * u.z),
            yz: hi(self.yz - wy * u.z),
            zz: hi(self.zz - wz * u.z),
            hc: [
                self.hc[0] - w01 * u.x.dup_hi(),
                self.hc[1] - w01 * u.y.dup_hi(),
                self.hc[2] - w01 * u.z.dup_hi(),
            ],
        }
    }

    /// This inertia (in a frame whose origin is at `(t, 0, 0)` of the target frame, same
    /// axes) about the target origin: with P = [p]x, `H' = H + P M`,
    /// `A' = A + P H^T + H P^T + P M P^T` (Featherstone Eq. 2.66 written out); A's entries are
    /// the angular lanes, M is unchanged.
    #[inline(always)]
    fn translated_x(&self, t: f64) -> PairInertia {
        let (c, h2) = (&self.hc, &self.h2);
        let (t2, tt) = (t * t, 2.0 * t);
        let (mxy, myy, myz, mzz) = (self.xy.hi(), self.yy.hi(), self.yz.hi(), self.zz.hi());
        // H's row 1 -= t (M_xz, M_yz, M_zz): the M lanes, times (0, -t).
        let nt = Pair::new(0.0, -t);
        PairInertia {
            xx: self.xx,
            xy: self.xy.add_lo(-t * c[2].lo()),
            xz: self.xz.add_lo(t * c[1].lo()),
            yy: self.yy.add_lo(t2 * mzz - tt * c[2].hi()),
            zz: self.zz.add_lo(tt * h2[1] + t2 * myy),
            yz: self.yz.add_lo(t * (c[1].hi() - h2[2]) - t2 * myz),
            hc: [c[0] + self.xz * nt, c[1] + self.yz * nt, c[2] + self.zz * nt],
            h2: [h2[0] + t * mxy, h2[1] + t * myy, h2[2] + t * myz],
        }
    }
}

/// A link's rigid inertia as [`PairInertia::add_rigid`] adds it: `(A_jk, M_jk)` with
/// `A = I_c + m (|c|^2 1 - c c^T)`, `M = m 1` (Featherstone Eq. 2.63), and `H = [m c]x` in
/// the layout of [`PairInertia`].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RigidPairs {
    am: [Pair; 6],
    hc: [Pair; 3],
    h2: [f64; 3],
}

impl RigidPairs {
    pub fn new(l: &LinkInertia) -> RigidPairs {
        let r = RigidTerms::new(l);
        let (a, m, mc) = (&r.a, r.m, &r.mc);
        let p = Pair::new;
        RigidPairs {
            am: [
                p(a.xx, m),
                p(a.yy, m),
                p(a.zz, m),
                p(a.xy, 0.0),
                p(a.xz, 0.0),
                p(a.yz, 0.0),
            ],
            hc: [p(0.0, mc.z), p(-mc.z, 0.0), p(mc.y, -mc.x)],
            h2: [-mc.y, mc.x, 0.0],
        }
    }
}

/// [`PairInertia`] projected across a revolute-z joint, `I - U U^T / D`: A's angular-z row and
/// column and H's row 2 vanish; `xz`, `yz`, `zz` hold M's entries only (angular lanes 0).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PairProjected {
    pub xx: Pair,
    pub yy: Pair,
    pub xy: Pair,
    pub xz: Pair,
    pub yz: Pair,
    pub zz: Pair,
    /// `(H_0k, H_1k)`.
    pub hc: [Pair; 3],
}

impl PairProjected {
    /// `(I - U U^T / D) c` for a `c` with zero z components (the `c_i` of a revolute-z joint):
    /// `(A w + H v, H^T w + M v)`, the A and M products lane by lane.
    #[inline(always)]
    pub fn mul_xy(&self, c: &Spatial) -> Spatial {
        let h = &self.hc;
        // (H v)_0, (H v)_1.
        let hv = h[0] * c.x.dup_hi() + h[1] * c.y.dup_hi();
        // (H_0k w_x, H_1k w_y), summed: (H^T w)_k.
        let w = Pair::lo_of(c.x, c.y);
        let (t0, t1, t2) = (h[0] * w, h[1] * w, h[2] * w);
        let htw01 = Pair::lo_of(t0, t1) + Pair::hi_of(t0, t1);
        Spatial {
            x: self.xx * c.x + self.xy * c.y + Pair::lo_of(hv, htw01),
            y: self.xy * c.x + self.yy * c.y + Pair::hi_of(hv, htw01),
            z: self.xz * c.x + self.yz * c.y + Pair::new(0.0, t2.sum()),
        }
    }

    /// `R I R^T` for R = RotZ(r): the 2x2 blocks of A and M by the double angle, lane by
    /// lane; M's z column as a vector; H rows (within each pair), then columns.
    #[inline(always)]
    fn rot_z(&self, r: &Rot) -> PairProjected {
        let (m, h) = ((self.xx + self.yy) * 0.5, (self.xx - self.yy) * 0.5);
        let (p, q) = (h * r.c2 - self.xy * r.s2, h * r.s2 + self.xy * r.c2);
        let (c, s) = (r.c, r.s);
        let sn = Pair::new(-s, s);
        let rows = |p: Pair| p * c + p.swap() * sn;
        let (q0, q1, q2) = (rows(self.hc[0]), rows(self.hc[1]), rows(self.hc[2]));
        PairProjected {
            xx: m + p,
            yy: m - p,
            xy: q,
            xz: self.xz * c - self.yz * s,
            yz: self.xz * s + self.yz * c,
            zz: self.zz,
            hc: [q0 * c - q1 * s, q0 * s + q1 * c, q2],
        }
    }

    /// Reference point moved along z by `t` (this frame's origin at `(0, 0, t)`), Featherstone
    /// Eq. 2.66 written out as [`PairInertia::translated_x`]; A's z row and column stay zero
    /// since H's row 2 is.
    #[inline(always)]
    fn trans_z(&self, t: f64) -> PairProjected {
        let h = &self.hc;
        let (t2, tt) = (t * t, 2.0 * t);
        let (mxx, mxy, myy) = (self.xx.hi(), self.xy.hi(), self.yy.hi());
        // H's row 0 -= t (M_xy, M_yy, M_yz), row 1 += t (M_xx, M_xy, M_xz).
        let nt = Pair::new(-t, t);
        PairProjected {
            xx: self.xx.add_lo(t2 * myy - tt * h[1].lo()),
            yy: self.yy.add_lo(tt * h[0].hi() + t2 * mxx),
            xy: self.xy.add_lo(t * (h[0].lo() - h[1].hi()) - t2 * mxy),
            hc: [
                h[0] + Pair::hi_of(self.xy, self.xx) * nt,
                h[1] + Pair::hi_of(self.yy, self.xy) * nt,
                h[2] + Pair::hi_of(self.yz, self.xz) * nt,
            ],
            ..*self
        }
    }

    /// The full inertia, rotated by RotX(+-90 deg) (`s` = sin alpha = +-1): coordinates
    /// (x, y, z) -> (x, -s z, s y), a signed permutation of the pairs and of H.
    #[inline(always)]
    fn rot_x_half(&self, s: f64) -> PairInertia {
        let h = &self.hc;
        PairInertia {
            xx: self.xx,
            yy: self.zz,
            zz: self.yy,
            xy: self.xz * -s,
            xz: self.xy * s,
            yz: -self.yz,
            // H's new row 0 is (H_00, -s H_02, s H_01), row 1 zero, row 2 (s H_10, -H_12, H_11).
            hc: [
                h[0] * Pair::new(1.0, 0.0),
                h[2] * Pair::new(-s, 0.0),
                h[1] * Pair::new(s, 0.0),
            ],
            h2: [s * h[0].hi(), -h[2].hi(), h[1].hi()],
        }
    }

    #[inline(always)]
    fn to_full(self) -> PairInertia {
        PairInertia {
            xx: self.xx,
            yy: self.yy,
            zz: self.zz,
            xy: self.xy,
            xz: self.xz,
            yz: self.yz,
            hc: self.hc,
            h2: [0.0; 3],
        }
    }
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
        Twist::Half {
            s,
            sp: Pair::new(s, s),
            nsp: Pair::new(-s, -s),
        }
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
/// where it is a constant ([`LinkTransform::motion_to_child_as`]): the twist 0 or +-90 deg,
/// a = 0, d = 0 (each a flag; with [`Shape::KNOWN`] their absence says the opposite, for the
/// inertia's translations; [`Shape::NONE`] knows nothing and is
/// [`LinkTransform::motion_to_child`] itself). A translation by zero is skipped: with finite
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
    fn has(self, flag: u8) -> bool {
        self.0 & flag != 0
    }
}

/// The transform between link frame {i} and its parent {i-1} at joint angle q.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinkTransform {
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
    /// cos q, sin q.
    pub q: Rot,
}

impl LinkTransform {
    /// From a D-H row and sin, cos of the joint angle.
    #[inline(always)]
    pub fn new(row: &DhRow, s: f64, c: f64) -> LinkTransform {
        LinkTransform::with_twist(row, Twist::new(row.alpha_prev), s, c)
    }

    /// [`LinkTransform::new`] with the row's twist given (`Twist::new(row.alpha_prev)`).
    #[inline(always)]
    pub fn with_twist(row: &DhRow, twist: Twist, s: f64, c: f64) -> LinkTransform {
        let (half_sp, half_nsp) = match twist {
            Twist::Half { sp, nsp, .. } => (sp, nsp),
            _ => (Pair::ZERO, Pair::ZERO),
        };
        LinkTransform {
            a: row.a_prev,
            d: row.d,
            a_lin: Pair::new(0.0, row.a_prev),
            a_ang: Pair::new(row.a_prev, 0.0),
            d_lin: Pair::new(0.0, row.d),
            d_ang: Pair::new(row.d, 0.0),
            twist,
            half_sp,
            half_nsp,
            q: Rot::new(s, c),
        }
    }

    /// A motion vector of frame {i-1} expressed in frame {i} (`X_i m`).
    #[inline(always)]
    pub fn motion_to_child(&self, m: &Spatial) -> Spatial {
        self.motion_to_child_as(m, Shape::NONE)
    }

    /// [`LinkTransform::motion_to_child`] for a link of shape `k` (this link's
    /// [`Shape::of`], or less).
    #[inline(always)]
    pub fn motion_to_child_as(&self, m: &Spatial, k: Shape) -> Spatial {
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
        let r = &self.q;
        Spatial {
            x: x * r.cp + y * r.sp,
            y: y * r.cp - x * r.sp,
            z,
        }
    }

    /// A force vector of frame {i} expressed in frame {i-1} (`X_i^T f`).
    #[inline(always)]
    pub fn force_to_parent(&self, f: &Spatial) -> Spatial {
        self.force_to_parent_as(f, Shape::NONE)
    }

    /// [`LinkTransform::force_to_parent`] for a link of shape `k` (as
    /// [`LinkTransform::motion_to_child_as`]).
    #[inline(always)]
    pub fn force_to_parent_as(&self, f: &Spatial, k: Shape) -> Spatial {
        let r = &self.q;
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
    /// {i-1}.
    #[inline(always)]
    pub fn inertia_to_parent(&self, i: &PairProjected) -> PairInertia {
        self.inertia_to_parent_as(i, Shape::NONE)
    }

    /// [`LinkTransform::inertia_to_parent`] for a link of shape `k` (the same operations:
    /// the translations are skipped exactly where a or d is zero, known or tested).
    #[inline(always)]
    pub fn inertia_to_parent_as(&self, i: &PairProjected, k: Shape) -> PairInertia {
        // (Many D-H rows have d = 0 or a = 0: skipping those translations, ~25 flops each,
        // pays for the branch.)
        let known = k.has(Shape::KNOWN);
        let mut o = i.rot_z(&self.q);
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

/// The full inertia of `o`, rotated by RotX(r) for a general twist (out of line: no arm in this
/// repository's arms, and it would crowd the registers of the others).
#[cold]
#[inline(never)]
fn rot_x_any(o: &PairProjected, r: &Rot) -> PairInertia {
    let f = o.to_full().to_inertia();
    PairInertia::from_inertia(&Inertia {
        a: f.a.rot_x(r),
        h: mat_rot_x(&f.h, r),
        m: f.m.rot_x(r),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Matrix6, Vector6};
    use rand::{Rng, SeedableRng};

    fn v6(s: &Spatial) -> Vector6<f64> {
        let (w, v) = (s.ang(), s.lin());
        Vector6::new(w.x, w.y, w.z, v.x, v.y, v.z)
    }

    fn m6(i: &Inertia) -> Matrix6<f64> {
        let mut m = Matrix6::zeros();
        m.fixed_view_mut::<3, 3>(0, 0).copy_from(&i.a.to_mat());
        m.fixed_view_mut::<3, 3>(0, 3).copy_from(&i.h);
        m.fixed_view_mut::<3, 3>(3, 0).copy_from(&i.h.transpose());
        m.fixed_view_mut::<3, 3>(3, 3).copy_from(&i.m.to_mat());
        m
    }

    fn skew(p: &Vec3) -> Mat3 {
        Mat3::new(0.0, -p.z, p.y, p.z, 0.0, -p.x, -p.y, p.x, 0.0)
    }

    /// Plucker motion transform from {i-1} to {i} (Featherstone Eq. 2.24), from the full
    /// rotation and origin of the D-H row.
    fn plucker(row: &DhRow, q: f64) -> Matrix6<f64> {
        let (sa, ca) = row.alpha_prev.sin_cos();
        let rx = Mat3::new(1.0, 0.0, 0.0, 0.0, ca, -sa, 0.0, sa, ca);
        let (s, c) = q.sin_cos();
        let rz = Mat3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0);
        let r = rx * rz; // axes of {i} in {i-1}
        let p = Vec3::new(row.a_prev, 0.0, 0.0) + rx * Vec3::new(0.0, 0.0, row.d);
        let mut x = Matrix6::zeros();
        let rt = r.transpose();
        x.fixed_view_mut::<3, 3>(0, 0).copy_from(&rt);
        x.fixed_view_mut::<3, 3>(3, 3).copy_from(&rt);
        x.fixed_view_mut::<3, 3>(3, 0).copy_from(&(-rt * skew(&p)));
        x
    }

    fn want_mul(i: &Inertia, c: &Spatial) -> Vector6<f64> {
        m6(i) * v6(c)
    }

    fn random_inertia(r: &mut impl Rng) -> Inertia {
        let mut g = || r.gen_range(-2.0..2.0);
        let b = Matrix6::from_fn(|_, _| g());
        let s = b * b.transpose() + Matrix6::identity();
        Inertia {
            a: Sym3::from_mat(&s.fixed_view::<3, 3>(0, 0).into_owned()),
            h: s.fixed_view::<3, 3>(0, 3).into_owned(),
            m: Sym3::from_mat(&s.fixed_view::<3, 3>(3, 3).into_owned()),
        }
    }

    #[test]
    fn link_transforms_match_the_plucker_matrices() {
        let mut r = rand::rngs::SmallRng::seed_from_u64(7);
        let h = core::f64::consts::FRAC_PI_2;
        for alpha in [0.0, h, -h, 0.3, -2.0] {
            for (a, d) in [(0.0, 0.0), (0.87, 0.0), (0.0, 0.76), (0.21, -0.13)] {
                let row = DhRow {
                    alpha_prev: alpha,
                    a_prev: a,
                    d,
                };
                let q: f64 = r.gen_range(-4.0..4.0);
                let t = LinkTransform::new(&row, q.sin(), q.cos());
                let x = plucker(&row, q);
                let m = Spatial::new(
                    &Vec3::new(r.gen_range(-3.0..3.0), r.gen_range(-3.0..3.0), r.gen_range(-3.0..3.0)),
                    &Vec3::new(r.gen_range(-3.0..3.0), r.gen_range(-3.0..3.0), r.gen_range(-3.0..3.0)),
                );
                let e = (v6(&t.motion_to_child(&m)) - x * v6(&m)).abs().max();
                assert!(e < 1e-14, "motion alpha {alpha} a {a} d {d}: {e:e}");
                let e = (v6(&t.force_to_parent(&m)) - x.transpose() * v6(&m)).abs().max();
                assert!(e < 1e-14, "force alpha {alpha} a {a} d {d}: {e:e}");
                let i = random_inertia(&mut r);
                // Projection: I - U U^T / D has a zero angular-z row and column.
                let pi = PairInertia::from_inertia(&i);
                assert_eq!(pi.to_inertia(), i);
                let u = pi.column_z();
                assert_eq!(v6(&u), m6(&i).column(2));
                let p = pi.project_z(&u, 1.0 / u.z.lo());
                let full = p.to_full().to_inertia();
                let want = m6(&i) - v6(&u) * v6(&u).transpose() / u.z.lo();
                assert!((m6(&full) - want).abs().max() < 1e-13 * want.abs().max());
                // Its transform to the parent.
                let want = x.transpose() * m6(&full) * x;
                let e = (m6(&t.inertia_to_parent(&p).to_inertia()) - want).abs().max() / want.abs().max();
                assert!(e < 1e-14, "inertia alpha {alpha} a {a} d {d}: {e:e}");
                // (I - U U^T / D) c for c without z components.
                let c = Spatial { z: Pair::ZERO, ..m };
                assert!((v6(&p.mul_xy(&c)) - want_mul(&full, &c)).abs().max() < 1e-13 * want.abs().max());
                // Momentum.
                assert!((v6(&i.mul(&m)) - m6(&i) * v6(&m)).abs().max() < 1e-13);
            }
        }
    }

    /// The transforms for a link's [`Shape`] give the general ones' values (zero lanes up to
    /// their sign), for each twist kind with a = 0, d = 0, both and neither.
    #[test]
    fn shaped_transforms_equal_general_ones() {
        let mut r = rand::rngs::SmallRng::seed_from_u64(0x5a);
        let h = core::f64::consts::FRAC_PI_2;
        for alpha in [0.0, h, -h, 0.7] {
            for (a, d) in [(0.0, 0.0), (0.3, 0.0), (0.0, 0.4), (0.3, 0.4)] {
                let row = DhRow {
                    alpha_prev: alpha,
                    a_prev: a,
                    d,
                };
                let k = Shape::of(&row, Twist::new(alpha));
                assert_eq!(k.has(Shape::NO_A), a == 0.0);
                assert_eq!(k.has(Shape::NO_D), d == 0.0);
                assert_eq!(k.has(Shape::ZERO_TWIST), alpha == 0.0);
                assert_eq!(k.has(Shape::HALF_TWIST), alpha.abs() == h);
                assert!(k.has(Shape::KNOWN));
                for _ in 0..50 {
                    let q: f64 = r.gen_range(-4.0..4.0);
                    let t = LinkTransform::new(&row, q.sin(), q.cos());
                    let mut g = || Vec3::new(r.gen_range(-3.0..3.0), r.gen_range(-3.0..3.0), r.gen_range(-3.0..3.0));
                    let m = Spatial::new(&g(), &g());
                    assert_eq!(t.motion_to_child_as(&m, k), t.motion_to_child(&m));
                    assert_eq!(t.force_to_parent_as(&m, k), t.force_to_parent(&m));
                    let p = PairInertia::from_inertia(&random_inertia(&mut r));
                    let p = p.project_z(&p.column_z(), 1.0 / p.column_z().z.lo());
                    let bits = |i: &PairInertia| m6(&i.to_inertia()).map(f64::to_bits);
                    assert_eq!(bits(&t.inertia_to_parent_as(&p, k)), bits(&t.inertia_to_parent(&p)));
                }
            }
        }
    }

    /// The bias force of [`BiasTerms`] is `v x* (I v)` with the textbook force cross product
    /// `v x* = [[w x, v x], [0, w x]]` (Featherstone Eq. 2.32) and rigid inertia (Eq. 2.63).
    #[test]
    fn bias_force_is_v_crossf_i_v() {
        let mut r = rand::rngs::SmallRng::seed_from_u64(3);
        for l in crate::params::paper_links() {
            for _ in 0..20 {
                let mut g = || Vec3::new(r.gen_range(-3.0..3.0), r.gen_range(-3.0..3.0), r.gen_range(-3.0..3.0));
                let v = Spatial::new(&g(), &g());
                let (w, u) = (v.ang(), v.lin());
                let mut crf = Matrix6::zeros();
                crf.fixed_view_mut::<3, 3>(0, 0).copy_from(&skew(&w));
                crf.fixed_view_mut::<3, 3>(0, 3).copy_from(&skew(&u));
                crf.fixed_view_mut::<3, 3>(3, 3).copy_from(&skew(&w));
                let want = crf * m6(&Inertia::rigid(&l)) * v6(&v);
                let got = v6(&BiasTerms::new(&l).bias(&v));
                assert!((got - want).abs().max() < 1e-13 * want.abs().max(), "{got} {want}");
            }
        }
    }

    /// `add_rigid_terms` of precomputed terms does exactly the operations of the written-out
    /// sum (the former `add_rigid`): bit for bit on a random inertia.
    #[test]
    fn precomputed_rigid_terms_add_bit_for_bit() {
        let mut r = rand::rngs::SmallRng::seed_from_u64(11);
        for l in crate::params::paper_links() {
            let start = random_inertia(&mut r);
            let (mut got, mut want) = (start, start);
            got.add_rigid_terms(&RigidTerms::new(&l));
            let (m, c) = (l.mass, l.com);
            let mc = c * m;
            let ic = &l.inertia_com;
            let a = &mut want.a;
            a.xx += ic[(0, 0)] + mc.y * c.y + mc.z * c.z;
            a.yy += ic[(1, 1)] + mc.x * c.x + mc.z * c.z;
            a.zz += ic[(2, 2)] + mc.x * c.x + mc.y * c.y;
            a.xy += ic[(0, 1)] - mc.x * c.y;
            a.xz += ic[(0, 2)] - mc.x * c.z;
            a.yz += ic[(1, 2)] - mc.y * c.z;
            let h = &mut want.h;
            h[(0, 1)] -= mc.z;
            h[(0, 2)] += mc.y;
            h[(1, 0)] += mc.z;
            h[(1, 2)] -= mc.x;
            h[(2, 0)] -= mc.y;
            h[(2, 1)] += mc.x;
            want.m.xx += m;
            want.m.yy += m;
            want.m.zz += m;
            let bits = |i: &Inertia| m6(i).map(f64::to_bits);
            assert_eq!(bits(&got), bits(&want));
            // The lane-pair layout's add does the same operations.
            let mut pairs = PairInertia::from_inertia(&start);
            pairs.add_rigid(&RigidPairs::new(&l));
            assert_eq!(bits(&pairs.to_inertia()), bits(&want));
        }
    }

    #[test]
    fn rigid_inertia_is_the_textbook_one() {
        let l = LinkInertia {
            mass: 3.0,
            com: Vec3::new(0.1, -0.4, 0.25),
            inertia_com: Mat3::new(0.5, 0.01, 0.02, 0.01, 0.6, 0.03, 0.02, 0.03, 0.7),
        };
        let i = m6(&Inertia::rigid(&l));
        let cx = skew(&l.com);
        let mut want = Matrix6::zeros();
        want.fixed_view_mut::<3, 3>(0, 0)
            .copy_from(&(l.inertia_com + cx * cx.transpose() * l.mass));
        want.fixed_view_mut::<3, 3>(0, 3).copy_from(&(cx * l.mass));
        want.fixed_view_mut::<3, 3>(3, 0).copy_from(&(cx.transpose() * l.mass));
        want.fixed_view_mut::<3, 3>(3, 3)
            .copy_from(&(Mat3::identity() * l.mass));
        assert!((i - want).abs().max() < 1e-15);
    }
}
