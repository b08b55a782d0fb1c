//! Forward kinematics of every frame (modified D-H, Sec. 2.1) and the geometric Jacobian by the
//! vector-product method (Eq. 8).

use crate::params::DhRow;
use crate::{Iso3, Model, Vec3, Vec7, N};
use nalgebra::{SMatrix, Translation3, UnitQuaternion};

/// 6x7 geometric Jacobian: rows 0..3 linear velocity of the tool origin (m/s per rad/s),
/// rows 3..6 angular velocity (rad/s per rad/s), both in frame {0}.
pub type Jacobian = SMatrix<f64, 6, N>;

/// `T(i-1,i) = RotX(alpha_{i-1}) TransX(a_{i-1}) RotZ(q_i) TransZ(d_i)` (modified D-H).
#[inline]
pub fn dh_transform(row: &DhRow, q: f64) -> Iso3 {
    let rx = UnitQuaternion::from_axis_angle(&Vec3::x_axis(), row.alpha_prev);
    let rz = UnitQuaternion::from_axis_angle(&Vec3::z_axis(), q);
    let rot = rx * rz;
    // Translation: RotX(alpha) * (a, 0, 0) + RotX(alpha) RotZ(q) (0, 0, d) = (a, 0, 0) + rot * (0,0,d).
    let t = Vec3::new(row.a_prev, 0.0, 0.0) + rot * Vec3::new(0.0, 0.0, row.d);
    Iso3::from_parts(Translation3::from(t), rot)
}

/// Pose of frame {i} (i = 1..7, index i-1) in the base frame {0}.
pub fn frames(model: &Model, q: &Vec7) -> [Iso3; N] {
    let mut out = [Iso3::identity(); N];
    let mut t = Iso3::identity();
    for i in 0..N {
        t *= dh_transform(&model.dh[i], q[i]);
        out[i] = t;
    }
    out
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn waypoint1_tool_origin_matches_paper() {
        let m = Model::paper();
        let q = crate::params::paper_waypoints()[0];
        let p = tool_pose(&m, &q).translation.vector * 1e3;
        let want = crate::params::PAPER_WAYPOINT1_TOOL_MM;
        for k in 0..3 {
            assert!((p[k] - want[k]).abs() < 0.5, "axis {k}: {} mm vs {} mm", p[k], want[k]);
        }
    }
}
