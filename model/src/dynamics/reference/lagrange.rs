//! Reference Lagrange formulation of the paper (Sec. 3, Eqs. 9-15), written for clarity, not
//! speed (O(n^4) 4x4 products). The fast paths of [`crate::dynamics`] are tested against it.
//!
//! With `T_0i` the homogeneous pose of frame {i} and `Q` the generator of a rotation about the
//! local Z axis, the modified D-H chain gives
//! `U_ij = dT_0i/dq_j = Delta_j T_0i` (j <= i, else 0) with `Delta_j = T_0j Q T_0j^-1`, and
//! `U_ijk = d^2 T_0i/dq_j dq_k = Delta_a Delta_b T_0i`, a = min(j,k), b = max(j,k) <= i.
//! `J_i` is the pseudo-inertia matrix of link i in its own frame (Eq. 10).

use crate::kinematics::frames;
use crate::params::LinkInertia;
use crate::{Mat3, Mat7, Model, Vec7, N};
use nalgebra::{Matrix4, Vector4};

type M4 = Matrix4<f64>;

/// Pseudo-inertia matrix `J = integral r r^T dm` in homogeneous coordinates of frame {i}
/// (Eq. 10): `[[Sigma, m c], [m c^T, m]]` with `Sigma = tr(I_o)/2 1 - I_o`, `I_o` the inertia
/// tensor about the frame origin.
pub fn pseudo_inertia(l: &LinkInertia) -> M4 {
    let c = l.com;
    let i_o = l.inertia_com + l.mass * (Mat3::identity() * c.dot(&c) - c * c.transpose());
    let sigma = Mat3::identity() * (0.5 * i_o.trace()) - i_o;
    let mut j = M4::zeros();
    j.fixed_view_mut::<3, 3>(0, 0).copy_from(&sigma);
    for r in 0..3 {
        j[(r, 3)] = l.mass * c[r];
        j[(3, r)] = l.mass * c[r];
    }
    j[(3, 3)] = l.mass;
    j
}

/// Everything the Lagrange sums need at one configuration.
struct Terms {
    /// T_0i (i = 1..7 at index i-1).
    t: [M4; N],
    /// Delta_j = T_0j Q T_0j^-1.
    delta: [M4; N],
    /// Pseudo-inertias J_i.
    pj: [M4; N],
}

impl Terms {
    fn new(model: &Model, q: &Vec7) -> Self {
        let f = frames(model, q);
        let mut qgen = M4::zeros();
        qgen[(0, 1)] = -1.0;
        qgen[(1, 0)] = 1.0;
        let t: [M4; N] = core::array::from_fn(|i| f[i].to_homogeneous());
        let delta = core::array::from_fn(|j| t[j] * qgen * f[j].inverse().to_homogeneous());
        let pj = core::array::from_fn(|i| pseudo_inertia(&model.links[i]));
        Terms { t, delta, pj }
    }

    /// U_ij = dT_0i / dq_j (Eq. 11).
    fn u(&self, i: usize, j: usize) -> M4 {
        if j > i {
            M4::zeros()
        } else {
            self.delta[j] * self.t[i]
        }
    }

    /// U_ijk = d^2 T_0i / dq_j dq_k.
    fn u2(&self, i: usize, j: usize, k: usize) -> M4 {
        let (a, b) = if j <= k { (j, k) } else { (k, j) };
        if b > i {
            M4::zeros()
        } else {
            self.delta[a] * self.delta[b] * self.t[i]
        }
    }

    /// dD_jk / dq_m = sum_i tr(U_ijm J_i U_ik^T) + tr(U_ij J_i U_ikm^T).
    fn d_mass_dq(&self, j: usize, k: usize, m: usize) -> f64 {
        let mut s = 0.0;
        for i in j.max(k).max(m)..N {
            s += (self.u2(i, j, m) * self.pj[i] * self.u(i, k).transpose()).trace();
            s += (self.u(i, j) * self.pj[i] * self.u2(i, k, m).transpose()).trace();
        }
        s
    }
}

/// Inertia matrix `D_jk = sum_{i >= max(j,k)} tr(U_ij J_i U_ik^T)` (Eq. 13), kg m^2.
pub fn mass_matrix(model: &Model, q: &Vec7) -> Mat7 {
    let tm = Terms::new(model, q);
    let mut d = Mat7::zeros();
    for j in 0..N {
        for k in j..N {
            let mut s = 0.0;
            for i in k..N {
                s += (tm.u(i, j) * tm.pj[i] * tm.u(i, k).transpose()).trace();
            }
            d[(j, k)] = s;
            d[(k, j)] = s;
        }
    }
    d
}

/// Derivatives dD/dq_m (m = 0..6), kg m^2/rad.
pub fn mass_matrix_derivatives(model: &Model, q: &Vec7) -> [Mat7; N] {
    let tm = Terms::new(model, q);
    core::array::from_fn(|m| {
        let mut dd = Mat7::zeros();
        for j in 0..N {
            for k in j..N {
                let v = tm.d_mass_dq(j, k, m);
                dd[(j, k)] = v;
                dd[(k, j)] = v;
            }
        }
        dd
    })
}

/// Coriolis/centrifugal matrix by Christoffel symbols of the first kind (Eq. 14 written as a
/// matrix): `H_kj = sum_m 1/2 (dD_kj/dq_m + dD_km/dq_j - dD_jm/dq_k) dq_m`, N m s.
/// With this choice dD/dt - 2H is skew-symmetric.
pub fn coriolis_matrix(model: &Model, q: &Vec7, dq: &Vec7) -> Mat7 {
    let dd = mass_matrix_derivatives(model, q);
    Mat7::from_fn(|k, j| {
        let mut s = 0.0;
        for m in 0..N {
            s += 0.5 * (dd[m][(k, j)] + dd[j][(k, m)] - dd[k][(j, m)]) * dq[m];
        }
        s
    })
}

/// Gravity torque `G_j = -sum_{i >= j} m_i g^T U_ij r_i` with `g = (0, 0, -g, 0)` (Eq. 15), N m.
pub fn gravity(model: &Model, q: &Vec7) -> Vec7 {
    let tm = Terms::new(model, q);
    let g = Vector4::new(0.0, 0.0, -model.gravity, 0.0);
    Vec7::from_fn(|j, _| {
        let mut s = 0.0;
        for i in j..N {
            let l = &model.links[i];
            let r = Vector4::new(l.com.x, l.com.y, l.com.z, 1.0);
            s -= l.mass * g.dot(&(tm.u(i, j) * r));
        }
        s
    })
}

/// Kinetic energy `1/2 sum_i tr(dT_0i J_i dT_0i^T)` with `dT_0i = sum_j U_ij dq_j` (Eq. 12), J.
pub fn kinetic_energy(model: &Model, q: &Vec7, dq: &Vec7) -> f64 {
    let tm = Terms::new(model, q);
    let mut e = 0.0;
    for i in 0..N {
        let mut dt = M4::zeros();
        for j in 0..=i {
            dt += tm.u(i, j) * dq[j];
        }
        e += 0.5 * (dt * tm.pj[i] * dt.transpose()).trace();
    }
    e
}

/// Potential energy `-sum_i m_i g^T T_0i r_i` (J), zero at z = 0 of frame {0}.
pub fn potential_energy(model: &Model, q: &Vec7) -> f64 {
    let tm = Terms::new(model, q);
    let g = Vector4::new(0.0, 0.0, -model.gravity, 0.0);
    (0..N)
        .map(|i| {
            let l = &model.links[i];
            -l.mass * g.dot(&(tm.t[i] * Vector4::new(l.com.x, l.com.y, l.com.z, 1.0)))
        })
        .sum()
}

/// Inverse dynamics `D ddq + H dq + G` by the formulas above (N m).
pub fn inverse_dynamics(model: &Model, q: &Vec7, dq: &Vec7, ddq: &Vec7) -> Vec7 {
    mass_matrix(model, q) * ddq + coriolis_matrix(model, q, dq) * dq + gravity(model, q)
}

/// Forward dynamics by the formulas above and an LU solve (rad/s^2); None if D is singular.
pub fn forward_dynamics(model: &Model, q: &Vec7, dq: &Vec7, tau: &Vec7) -> Option<Vec7> {
    let rhs = tau - coriolis_matrix(model, q, dq) * dq - gravity(model, q);
    mass_matrix(model, q).lu().solve(&rhs)
}
