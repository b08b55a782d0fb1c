//! Forward kinematics of every frame (modified D-H, Sec. 2.1) and the geometric Jacobian by the
//! vector-product method (Eq. 8).
//! STUB: API fixed, bodies to be written (owner: kinematics).

use crate::{Iso3, Model, Vec7, N};
use nalgebra::SMatrix;

/// 6x7 geometric Jacobian: rows 0..3 linear velocity of the tool origin (m/s per rad/s),
/// rows 3..6 angular velocity (rad/s per rad/s), both in frame {0}.
pub type Jacobian = SMatrix<f64, 6, N>;

/// Pose of frame {i} (i = 1..7, index i-1) in the base frame {0}.
pub fn frames(model: &Model, q: &Vec7) -> [Iso3; N] {
    let _ = (model, q);
    todo!("kinematics::frames")
}

/// Pose of the tool frame ({7}) in {0}.
pub fn tool_pose(model: &Model, q: &Vec7) -> Iso3 {
    frames(model, q)[N - 1]
}

/// Geometric Jacobian of the tool origin (Eq. 8).
pub fn jacobian(model: &Model, q: &Vec7) -> Jacobian {
    let _ = (model, q);
    todo!("kinematics::jacobian")
}
