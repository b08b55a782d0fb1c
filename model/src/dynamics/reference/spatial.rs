//! Spatial algebra in its textbook form (Featherstone, *Rigid Body Dynamics Algorithms*, 2008,
//! Ch. 2): 6-vectors and 6x6 matrices, generic over the scalar. A motion vector is
//! `(w, v)` (angular velocity, velocity of the frame origin), a force vector `(n, f)` (moment
//! about the frame origin, force), both in the frame's axes.

use crate::params::{DhRow, LinkInertia};
use nalgebra::{convert, Matrix3, RealField, SMatrix, SVector, Vector3};

/// A motion or force vector.
pub type Vector6<T> = SVector<T, 6>;
/// A spatial transform, inertia or cross-product operator.
pub type Matrix6<T> = SMatrix<T, 6, 6>;

/// `[p]x`, the matrix of `p x`.
pub fn skew<T: RealField + Copy>(p: &Vector3<T>) -> Matrix3<T> {
    let z = T::zero();
    Matrix3::new(z, -p.z, p.y, p.z, z, -p.x, -p.y, p.x, z)
}

/// `[[a, b], [c, d]]` from its 3x3 blocks.
pub fn blocks<T: RealField + Copy>(a: &Matrix3<T>, b: &Matrix3<T>, c: &Matrix3<T>, d: &Matrix3<T>) -> Matrix6<T> {
    let mut m = Matrix6::zeros();
    m.fixed_view_mut::<3, 3>(0, 0).copy_from(a);
    m.fixed_view_mut::<3, 3>(0, 3).copy_from(b);
    m.fixed_view_mut::<3, 3>(3, 0).copy_from(c);
    m.fixed_view_mut::<3, 3>(3, 3).copy_from(d);
    m
}

/// The motion cross product `v x` (Eq. 2.31): `[[w x, 0], [v x, w x]]`.
pub fn cross_motion<T: RealField + Copy>(m: &Vector6<T>) -> Matrix6<T> {
    let (w, v) = (skew(&m.fixed_rows::<3>(0).into_owned()), skew(&m.fixed_rows::<3>(3).into_owned()));
    blocks(&w, &Matrix3::zeros(), &v, &w)
}

/// The force cross product `v x* = -(v x)^T` (Eq. 2.32).
pub fn cross_force<T: RealField + Copy>(m: &Vector6<T>) -> Matrix6<T> {
    -cross_motion(m).transpose()
}

/// The motion transform from frame A to frame B (Eq. 2.24), with `e` the rotation from A to
/// B coordinates and `r` B's origin in A: `[[E, 0], [-E [r]x, E]]`. Forces transform by its
/// inverse transpose; `X^T` carries a force from B back to A.
pub fn plucker<T: RealField + Copy>(e: &Matrix3<T>, r: &Vector3<T>) -> Matrix6<T> {
    blocks(e, &Matrix3::zeros(), &(-e * skew(r)), e)
}

/// The motion transform from link frame {i-1} to {i} at joint angle q (rad), for the modified
/// D-H row `T(i-1,i) = RotX(alpha) TransX(a) RotZ(q) TransZ(d)` (Sec. 2.1): the axes of {i} in
/// {i-1} are `RotX(alpha) RotZ(q)`, its origin `(a, 0, 0) + RotX(alpha) (0, 0, d)`.
pub fn link_transform<T: RealField + Copy>(row: &DhRow, q: T) -> Matrix6<T> {
    let (z, one) = (T::zero(), T::one());
    let (sa, ca) = convert::<f64, T>(row.alpha_prev).sin_cos();
    let (sq, cq) = q.sin_cos();
    let rot_x = Matrix3::new(one, z, z, z, ca, -sa, z, sa, ca);
    let rot_z = Matrix3::new(cq, -sq, z, sq, cq, z, z, z, one);
    let origin = Vector3::new(convert(row.a_prev), z, z) + rot_x * Vector3::new(z, z, convert(row.d));
    plucker(&(rot_x * rot_z).transpose(), &origin)
}

/// The spatial inertia of a rigid link about its frame origin (Eq. 2.63), with mass m, centre
/// of mass c and inertia I_c about c: `[[I_c + m [c]x [c]x^T, m [c]x], [m [c]x^T, m 1]]`.
pub fn rigid_inertia<T: RealField + Copy>(l: &LinkInertia) -> Matrix6<T> {
    let m: T = convert(l.mass);
    let cx = skew(&l.com.map(convert::<f64, T>));
    let ic = l.inertia_com.map(convert::<f64, T>);
    blocks(&(ic + cx * cx.transpose() * m), &(cx * m), &(cx.transpose() * m), &(Matrix3::identity() * m))
}

/// The motion subspace of a revolute joint about its frame's z axis: `(e_z, 0)`.
pub fn revolute_z<T: RealField + Copy>() -> Vector6<T> {
    let z = T::zero();
    Vector6::new(z, z, T::one(), z, z, z)
}
