//! Forward kinematics of every frame (modified D-H, Sec. 2.1) and the geometric Jacobian by the
//! vector-product method (Eq. 8).

use crate::params::DhRow;
use crate::{Iso3, Model, ModelError, Vec3, Vec7, N};
use nalgebra::{Quaternion, SMatrix, Translation3, UnitQuaternion};

/// 6x7 geometric Jacobian: rows 0..3 linear velocity of the tool origin (m/s per rad/s),
/// rows 3..6 angular velocity (rad/s per rad/s), both in frame {0}.
pub type Jacobian = SMatrix<f64, 6, N>;

/// `T(i-1,i) = RotX(alpha_{i-1}) TransX(a_{i-1}) RotZ(q_i) TransZ(d_i)` (modified D-H).
#[inline]
pub fn dh_transform(row: &DhRow, q: f64) -> Iso3 {
    // Half-angle quaternions: RotX(alpha) = (ca, sa, 0, 0), RotZ(q) = (cq, 0, 0, sq), product
    // (ca cq, sa cq, -sa sq, ca sq) (w, i, j, k); already unit, no normalisation needed.
    // alpha = 0 (four of the seven rows) needs no trigonometry.
    let (sa, ca) = if row.alpha_prev == 0.0 { (0.0, 1.0) } else { (0.5 * row.alpha_prev).sin_cos() };
    let (sq, cq) = (0.5 * q).sin_cos();
    let rot = UnitQuaternion::new_unchecked(Quaternion::new(ca * cq, sa * cq, -sa * sq, ca * sq));
    // Translation: (a, 0, 0) + RotX(alpha) RotZ(q) (0, 0, d) = (a, -sin(alpha) d, cos(alpha) d).
    let (s_alpha, c_alpha) = (2.0 * sa * ca, ca * ca - sa * sa);
    let t = Vec3::new(row.a_prev, -s_alpha * row.d, c_alpha * row.d);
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

/// Geometric Jacobian of the tool origin by the vector-product method (Eq. 8):
/// column i = `[z_i x (p_7 - p_i); z_i]`, with `z_i`, `p_i` the Z axis and origin of frame {i}
/// in {0}. Linear rows in m/s per rad/s, angular rows in rad/s per rad/s. No allocation.
pub fn jacobian(model: &Model, q: &Vec7) -> Jacobian {
    jacobian_from_frames(&frames(model, q))
}

/// Eq. 8 from already computed frames (see [`frames`]).
pub fn jacobian_from_frames(f: &[Iso3; N]) -> Jacobian {
    let p7 = f[N - 1].translation.vector;
    let mut j = Jacobian::zeros();
    for (i, fi) in f.iter().enumerate() {
        let z = fi.rotation * Vec3::z();
        let v = z.cross(&(p7 - fi.translation.vector));
        j.fixed_view_mut::<3, 1>(0, i).copy_from(&v);
        j.fixed_view_mut::<3, 1>(3, i).copy_from(&z);
    }
    j
}

/// Yoshikawa manipulability `sqrt(det(J J^T))` (the measure behind the planner's S4).
/// Mixed units (rows in m and rad), as in the paper. Zero at a singular configuration.
pub fn manipulability(model: &Model, q: &Vec7) -> f64 {
    manipulability_of(&jacobian(model, q))
}

/// `sqrt(det(J J^T))` of a given Jacobian; a rounding-negative determinant gives 0.
pub fn manipulability_of(j: &Jacobian) -> f64 {
    let jjt: SMatrix<f64, 6, 6> = j * j.transpose();
    jjt.determinant().max(0.0).sqrt()
}

/// Smallest of the six singular values of the 6x7 Jacobian (mixed units, see [`jacobian`]).
pub fn sigma_min(j: &Jacobian) -> f64 {
    // SVD of J^T (7x6): six singular values, no allocation (static sizes).
    let sv = j.transpose().singular_values();
    sv.iter().cloned().fold(f64::INFINITY, f64::min)
}

/// The Jacobian, or `ModelError::SingularJacobian` when its smallest singular value is below
/// `tol` (or not finite); `NonFinite` for a non-finite q.
pub fn jacobian_checked(model: &Model, q: &Vec7, tol: f64) -> Result<Jacobian, ModelError> {
    if !q.iter().all(|x| x.is_finite()) {
        return Err(ModelError::NonFinite { what: "joint angles q" });
    }
    let j = jacobian(model, q);
    // Fast path: J J^T - tol^2 I positive definite <=> sigma_min > tol (rounding of J J^T is
    // ~1e-16 sigma_max^2, far below tol^2 for any tol above ~1e-7). SVD only otherwise.
    let jjt: SMatrix<f64, 6, 6> = j * j.transpose();
    let shifted = jjt - SMatrix::<f64, 6, 6>::identity() * (tol * tol);
    if tol.is_finite() && shifted.cholesky().is_some() {
        return Ok(j);
    }
    let s = sigma_min(&j);
    if !(s >= tol) {
        return Err(ModelError::SingularJacobian { sigma_min: s });
    }
    Ok(j)
}

/// Default singularity threshold on the smallest singular value of J for [`jacobian_checked`].
pub const SINGULAR_TOL: f64 = 1e-6;

/// The tool frame {7} in the base frame {0}: position (m), roll-pitch-yaw angles (rad, see
/// [`rpy`]) and the unit quaternion (w, x, y, z) of the rotation R_07.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ToolPose {
    pub position: Vec3,
    pub rpy: [f64; 3],
    pub quaternion: [f64; 4],
}

impl ToolPose {
    /// The tool pose at joint angles `q` (rad).
    pub fn at(model: &Model, q: &Vec7) -> ToolPose {
        let pose = tool_pose(model, q);
        let r = pose.rotation.quaternion();
        ToolPose { position: pose.translation.vector, rpy: rpy(&pose), quaternion: [r.w, r.i, r.j, r.k] }
    }
}

/// Roll, pitch, yaw (rad) in the Z-Y-X convention: `R = RotZ(yaw) RotY(pitch) RotX(roll)`
/// (rotations about the fixed axes X, then Y, then Z). Returns `[roll, pitch, yaw]`, with
/// pitch in [-pi/2, pi/2]; at pitch = +-pi/2 (gimbal lock) roll is set to 0.
///
/// This is not the convention of the paper's Table 3, see [`paper_pose_angles`].
pub fn rpy(pose: &Iso3) -> [f64; 3] {
    let r = pose.rotation.to_rotation_matrix();
    let m = r.matrix();
    let sp = (-m[(2, 0)]).clamp(-1.0, 1.0);
    let pitch = sp.asin();
    let cp = (m[(0, 0)] * m[(0, 0)] + m[(1, 0)] * m[(1, 0)]).sqrt();
    if cp < 1e-12 {
        // Gimbal lock: only yaw -+ roll is defined; put it all in yaw.
        let yaw = (-m[(0, 1)]).atan2(m[(1, 1)]);
        return [0.0, pitch, yaw];
    }
    let roll = m[(2, 1)].atan2(m[(2, 2)]);
    let yaw = m[(1, 0)].atan2(m[(0, 0)]);
    [roll, pitch, yaw]
}

/// The orientation angles `[alpha, beta, delta]` (rad) as the paper's Tables 3/4 print them
/// (in degrees, although labelled rad).
///
/// Identified numerically: for all 8 waypoints the printed angles follow
/// `R_07 = RotX(delta) RotY(beta + pi) RotZ(alpha)`, i.e. standard X-Y-Z (moving axes) Euler
/// angles `(delta, beta', alpha)` of `R_07` on the branch `cos(beta') >= 0`, with the pitch
/// printed as `beta = beta' - pi` (wrapped to (-pi, pi]). Equivalently, standard X-Y-Z angles
/// `(delta, beta, -alpha)` of the tool frame rotated by pi about Y7. Waypoint 1 is reproduced
/// to 0.01 deg (-96.93, -145.61, -167.85); the other waypoints within a few degrees, as their
/// positions (SPEC.md: the paper's poses 2..8 do not match its joint tables). This is no
/// standard roll-pitch-yaw convention; use [`rpy`] for new work.
pub fn paper_pose_angles(pose: &Iso3) -> [f64; 3] {
    let r = pose.rotation.to_rotation_matrix();
    let m = r.matrix();
    // RotX(d) RotY(b) RotZ(a): m02 = sin b, m12 = -sin d cos b, m22 = cos d cos b,
    // m01 = -cos b sin a, m00 = cos b cos a.
    let sb = m[(0, 2)].clamp(-1.0, 1.0);
    let b = sb.asin();
    let cb = (m[(0, 0)] * m[(0, 0)] + m[(0, 1)] * m[(0, 1)]).sqrt();
    let (a, d) = if cb < 1e-12 {
        // Gimbal lock: put the whole rotation about the common axis into delta.
        (0.0, m[(2, 1)].atan2(m[(1, 1)]))
    } else {
        ((-m[(0, 1)]).atan2(m[(0, 0)]), (-m[(1, 2)]).atan2(m[(2, 2)]))
    };
    [a, wrap_angle(b - core::f64::consts::PI), d]
}

/// Angle wrapped to (-pi, pi] (rad).
#[inline]
pub fn wrap_angle(x: f64) -> f64 {
    use core::f64::consts::PI;
    let mut y = x.rem_euclid(2.0 * PI); // [0, 2 pi)
    if y > PI {
        y -= 2.0 * PI;
    }
    y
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
