//! Spatial (6-D) vectors and inertias in the link frames of the modified D-H convention, and
//! the transform of each between link frame {i} and its parent {i-1} (Featherstone, *Rigid
//! Body Dynamics Algorithms*, 2008, Ch. 2; the link frames are those of Sec. 2.1), in the lane
//! layout of the fast articulated-body algorithm ([`super::aba`]). The textbook form, 6x6
//! matrices, is [`super::reference::spatial`]; the tests compare the two.
//!
//! Conventions: a motion vector is (angular velocity w, velocity v of the frame origin), a
//! force vector (moment n about the frame origin, force f), both in the frame's axes. A
//! spatial inertia is `[[A, H], [H^T, M]]` so that the momentum of motion (w, v) is
//! `(A w + H v, H^T w + M v)`; for a rigid body of mass m, CoM c and CoM inertia I_c
//! (Featherstone Eq. 2.63): `A = I_c + m (|c|^2 1 - c c^T)`, `H = m [c]x`, `M = m 1`.
//!
//! Layout, in two-lane [`crate::simd::Pair`]s: a spatial vector ([`Spatial`]) as
//! `(w_x, v_x)`, `(w_y, v_y)`, `(w_z, v_z)`, since a rotation transforms both parts alike; an
//! articulated inertia ([`ArticulatedInertia`], projected [`ProjectedInertia`]) as
//! `(A_jk, M_jk)` for the same reason, H's rows 0 and 1 as column pairs `(H_0k, H_1k)` (a
//! rotation about z mixes them within the pair), its row 2 as plain entries. Rotations are
//! then lane by lane; the translations, which carry angular into linear parts (or M into A),
//! are the only lane crossings.
//!
//! - [`vector`]: motion and force vectors;
//! - [`sym3`]: symmetric 3x3 blocks;
//! - [`inertia`]: a link's rigid inertia (Eq. 2.63), and the plain layout;
//! - [`bias`]: a link's velocity-product force (Eq. 2.32);
//! - [`articulated`]: articulated inertias and their projection across a joint (Eq. 7.43);
//! - [`transform`]: the link transforms of vectors and inertias (Eqs. 2.24, 2.66).

pub mod articulated;
pub mod bias;
pub mod inertia;
pub mod sym3;
pub mod transform;
pub mod vector;

pub use articulated::{ArticulatedInertia, ProjectedInertia};
pub use bias::BiasForce;
pub use inertia::{Inertia, RigidInertia};
pub use sym3::Sym3;
pub use transform::{LinkFrame, Rot, Shape, Twist};
pub use vector::Spatial;

/// Conversions to the reference's 6-vectors and 6x6 matrices, for the tests.
#[cfg(test)]
pub(crate) mod testing {
    use super::*;
    use crate::dynamics::reference::spatial::{blocks, Matrix6, Vector6};
    use rand::Rng;

    pub fn v6(s: &Spatial) -> Vector6<f64> {
        let (w, v) = (s.ang(), s.lin());
        Vector6::new(w.x, w.y, w.z, v.x, v.y, v.z)
    }

    pub fn m6(i: &Inertia) -> Matrix6<f64> {
        blocks(&i.a.to_mat(), &i.h, &i.h.transpose(), &i.m.to_mat())
    }

    /// A random symmetric positive definite spatial inertia.
    pub fn random_inertia(r: &mut impl Rng) -> Inertia {
        let mut g = || r.gen_range(-2.0..2.0);
        let b = Matrix6::from_fn(|_, _| g());
        let s = b * b.transpose() + Matrix6::identity();
        Inertia {
            a: Sym3::from_mat(&s.fixed_view::<3, 3>(0, 0).into_owned()),
            h: s.fixed_view::<3, 3>(0, 3).into_owned(),
            m: Sym3::from_mat(&s.fixed_view::<3, 3>(3, 3).into_owned()),
        }
    }
}
