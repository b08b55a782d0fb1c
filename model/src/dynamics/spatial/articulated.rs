//! Articulated-body inertias in the lane layout of the articulated-body algorithm's pass 2:
//! `I^A` with its rigid links added, its projection `I^a = I^A - U U^T / D` across a
//! revolute-z joint (Featherstone Eq. 7.43), and the pieces of the transform of `I^a` to the
//! parent frame (rotations about z, translations along x and z, Eq. 2.66).

use super::{Inertia, RigidInertia, Rot, Spatial, Sym3};
use crate::simd::Pair;
use crate::Mat3;

/// A spatial inertia `[[A, H], [H^T, M]]` in lane pairs, the layout of the articulated
/// inertias of the algorithm's pass 2: A and M entry by entry, `(A_jk, M_jk)` (they rotate
/// alike); H's rows 0 and 1 column by column, `(H_0k, H_1k)` (a rotation about z mixes them
/// within a pair), its row 2 as plain entries.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ArticulatedInertia {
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

impl ArticulatedInertia {
    pub(super) fn from_inertia(i: &Inertia) -> ArticulatedInertia {
        let (a, m, h) = (&i.a, &i.m, &i.h);
        ArticulatedInertia {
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

    pub(super) fn to_inertia(self) -> Inertia {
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
            h: Mat3::new(c[0].lo(), c[1].lo(), c[2].lo(), c[0].hi(), c[1].hi(), c[2].hi(), h2[0], h2[1], h2[2]),
            m: sym(Pair::hi),
        }
    }

    /// `self += ` a link's rigid inertia.
    #[inline(always)]
    pub fn add_rigid(&mut self, r: &RigidInertia) {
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
    pub fn project_z(&self, u: &Spatial, inv_d: f64) -> ProjectedInertia {
        let (wx, wy, wz) = (u.x * inv_d, u.y * inv_d, u.z * inv_d);
        let hi = |p: Pair| Pair::new(0.0, p.hi());
        // (U_ang,0 / D, U_ang,1 / D)
        let w01 = Pair::lo_of(wx, wy);
        ProjectedInertia {
            xx: self.xx - wx * u.x,
            yy: self.yy - wy * u.y,
            xy: self.xy - wx * u.y,
            xz: hi(self.xz - wx * u.z),
            yz: hi(self.yz - wy * u.z),
            zz: hi(self.zz - wz * u.z),
            hc: [self.hc[0] - w01 * u.x.dup_hi(), self.hc[1] - w01 * u.y.dup_hi(), self.hc[2] - w01 * u.z.dup_hi()],
        }
    }

    /// This inertia (in a frame whose origin is at `(t, 0, 0)` of the target frame, same
    /// axes) about the target origin: with P = [p]x, `H' = H + P M`,
    /// `A' = A + P H^T + H P^T + P M P^T` (Featherstone Eq. 2.66 written out); A's entries are
    /// the angular lanes, M is unchanged.
    #[inline(always)]
    pub(super) fn translated_x(&self, t: f64) -> ArticulatedInertia {
        let (c, h2) = (&self.hc, &self.h2);
        let (t2, tt) = (t * t, 2.0 * t);
        let (mxy, myy, myz, mzz) = (self.xy.hi(), self.yy.hi(), self.yz.hi(), self.zz.hi());
        // H's row 1 -= t (M_xz, M_yz, M_zz): the M lanes, times (0, -t).
        let nt = Pair::new(0.0, -t);
        ArticulatedInertia {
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

/// [`ArticulatedInertia`] projected across a revolute-z joint, `I - U U^T / D`: A's angular-z row and
/// column and H's row 2 vanish; `xz`, `yz`, `zz` hold M's entries only (angular lanes 0).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ProjectedInertia {
    pub xx: Pair,
    pub yy: Pair,
    pub xy: Pair,
    pub xz: Pair,
    pub yz: Pair,
    pub zz: Pair,
    /// `(H_0k, H_1k)`.
    pub hc: [Pair; 3],
}

impl ProjectedInertia {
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
    pub(super) fn rot_z(&self, r: &Rot) -> ProjectedInertia {
        let (m, h) = ((self.xx + self.yy) * 0.5, (self.xx - self.yy) * 0.5);
        let (p, q) = (h * r.c2 - self.xy * r.s2, h * r.s2 + self.xy * r.c2);
        let (c, s) = (r.c, r.s);
        let sn = Pair::new(-s, s);
        let rows = |p: Pair| p * c + p.swap() * sn;
        let (q0, q1, q2) = (rows(self.hc[0]), rows(self.hc[1]), rows(self.hc[2]));
        ProjectedInertia {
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
    /// Eq. 2.66 written out as [`ArticulatedInertia::translated_x`]; A's z row and column stay zero
    /// since H's row 2 is.
    #[inline(always)]
    pub(super) fn trans_z(&self, t: f64) -> ProjectedInertia {
        let h = &self.hc;
        let (t2, tt) = (t * t, 2.0 * t);
        let (mxx, mxy, myy) = (self.xx.hi(), self.xy.hi(), self.yy.hi());
        // H's row 0 -= t (M_xy, M_yy, M_yz), row 1 += t (M_xx, M_xy, M_xz).
        let nt = Pair::new(-t, t);
        ProjectedInertia {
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
    pub(super) fn rot_x_half(&self, s: f64) -> ArticulatedInertia {
        let h = &self.hc;
        ArticulatedInertia {
            xx: self.xx,
            yy: self.zz,
            zz: self.yy,
            xy: self.xz * -s,
            xz: self.xy * s,
            yz: -self.yz,
            // H's new row 0 is (H_00, -s H_02, s H_01), row 1 zero, row 2 (s H_10, -H_12, H_11).
            hc: [h[0] * Pair::new(1.0, 0.0), h[2] * Pair::new(-s, 0.0), h[1] * Pair::new(s, 0.0)],
            h2: [s * h[0].hi(), -h[2].hi(), h[1].hi()],
        }
    }

    #[inline(always)]
    pub(super) fn to_full(self) -> ArticulatedInertia {
        ArticulatedInertia {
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
