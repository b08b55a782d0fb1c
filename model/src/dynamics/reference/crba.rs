//! The composite-rigid-body algorithm as Featherstone writes it (*Rigid Body Dynamics
//! Algorithms*, 2008, Table 6.2), in link frames with 6x6 spatial matrices. The reference of
//! the fast inertia matrix ([`crate::dynamics::crba`]).

use super::spatial::{link_transform, revolute_z, rigid_inertia, Matrix6};
use crate::{Model, N};
use nalgebra::{RealField, SMatrix, SVector};

/// The joint-space inertia matrix D(q) (kg m^2) at joint angles q (rad).
pub fn mass_matrix<T: RealField + Copy>(model: &Model, q: &SVector<T, N>) -> SMatrix<T, N, N> {
    let s = revolute_z::<T>();
    let x: [Matrix6<T>; N] = core::array::from_fn(|i| link_transform(&model.dh[i], q[i]));
    // Composite inertias, tool to base: link i and everything beyond it, about o_i.
    let mut composite: [Matrix6<T>; N] = core::array::from_fn(|i| rigid_inertia(&model.links[i]));
    for i in (1..N).rev() {
        let to_parent = x[i].transpose() * composite[i] * x[i];
        composite[i - 1] += to_parent;
    }
    // Column i: the force a unit rate of joint i asks of the composite, seen by joints j <= i.
    let mut d = SMatrix::<T, N, N>::zeros();
    for i in 0..N {
        let mut f = composite[i] * s;
        d[(i, i)] = s.dot(&f);
        for j in (0..i).rev() {
            f = x[j + 1].transpose() * f;
            d[(i, j)] = s.dot(&f);
            d[(j, i)] = d[(i, j)];
        }
    }
    d
}
