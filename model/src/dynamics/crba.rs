//! Composite rigid body algorithm for the inertia matrix D(q), O(n^2), in world axes.
//!
//! Going from the tool to the base, the composite of links k..7 is kept as its mass, first
//! moment `h = sum m_i (c_i - o_k)` and second moment `I = sum I_ci + m_i S(c_i - o_k)` about
//! the joint origin o_k (S(r) = |r|^2 1 - r r^T), which keeps the numbers small. A unit rate of
//! joint k gives the composite a momentum `p = z_k x h` and an angular momentum about o_k
//! `L = I z_k`, so `D_jk = z_j . (L + (o_k - o_j) x p)` for j <= k, evaluated as
//! `z_j . (L + o_k x p) + (o_j x z_j) . p`.

use super::placement::Placements;
use crate::{Mat3, Mat7, Model, Vec3, N};

/// Inertia matrix D(q) (kg m^2) from the placements of q.
pub fn crba(model: &Model, p: &Placements) -> Mat7 {
    let mut d = Mat7::zeros();
    // v_j = o_j x z_j: with a = L + o_k x p (angular momentum about the world origin),
    // D_jk = z_j . (a - o_j x p) = z_j . a + v_j . p.
    let v: [Vec3; N] = core::array::from_fn(|j| p.origin[j].cross(&p.axis[j]));
    let mut m = 0.0;
    let mut h = Vec3::zeros();
    let mut big_i = Mat3::zeros();
    for k in (0..N).rev() {
        if k + 1 < N {
            // Move the reference point from o_{k+1} to o_k: c - o_k = (c - o_{k+1}) + s.
            let s = p.origin[k + 1] - p.origin[k];
            let diag = m * s.dot(&s) + 2.0 * h.dot(&s);
            big_i += Mat3::from_diagonal_element(diag) - (s * m + h) * s.transpose() - s * h.transpose();
            h += s * m;
        }
        let l = &model.links[k];
        let rc = p.com[k] - p.origin[k];
        big_i += p.inertia[k] + Mat3::from_diagonal_element(l.mass * rc.dot(&rc)) - (rc * l.mass) * rc.transpose();
        h += rc * l.mass;
        m += l.mass;
        let z = p.axis[k];
        let lk = big_i * z;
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
