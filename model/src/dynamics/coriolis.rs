//! Coriolis/centrifugal matrix H(q, dq) by link Jacobians and their time derivatives, O(n^2).
//!
//! With `Jv_i`, `Jw_i` the Jacobians of link i's CoM velocity and angular velocity, the
//! factorisation
//! `H = sum_i m_i Jv_i^T dJv_i + Jw_i^T (I_i dJw_i + B_i Jw_i)`,
//! `B_i = 1/2 ([w_i]x I_i - I_i [w_i]x - [I_i w_i]x)` (world-axes inertia I_i),
//! gives `H dq` equal to the Newton-Euler velocity terms and is symmetric in the sense
//! `H(q, x) y = H(q, y) x`, so it is the Christoffel-symbol matrix of the Lagrange reference
//! and `dD/dt - 2H` is skew-symmetric (dD/dt - 2H = sum_i [X_i^T - X_i] + Jw^T [I w]x Jw).
//!
//! Column k uses `dz_k = w_k x z_k`, `dJv_i[:,k] = dz_k x (c_i - o_k) + z_k x (vc_i - vo_k)`;
//! the sums over links i >= max(j, k) are accumulated from the tool inwards as a force F and
//! a moment about o_k, so `H_jk = z_j . (M_k + (o_k - o_j) x F)`.

use super::placement::Placements;
use crate::{Mat7, Model, Vec3, Vec7, N};

/// Angular velocity w_i, origin velocity vo_i and CoM velocity vc_i of every link.
#[derive(Debug, Clone, Copy)]
pub struct Velocities {
    pub(crate) w: [Vec3; N],
    pub(crate) vo: [Vec3; N],
    pub(crate) vc: [Vec3; N],
}

impl Velocities {
    pub fn new(p: &Placements, dq: &Vec7) -> Self {
        let mut w = [Vec3::zeros(); N];
        let mut vo = [Vec3::zeros(); N];
        let mut vc = [Vec3::zeros(); N];
        let mut wp = Vec3::zeros();
        let mut vp = Vec3::zeros();
        let mut op = Vec3::zeros();
        for i in 0..N {
            vp += wp.cross(&(p.origin[i] - op));
            wp += p.axis[i] * dq[i];
            op = p.origin[i];
            w[i] = wp;
            vo[i] = vp;
            vc[i] = vp + wp.cross(&(p.com[i] - op));
        }
        Velocities { w, vo, vc }
    }
}

/// H(q, dq) (N m s) from the placements of q and the link velocities of dq.
pub fn coriolis(model: &Model, p: &Placements, v: &Velocities) -> Mat7 {
    let mut h = Mat7::zeros();
    // I_i w_i, per link.
    let iw: [Vec3; N] = core::array::from_fn(|i| p.inertia[i] * v.w[i]);
    for k in 0..N {
        let z = p.axis[k];
        let dz = v.w[k].cross(&z);
        let ok = p.origin[k];
        let mut f = Vec3::zeros();
        let mut mo = Vec3::zeros();
        for i in (k..N).rev() {
            let ii = &p.inertia[i];
            let rc = p.com[i] - ok;
            let fi = (dz.cross(&rc) + z.cross(&(v.vc[i] - v.vo[k]))) * model.links[i].mass;
            // I dz + B z,  B z = 1/2 (w x I z - I (w x z) - (I w) x z).
            let ni = ii * dz + (v.w[i].cross(&(ii * z)) - ii * v.w[i].cross(&z) - iw[i].cross(&z)) * 0.5;
            f += fi;
            mo += rc.cross(&fi) + ni;
            if i > k {
                h[(i, k)] = p.axis[i].dot(&(mo + (ok - p.origin[i]).cross(&f)));
            }
        }
        h[(k, k)] = z.dot(&mo);
        for j in 0..k {
            h[(j, k)] = p.axis[j].dot(&(mo + (ok - p.origin[j]).cross(&f)));
        }
    }
    h
}
