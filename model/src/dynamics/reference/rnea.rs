//! The recursive Newton-Euler algorithm as Featherstone writes it (*Rigid Body Dynamics
//! Algorithms*, 2008, Table 5.1), in link frames with 6x6 spatial matrices. The reference of
//! the fast inverse dynamics ([`crate::dynamics::rnea`], [`crate::dynamics::coriolis_product`]).

use super::spatial::{cross_force, cross_motion, link_transform, revolute_z, rigid_inertia, Matrix6, Vector6};
use crate::{Model, N};
use nalgebra::{convert, RealField, SVector};

/// `tau = D(q) ddq + H(q, dq) dq + G(q)` (N m) at joint angles q (rad), rates dq (rad/s) and
/// accelerations ddq (rad/s^2). Gravity enters as an upward acceleration of the base.
pub fn inverse_dynamics<T: RealField + Copy>(
    model: &Model,
    q: &SVector<T, N>,
    dq: &SVector<T, N>,
    ddq: &SVector<T, N>,
) -> SVector<T, N> {
    let s = revolute_z::<T>();
    let x: [Matrix6<T>; N] = core::array::from_fn(|i| link_transform(&model.dh[i], q[i]));
    // Outward: velocities, accelerations and the force each link needs for them.
    let z = T::zero();
    let (mut v, mut a) = (Vector6::zeros(), Vector6::new(z, z, z, z, z, convert(model.gravity)));
    let mut f = [Vector6::zeros(); N];
    for i in 0..N {
        let vj = s * dq[i];
        v = x[i] * v + vj;
        a = x[i] * a + s * ddq[i] + cross_motion(&v) * vj;
        let inertia: Matrix6<T> = rigid_inertia(&model.links[i]);
        f[i] = inertia * a + cross_force(&v) * inertia * v;
    }
    // Inward: each joint carries its link's force and everything beyond it.
    let mut tau = SVector::<T, N>::zeros();
    for i in (0..N).rev() {
        tau[i] = s.dot(&f[i]);
        if i > 0 {
            let to_parent = x[i].transpose() * f[i];
            f[i - 1] += to_parent;
        }
    }
    tau
}
