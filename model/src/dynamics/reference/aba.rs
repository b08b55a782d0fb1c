//! The articulated-body algorithm as Featherstone writes it (*Rigid Body Dynamics
//! Algorithms*, 2008, Table 7.1), in link frames with 6x6 spatial matrices, for a chain of
//! revolute joints about their local z axes (modified D-H, Sec. 2.1). The reference of the
//! fast forward dynamics ([`crate::dynamics::aba`], [`crate::dynamics::forward`]).

use super::spatial::{cross_force, cross_motion, link_transform, revolute_z, rigid_inertia, Matrix6, Vector6};
use crate::{Model, ModelError, N};
use nalgebra::{convert, RealField, SVector};

/// ddq (rad/s^2) at joint angles q (rad), rates dq (rad/s) and joint torques tau (N m):
/// `D(q) ddq + H(q, dq) dq + G(q) = tau` solved for ddq (Eq. 9). Gravity enters as an upward
/// acceleration of the base. A pivot `D_i` that is not positive (D(q) not positive definite)
/// is [`ModelError::NotPositiveDefinite`].
pub fn forward_dynamics<T: RealField + Copy>(
    model: &Model,
    q: &SVector<T, N>,
    dq: &SVector<T, N>,
    tau: &SVector<T, N>,
) -> Result<SVector<T, N>, ModelError> {
    let s = revolute_z::<T>();
    let x: [Matrix6<T>; N] = core::array::from_fn(|i| link_transform(&model.dh[i], q[i]));
    // Pass 1, outward: velocities v_i, velocity-product accelerations c_i, and the articulated
    // inertias and bias forces initialised to the links' own.
    let mut v = [Vector6::zeros(); N];
    let mut c = [Vector6::zeros(); N];
    let mut inertia: [Matrix6<T>; N] = core::array::from_fn(|i| rigid_inertia(&model.links[i]));
    let mut bias = [Vector6::zeros(); N];
    for i in 0..N {
        let parent = if i == 0 { Vector6::zeros() } else { v[i - 1] };
        let vj = s * dq[i];
        v[i] = x[i] * parent + vj;
        c[i] = cross_motion(&v[i]) * vj;
        bias[i] = cross_force(&v[i]) * inertia[i] * v[i];
    }
    // Pass 2, inward: U_i = I^A_i S, D_i = S^T U_i, u_i = tau_i - S^T p^A_i, and the parent
    // gets the articulated inertia and bias force that pass across the joint.
    let mut big_u = [Vector6::zeros(); N];
    let mut big_d = [T::zero(); N];
    let mut u = [T::zero(); N];
    for i in (0..N).rev() {
        big_u[i] = inertia[i] * s;
        big_d[i] = s.dot(&big_u[i]);
        if !(big_d[i] > T::zero()) {
            return Err(ModelError::NotPositiveDefinite);
        }
        u[i] = tau[i] - s.dot(&bias[i]);
        if i > 0 {
            let ia = inertia[i] - big_u[i] * big_u[i].transpose() / big_d[i];
            let pa = bias[i] + ia * c[i] + big_u[i] * (u[i] / big_d[i]);
            inertia[i - 1] += x[i].transpose() * ia * x[i];
            bias[i - 1] += x[i].transpose() * pa;
        }
    }
    // Pass 3, outward: accelerations, from the base's upward gravity acceleration.
    let z = T::zero();
    let mut a = Vector6::new(z, z, z, z, z, convert(model.gravity));
    let mut ddq = SVector::<T, N>::zeros();
    for i in 0..N {
        let a_prime = x[i] * a + c[i];
        ddq[i] = (u[i] - big_u[i].dot(&a_prime)) / big_d[i];
        a = a_prime + s * ddq[i];
    }
    Ok(ddq)
}
