//! Hydraulic cylinders of joints 2..6: pin geometry, length, rate, moment arm, torque <-> force.
//!
//! The cylinder of joint i has its base pin A fixed in link i-1 (coordinates in frame {i-1})
//! and its rod pin B on link i (coordinates in frame {i}). With `P_B = T(i-1,i)(q_i) B` in
//! frame {i-1}: `L(q_i) = |P_B - A|`, `dL/dq_i = u . (z_i x (P_B - o_i))` with `u` the unit
//! vector from A to B, and `tau_i = F dL/dq_i` (virtual work), equal to `(r_OB x F u) . z_i`.
//! A positive force pushes the pins apart (extends the cylinder).
//!
//! # Pin choice (the paper gives none)
//!
//! Both pins lie in the plane through the joint origin o_i perpendicular to z_i (no lateral
//! offset, so the cylinder force has no moment about the other axes' of that joint's bearing).
//! Rod pin B sits on the link's own X axis (along the link, towards the next joint) at
//! distance `b` from the axis: `B = (b, 0, 0)` in {i}. Base pin A sits at distance `a` from the
//! axis at angle `gamma` in the x-y plane of {i} at q_i = 0, mapped into {i-1}:
//! `A = T(i-1,i)(0) (a cos gamma, a sin gamma, 0)`. The included angle at the axis is then
//! `phi = q_i - gamma`, `L^2 = a^2 + b^2 - 2ab cos phi` and the moment arm
//! `dL/dq = ab sin phi / L`. `gamma = q_mid - 90 deg` centres phi on 90 deg over the Table 2
//! range, so the largest range (joint 5, 97 deg) keeps phi within 41..139 deg, far from the dead
//! centres at 0 and 180 deg. `a > b` (base pin further from the axis) keeps
//! `L_max / L_min <= 1.7`, which a real cylinder (retracted length > stroke) can do.
//!
//! | joint | a (m) | b (m) | gamma (deg) | A in {i-1} (m) | B in {i} (m) | L range (m) | dL/dq range (m) |
//! |---|---|---|---|---|---|---|---|
//! | 2 | 0.80 | 0.45 | -159.33 | (-0.4785, 0, 0.2824) | (0.45, 0, 0) | 0.776 .. 1.041 | 0.327 .. 0.392 |
//! | 3 | 0.70 | 0.50 | -30.42 | (1.4736, -0.3544, 0) | (0.50, 0, 0) | 0.672 .. 1.011 | 0.319 .. 0.410 |
//! | 4 | 0.60 | 0.35 | -59.92 | (2.0877, -0.5192, 0) | (0.35, 0, 0) | 0.472 .. 0.882 | 0.175 .. 0.299 |
//! | 5 | 0.50 | 0.18 | -55.05 | (1.3064, -0.4099, 0) | (0.18, 0, 0) | 0.384 .. 0.646 | 0.092 .. 0.169 |
//! | 6 | 0.35 | 0.13 | 8.26 | (0.5564, -0.13, 0.0503) | (0.13, 0, 0) | 0.285 .. 0.445 | 0.079 .. 0.122 |
//!
//! (Table rows are what `default_pins` computes; the `cylinder_table` test prints them from the
//! code. Arms are a few hundred mm on the big joints, so the 8000 / 7000 N m limits of joints
//! 2 / 3 need about 20..25 kN, and the smallest arm anywhere in range, 79 mm on joint 6, keeps
//! a 58 % margin over the 0.05 m floor.)

use crate::kinematics::dh_transform;
use crate::params::DhRow;
use crate::{Model, ModelError, Vec3, Vec7};
use serde::{Deserialize, Serialize};

/// Pin coordinates of one cylinder.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CylinderPins {
    /// Driven joint (2..=6).
    pub joint: usize,
    /// Base pin A in frame {joint-1} (m).
    pub base: Vec3,
    /// Rod pin B in frame {joint} (m).
    pub rod: Vec3,
}

/// Kinematic state of one cylinder.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct CylinderState {
    /// Pin-to-pin length L (m).
    pub length: f64,
    /// Rate dL/dt (m/s).
    pub velocity: f64,
    /// Moment arm dL/dq (m/rad, i.e. N m per N).
    pub arm: f64,
}

/// Smallest |moment arm| (m) accepted by [`forces_from_torques`] before it reports a dead centre.
pub const DEAD_CENTRE_ARM: f64 = 1e-3;

/// Design parameters of the default pins: (a, b) (m) per cylinder of joints 2..6.
pub const DEFAULT_RADII: [(f64, f64); 5] = [(0.80, 0.45), (0.70, 0.50), (0.60, 0.35), (0.50, 0.18), (0.35, 0.13)];

/// Pins from the planar design parameters: base pin at radius `a` and angle `gamma` (rad) in
/// the x-y plane of {joint} at q = 0, rod pin at radius `b` on the X axis of {joint}.
pub fn pins_from_design(row: &DhRow, joint: usize, a: f64, b: f64, gamma: f64) -> CylinderPins {
    let base_local = Vec3::new(a * gamma.cos(), a * gamma.sin(), 0.0);
    CylinderPins { joint, base: (dh_transform(row, 0.0) * nalgebra::Point3::from(base_local)).coords, rod: Vec3::new(b, 0.0, 0.0) }
}

/// Default pin coordinates (see module docs for the rationale): `gamma = q_mid - 90 deg`.
pub fn default_pins() -> [CylinderPins; 5] {
    let dh = crate::params::paper_dh();
    let lim = crate::params::paper_limits();
    core::array::from_fn(|k| {
        let j = k + 1; // joint index 0-based
        let q_mid = 0.5 * (lim.q_min[j] + lim.q_max[j]);
        let (a, b) = DEFAULT_RADII[k];
        pins_from_design(&dh[j], j + 1, a, b, q_mid - core::f64::consts::FRAC_PI_2)
    })
}

/// State of cylinder `k` (0 = joint 2) at (q, dq); `k` must be < 5 (otherwise all zero).
pub fn state(model: &Model, k: usize, q: &Vec7, dq: &Vec7) -> CylinderState {
    let Some(pins) = model.cylinders.get(k) else {
        return CylinderState::default();
    };
    let j = pins.joint.wrapping_sub(1);
    if j >= crate::N {
        return CylinderState::default();
    }
    let t = dh_transform(&model.dh[j], q[j]);
    let pb = (t * nalgebra::Point3::from(pins.rod)).coords;
    let o = t.translation.vector;
    let z = t.rotation * Vec3::z();
    let ab = pb - pins.base;
    let length = ab.norm();
    // dL/dq = u . (z x (P_B - o)), u = (P_B - A) / L.
    let arm = if length > 0.0 { ab.dot(&z.cross(&(pb - o))) / length } else { 0.0 };
    CylinderState { length, velocity: arm * dq[j], arm }
}

/// States of all five cylinders.
pub fn states(model: &Model, q: &Vec7, dq: &Vec7) -> [CylinderState; 5] {
    core::array::from_fn(|k| state(model, k, q, dq))
}

/// Joint torques (N m) produced by cylinder forces `f` (N, positive pushes the pins apart):
/// `tau_i = F dL/dq_i` on the cylinder's joint, zero on joints 1 and 7.
pub fn torques_from_forces(model: &Model, q: &Vec7, f: &[f64; 5]) -> Vec7 {
    let mut tau = Vec7::zeros();
    for k in 0..5 {
        if f[k] != 0.0 {
            let j = model.cylinders[k].joint.wrapping_sub(1);
            if j < crate::N {
                tau[j] += f[k] * state(model, k, q, &Vec7::zeros()).arm;
            }
        }
    }
    tau
}

/// Cylinder forces (N) that produce the joint torques of joints 2..6 (`F = tau / (dL/dq)`);
/// `ModelError::DeadCentre` if a moment arm is below [`DEAD_CENTRE_ARM`].
pub fn forces_from_torques(model: &Model, q: &Vec7, tau: &Vec7) -> Result<[f64; 5], ModelError> {
    let mut f = [0.0; 5];
    for k in 0..5 {
        let joint = model.cylinders[k].joint;
        let arm = state(model, k, q, &Vec7::zeros()).arm;
        if !(arm.abs() >= DEAD_CENTRE_ARM) {
            return Err(ModelError::DeadCentre { joint, arm_m: arm });
        }
        f[k] = tau[joint - 1] / arm;
    }
    Ok(f)
}

/// Torque of cylinder `k` about its joint axis by the cross product, in frame {0}:
/// `(r_OB x F u) . z_i` with r_OB from the joint origin to the rod pin, u from A to B (N m).
/// An independent path (world-frame poses from `kinematics::frames`) used to check
/// [`torques_from_forces`].
pub fn torque_by_cross_product(model: &Model, k: usize, q: &Vec7, force: f64) -> f64 {
    let pins = &model.cylinders[k];
    let j = pins.joint - 1;
    let fr = crate::kinematics::frames(model, q);
    let prev = if j == 0 { crate::Iso3::identity() } else { fr[j - 1] };
    let a = (prev * nalgebra::Point3::from(pins.base)).coords;
    let b = (fr[j] * nalgebra::Point3::from(pins.rod)).coords;
    let o = fr[j].translation.vector;
    let z = fr[j].rotation * Vec3::z();
    let u = (b - a).normalize();
    (b - o).cross(&(u * force)).dot(&z)
}
