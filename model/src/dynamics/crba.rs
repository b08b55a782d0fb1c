//! Composite rigid body algorithm for the inertia matrix D(q), O(n^2), in world axes.
//!
//! Going from the tool to the base, the composite of links k..7 is kept as its mass, first
//! moment `h = sum m_i (c_i - o_k)` and second moment `I = sum I_ci + m_i S(c_i - o_k)` about
//! the joint origin o_k (S(r) = |r|^2 1 - r r^T), which keeps the numbers small. A unit rate of
//! joint k gives the composite a momentum `p = z_k x h` and an angular momentum about o_k
//! `L = I z_k`, so `D_jk = z_j . (L + (o_k - o_j) x p)` for j <= k, evaluated as
//! `z_j . (L + o_k x p) + (o_j x z_j) . p`.

use super::placement::Placements;
use super::spatial::Sym3;
use crate::{Mat7, Model, Vec3, N};

/// Inertia matrix D(q) (kg m^2) from the placements of q.
#[inline]
pub fn crba(model: &Model, p: &Placements) -> Mat7 {
    let mut d = Mat7::zeros();
    // v_j = o_j x z_j: with a = L + o_k x p (angular momentum about the world origin),
    // D_jk = z_j . (a - o_j x p) = z_j . a + v_j . p.
    let v: [Vec3; N] = core::array::from_fn(|j| p.origin[j].cross(&p.axis[j]));
    let mut m = 0.0;
    let mut h = Vec3::zeros();
    // Second moment I, symmetric: its six entries.
    let mut big_i = Sym3::default();
    for k in (0..N).rev() {
        if k + 1 < N {
            // Move the reference point from o_{k+1} to o_k: c - o_k = (c - o_{k+1}) + s,
            // I += (m |s|^2 + 2 h.s) 1 - g s^T - s h^T with g = m s + h.
            let s = p.origin[k + 1] - p.origin[k];
            let diag = m * s.dot(&s) + 2.0 * h.dot(&s);
            let g = s * m + h;
            let e = |a: usize, b: usize| g[a] * s[b] + s[a] * h[b];
            let t = &mut big_i;
            t.xx += diag - e(0, 0);
            t.yy += diag - e(1, 1);
            t.zz += diag - e(2, 2);
            t.xy -= e(0, 1);
            t.xz -= e(0, 2);
            t.yz -= e(1, 2);
            h += s * m;
        }
        let l = &model.links[k];
        // Link k about o_k: I_c + m (|rc|^2 1 - rc rc^T).
        let rc = p.com[k] - p.origin[k];
        let mrc = rc * l.mass;
        let ic = &p.inertia[k];
        let t = &mut big_i;
        t.xx += ic[(0, 0)] + mrc.y * rc.y + mrc.z * rc.z;
        t.yy += ic[(1, 1)] + mrc.x * rc.x + mrc.z * rc.z;
        t.zz += ic[(2, 2)] + mrc.x * rc.x + mrc.y * rc.y;
        t.xy += ic[(0, 1)] - mrc.x * rc.y;
        t.xz += ic[(0, 2)] - mrc.x * rc.z;
        t.yz += ic[(1, 2)] - mrc.y * rc.z;
        h += mrc;
        m += l.mass;
        let z = p.axis[k];
        let lk = big_i.mul_vec(&z);
        let pk = z.cross(&h);
        d[(k, k)] = z.dot(&lk);
        let a = lk + p.origin[k].cross(&pk);
        for j in 0..k {
            let x = p.axis[j].dot(&a) + v[j].dot(&pk);
            d[(j, k)] = x;
            d[(k, j)] = x;
        }
    }
    d
}
