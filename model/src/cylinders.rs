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
//! offset: the cylinder force has no moment about axes other than z_i).
//! Rod pin B sits on the link's own X axis (along the link, towards the next joint) at
//! distance `b` from the axis: `B = (b, 0, 0)` in {i}. Base pin A sits at distance `a` from the
//! axis at angle `gamma` in the x-y plane of {i} at q_i = 0, mapped into {i-1}:
//! `A = T(i-1,i)(0) (a cos gamma, a sin gamma, 0)`. The included angle at the axis is then
//! `phi = q_i - gamma`, `L^2 = a^2 + b^2 - 2ab cos phi` and the moment arm
//! `dL/dq = ab sin phi / L`. `gamma = q_mid - 90 deg` centres phi on 90 deg over the Table 2
//! range, so the largest range (joint 5, 97 deg) keeps phi within 41..139 deg, far from the dead
//! centres at 0 and 180 deg. `a > b` (base pin further from the axis) keeps
//! `L_max / L_min` below 2 (at most 1.721, on joint 4), which a real cylinder (retracted length
//! > stroke) can do.
//!
//! | joint | a (m) | b (m) | gamma (deg) | A in {i-1} (m) | B in {i} (m) | L range (m) | dL/dq range (m) | included angle (deg) |
//! |---|---|---|---|---|---|---|---|---|
//! | 2 | 0.80 | 0.45 | -159.33 | (-0.4785, 0, 0.2824) | (0.45, 0, 0) | 0.776 .. 1.040 | 0.326 .. 0.437 | 70.5 .. 109.5 |
//! | 3 | 0.70 | 0.50 | -30.41 | (1.4737, -0.3544, 0) | (0.50, 0, 0) | 0.707 .. 0.990 | 0.332 .. 0.465 | 69.9 .. 110.1 |
//! | 4 | 0.60 | 0.35 | -59.92 | (2.0877, -0.5192, 0) | (0.35, 0, 0) | 0.494 .. 0.849 | 0.203 .. 0.350 | 55.3 .. 124.7 |
//! | 5 | 0.50 | 0.18 | -55.05 | (1.3064, -0.4098, 0) | (0.18, 0, 0) | 0.384 .. 0.646 | 0.092 .. 0.180 | 41.3 .. 138.7 |
//! | 6 | 0.35 | 0.13 | 8.26 | (0.5564, -0.1300, 0.0503) | (0.13, 0, 0) | 0.285 .. 0.445 | 0.079 .. 0.130 | 50.2 .. 129.8 |
//!
//! (The rows are what `default_pins` gives over the Table 2 ranges ([`ranges`]), printed by
//! `cargo run --release -p hydroarm-model --example cylinder_table`; the test
//! `module_table_is_what_the_code_computes` checks every printed digit and the claims above.
//! Arms are a few hundred mm on the big joints, so joint 2's 8000 N m limit needs 18..25 kN and
//! joint 3's 7000 N m 15..21 kN, and the smallest arm anywhere in range, 78.6 mm on joint 6, is
//! 57 % above the 0.05 m floor.)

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
    CylinderPins {
        joint,
        base: (dh_transform(row, 0.0) * nalgebra::Point3::from(base_local)).coords,
        rod: Vec3::new(b, 0.0, 0.0),
    }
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

/// Origin o_i and axis z_i of frame {i}, and the point `b` of frame {i}, all in frame {i-1}:
/// `T(i-1,i)(q) = RotX(alpha) TransX(a) RotZ(q) TransZ(d)` written out.
#[inline]
fn joint_frame_point(row: &DhRow, q: f64, b: &Vec3) -> (Vec3, Vec3, Vec3) {
    let (sa, ca) = crate::dynamics::placement::twist_sin_cos(row.alpha_prev);
    let (sq, cq) = q.sin_cos();
    let o = Vec3::new(row.a_prev, -sa * row.d, ca * row.d);
    let z = Vec3::new(0.0, -sa, ca);
    // RotX(alpha) RotZ(q) b.
    let (x, y) = (cq * b.x - sq * b.y, sq * b.x + cq * b.y);
    let pb = o + Vec3::new(x, ca * y - sa * b.z, sa * y + ca * b.z);
    (o, z, pb)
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
    let (o, z, pb) = joint_frame_point(&model.dh[j], q[j], &pins.rod);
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
    for (k, &fk) in f.iter().enumerate() {
        if fk != 0.0 {
            let j = model.cylinders[k].joint.wrapping_sub(1);
            if j < crate::N {
                tau[j] += fk * state(model, k, q, &Vec7::zeros()).arm;
            }
        }
    }
    tau
}

/// Cylinder forces (N) that produce the joint torques of joints 2..6 (`F = tau / (dL/dq)`);
/// `ModelError::DeadCentre` if a moment arm is below [`DEAD_CENTRE_ARM`].
#[allow(clippy::needless_range_loop)]
pub fn forces_from_torques(model: &Model, q: &Vec7, tau: &Vec7) -> Result<[f64; 5], ModelError> {
    let mut f = [0.0; 5];
    for k in 0..5 {
        let joint = model.cylinders[k].joint;
        if !(2..=crate::N).contains(&joint) {
            return Err(ModelError::InvalidParameter(format!("cylinder {k} drives joint {joint}, expected 2..=7")));
        }
        let arm = state(model, k, q, &Vec7::zeros()).arm;
        if !(arm.abs() >= DEAD_CENTRE_ARM) {
            return Err(ModelError::DeadCentre { joint, arm_m: arm });
        }
        f[k] = tau[joint - 1] / arm;
    }
    Ok(f)
}

/// What a cylinder's pins give over its joint's range (the design check of the module docs'
/// table): the smallest and largest pin-to-pin length L (m), moment arm dL/dq (m) and included
/// angle at the joint axis between the two pins (rad; 0 and pi are the dead centres, where the
/// arm vanishes).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CylinderRanges {
    /// (min, max) of L (m).
    pub length: (f64, f64),
    /// (min, max) of dL/dq (m).
    pub arm: (f64, f64),
    /// (min, max) of the included angle (rad), in [0, pi].
    pub included_angle: (f64, f64),
}

/// [`CylinderRanges`] of cylinder `k` (0 = joint 2) at `n + 1` evenly spaced angles over its
/// joint's range `[q_min, q_max]` (the ends included); `None` if there is no cylinder `k` or it
/// drives no joint 2..=7.
pub fn ranges(model: &Model, k: usize, n: usize) -> Option<CylinderRanges> {
    let pins = model.cylinders.get(k)?;
    let j = pins.joint.checked_sub(1).filter(|j| (1..crate::N).contains(j))?;
    let (lo, hi) = (model.limits.q_min[j], model.limits.q_max[j]);
    let widen = |(a, b): (f64, f64), x: f64| (a.min(x), b.max(x));
    let empty = (f64::INFINITY, f64::NEG_INFINITY);
    let mut r = CylinderRanges { length: empty, arm: empty, included_angle: empty };
    for s in 0..=n {
        let qj = lo + (hi - lo) * s as f64 / n.max(1) as f64;
        let mut q = Vec7::zeros();
        q[j] = qj;
        let st = state(model, k, &q, &Vec7::zeros());
        r.length = widen(r.length, st.length);
        r.arm = widen(r.arm, st.arm);
        r.included_angle = widen(r.included_angle, included_angle(&model.dh[j], qj, pins));
    }
    Some(r)
}

/// The angle (rad, in [0, pi]) at the axis of joint `pins.joint` between its two pins, both
/// projected onto the plane perpendicular to the axis, at joint angle `q` (rad).
fn included_angle(row: &DhRow, q: f64, pins: &CylinderPins) -> f64 {
    let (o, z, pb) = joint_frame_point(row, q, &pins.rod);
    let in_plane = |r: Vec3| r - z * z.dot(&r);
    let (ra, rb) = (in_plane(pins.base - o), in_plane(pb - o));
    ra.cross(&rb).norm().atan2(ra.dot(&rb))
}

/// Moment arms of the five cylinders as functions of their own joint angle, the pin geometry
/// reduced to three constants per cylinder (for a caller that needs the arms at every step,
/// e.g. the controller's force outputs). With `e = o_i - A` and `v = RotX(alpha)^T e` in frame
/// {i-1} and the rod pin b in {i}: `L^2 = |e + RotX(alpha) RotZ(q) b|^2 = k0 + kc cos q + ks sin q`,
/// `k0 = |e|^2 + |b|^2 + 2 v_z b_z`, `kc = 2 (v_x b_x + v_y b_y)`, `ks = 2 (v_y b_x - v_x b_y)`,
/// and `dL/dq = (ks cos q - kc sin q) / (2 L)`: the same arm as [`state`] (to rounding, tested)
/// with one `sin_cos`, one `sqrt` and a few operations.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CylinderArms {
    /// Driven joint (1-based, as [`CylinderPins::joint`]).
    joint: [usize; 5],
    /// k0, kc, ks (m^2) per cylinder; zero for a cylinder on a joint outside 2..=7.
    k: [[f64; 3]; 5],
}

impl CylinderArms {
    pub fn new(model: &Model) -> Self {
        let mut arms = CylinderArms { joint: [0; 5], k: [[0.0; 3]; 5] };
        for (c, pins) in model.cylinders.iter().enumerate() {
            arms.joint[c] = pins.joint;
            let Some(row) = pins.joint.checked_sub(1).and_then(|j| model.dh.get(j)) else {
                continue;
            };
            let (sa, ca) = crate::dynamics::placement::twist_sin_cos(row.alpha_prev);
            let e = Vec3::new(row.a_prev, -sa * row.d, ca * row.d) - pins.base;
            let v = Vec3::new(e.x, ca * e.y + sa * e.z, ca * e.z - sa * e.y);
            let b = &pins.rod;
            arms.k[c] = [
                e.norm_squared() + b.norm_squared() + 2.0 * v.z * b.z,
                2.0 * (v.x * b.x + v.y * b.y),
                2.0 * (v.y * b.x - v.x * b.y),
            ];
        }
        arms
    }

    /// Moment arm dL/dq (m) of cylinder `c` (0 = joint 2) at its joint angle `q` (rad).
    #[inline]
    pub fn arm(&self, c: usize, q: f64) -> f64 {
        let (sq, cq) = q.sin_cos();
        self.arm_sin_cos(c, sq, cq)
    }

    /// Moment arm (m) of cylinder `c` from the sine and cosine of its joint angle.
    #[inline]
    fn arm_sin_cos(&self, c: usize, sq: f64, cq: f64) -> f64 {
        let [k0, kc, ks] = self.k[c];
        let l = (k0 + kc * cq + ks * sq).sqrt();
        (ks * cq - kc * sq) / (2.0 * l)
    }

    /// [`forces_from_torques`] with these arms: the same errors, forces equal to rounding
    /// (sin and cos of all joints at once by [`crate::simd::sin_cos`]).
    pub fn forces_from_torques(&self, q: &Vec7, tau: &Vec7) -> Result<[f64; 5], ModelError> {
        let (sin_q, cos_q) = crate::simd::sin_cos(&(*q).into());
        self.forces_from_sin_cos(&sin_q, &cos_q, tau)
    }

    /// [`CylinderArms::forces_from_torques`] from the sine and cosine of the joint angles as
    /// [`crate::simd::sin_cos`] gives them (e.g. kept by
    /// [`crate::dynamics::placement::Placements`]): bit for bit the same result.
    #[inline]
    #[allow(clippy::needless_range_loop)]
    pub fn forces_from_sin_cos(
        &self,
        sin_q: &[f64; crate::N],
        cos_q: &[f64; crate::N],
        tau: &Vec7,
    ) -> Result<[f64; 5], ModelError> {
        let mut f = [0.0; 5];
        for c in 0..5 {
            let joint = self.joint[c];
            if !(2..=crate::N).contains(&joint) {
                return Err(ModelError::InvalidParameter(format!("cylinder {c} drives joint {joint}, expected 2..=7")));
            }
            let arm = self.arm_sin_cos(c, sin_q[joint - 1], cos_q[joint - 1]);
            if !(arm.abs() >= DEAD_CENTRE_ARM) {
                return Err(ModelError::DeadCentre { joint, arm_m: arm });
            }
            f[c] = tau[joint - 1] / arm;
        }
        Ok(f)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Torque of cylinder `k` about its joint axis by the cross product, in frame {0}:
    /// `(r_OB x F u) . z_i` with r_OB from the joint origin to the rod pin, u from A to B (N m).
    /// An independent path (world-frame poses from `kinematics::frames`) used to check
    /// [`torques_from_forces`].
    fn torque_by_cross_product(model: &Model, k: usize, q: &Vec7, force: f64) -> Result<f64, ModelError> {
        let pins = model.cylinders.get(k).ok_or_else(|| ModelError::InvalidParameter(format!("no cylinder {k}")))?;
        if !(2..=crate::N).contains(&pins.joint) {
            return Err(ModelError::InvalidParameter(format!(
                "cylinder {k} drives joint {}, expected 2..=7",
                pins.joint
            )));
        }
        let j = pins.joint - 1;
        let fr = crate::kinematics::frames(model, q);
        let a = (fr[j - 1] * nalgebra::Point3::from(pins.base)).coords;
        let b = (fr[j] * nalgebra::Point3::from(pins.rod)).coords;
        let o = fr[j].translation.vector;
        let z = fr[j].rotation * Vec3::z();
        let ab = b - a;
        let len = ab.norm();
        if !(len > 0.0) {
            return Err(ModelError::DeadCentre { joint: pins.joint, arm_m: 0.0 });
        }
        Ok((b - o).cross(&(ab * (force / len))).dot(&z))
    }
    use crate::Model;

    /// Dense grid over each cylinder's joint range, other joints at random-ish values.
    fn grid(model: &Model, k: usize) -> impl Iterator<Item = Vec7> + '_ {
        let j = model.cylinders[k].joint - 1;
        let (lo, hi) = (model.limits.q_min[j], model.limits.q_max[j]);
        (0..=2000).map(move |s| {
            let mut q = crate::params::paper_waypoints()[(s % 8) as usize];
            q[j] = lo + (hi - lo) * s as f64 / 2000.0;
            q
        })
    }

    /// `x` agrees with `printed` to `decimals` decimals (within half a unit of the last one).
    fn agrees(printed: &str, decimals: usize, x: f64) -> bool {
        let p: f64 = printed.parse().unwrap_or_else(|_| panic!("not a number: {printed:?}"));
        (x - p).abs() <= 0.5 * 10f64.powi(-(decimals as i32)) * (1.0 + 1e-9)
    }

    /// The numbers of one table cell (`x`, `(x, y, z)` or `lo .. hi`) agree with `want` to the
    /// cell's printed digits (a bare `0` among decimals is read with its neighbours' digits).
    fn check_cell(joint: &str, cell: &str, want: &[f64]) {
        let parts: Vec<&str> = if cell.contains("..") {
            cell.split("..").map(str::trim).collect()
        } else if cell.starts_with('(') {
            cell.trim_matches(|c| c == '(' || c == ')').split(',').map(str::trim).collect()
        } else {
            vec![cell]
        };
        let decimals = parts.iter().map(|p| p.split_once('.').map_or(0, |(_, f)| f.len())).max().unwrap();
        assert_eq!(parts.len(), want.len(), "joint {joint}: cell {cell:?}");
        for (p, &x) in parts.iter().zip(want) {
            assert!(agrees(p, decimals, x), "joint {joint}: {p} in {cell:?} is not {x} to its digits");
        }
    }

    /// The module docs' table is what the code computes, to every printed digit, and its
    /// claims hold: the included angle stays within 41..139 deg (no dead centre, the arm keeps
    /// its sign), `L_max / L_min` is at most 1.721 (joint 4), joint 5 has the largest range
    /// (97 deg), and the smallest arm, joint 6's 78.6 mm, is 57 % above the 0.05 m floor.
    #[test]
    fn module_table_is_what_the_code_computes() {
        let m = Model::paper();
        let rows: Vec<Vec<&str>> = include_str!("cylinders.rs")
            .lines()
            .filter_map(|l| l.strip_prefix("//! | "))
            .map(|l| l.trim_end_matches(" |").split(" | ").map(str::trim).collect::<Vec<_>>())
            .filter(|r| r[0].parse::<usize>().is_ok())
            .collect();
        assert_eq!(rows.iter().map(|r| r[0]).collect::<Vec<_>>(), ["2", "3", "4", "5", "6"]);
        let (mut smallest_arm, mut largest_ratio) = ((f64::INFINITY, 0), (0.0, 0));
        for (k, row) in rows.iter().enumerate() {
            let (p, j) = (m.cylinders[k], row[0]);
            assert_eq!(row.len(), 9, "joint {j}: {row:?}");
            // The base pin in {i} at q_i = 0 is (a cos gamma, a sin gamma, 0).
            let local = dh_transform(&m.dh[p.joint - 1], 0.0).inverse_transform_point(&p.base.into());
            assert!(local.z.abs() < 1e-15, "joint {j}: base pin off the plane");
            check_cell(j, row[1], &[local.x.hypot(local.y)]);
            check_cell(j, row[2], &[p.rod.norm()]);
            check_cell(j, row[3], &[local.y.atan2(local.x).to_degrees()]);
            check_cell(j, row[4], p.base.as_slice());
            check_cell(j, row[5], p.rod.as_slice());
            let r = ranges(&m, k, 2000).unwrap();
            check_cell(j, row[6], &[r.length.0, r.length.1]);
            check_cell(j, row[7], &[r.arm.0, r.arm.1]);
            let phi = (r.included_angle.0.to_degrees(), r.included_angle.1.to_degrees());
            check_cell(j, row[8], &[phi.0, phi.1]);
            assert!(41.0 <= phi.0 && phi.1 <= 139.0, "joint {j}: included angle {phi:?} deg");
            assert!(r.arm.0 > 0.0, "joint {j}: the arm changes sign");
            if r.length.1 / r.length.0 > largest_ratio.0 {
                largest_ratio = (r.length.1 / r.length.0, p.joint);
            }
            if r.arm.0 < smallest_arm.0 {
                smallest_arm = (r.arm.0, p.joint);
            }
        }
        let range = |j: usize| (m.limits.q_max[j - 1] - m.limits.q_min[j - 1]).to_degrees();
        assert!((2..=6).all(|j| range(j) <= range(5)) && agrees("97", 0, range(5)), "joint 5: {} deg", range(5));
        let (ratio, joint) = largest_ratio;
        assert!(joint == 4 && agrees("1.721", 3, ratio), "joint {joint}: L_max / L_min = {ratio}");
        let (arm, joint) = smallest_arm;
        assert!(joint == 6 && agrees("78.6", 1, 1e3 * arm) && agrees("57", 0, 100.0 * (arm / 0.05 - 1.0)), "{arm} m");
    }

    /// L > 0 and |dL/dq| > 0.05 m everywhere in range; a stroke a real cylinder can make.
    #[test]
    fn length_positive_and_arm_bounded_away_from_zero() {
        let m = Model::paper();
        for k in 0..5 {
            let (mut lmin, mut lmax) = (f64::MAX, 0.0f64);
            for q in grid(&m, k) {
                let s = state(&m, k, &q, &Vec7::zeros());
                assert!(s.length > 0.0);
                assert!(s.arm.abs() > 0.05, "cylinder of joint {}: arm {} at q {}", k + 2, s.arm, q[k + 1]);
                lmin = lmin.min(s.length);
                lmax = lmax.max(s.length);
            }
            assert!(lmax / lmin < 1.8, "joint {}: L {lmin}..{lmax}", k + 2);
        }
    }

    /// Analytic dL/dq against a central difference of L, and dL/dt = dL/dq dq.
    #[test]
    fn arm_is_derivative_of_length() {
        let m = Model::paper();
        for k in 0..5 {
            for q in grid(&m, k).step_by(50) {
                let j = k + 1;
                let eps = 1e-6;
                let mut qp = q;
                qp[j] += eps;
                let mut qm = q;
                qm[j] -= eps;
                let fd =
                    (state(&m, k, &qp, &Vec7::zeros()).length - state(&m, k, &qm, &Vec7::zeros()).length) / (2.0 * eps);
                let dq = Vec7::from_fn(|i, _| 0.3 + 0.1 * i as f64);
                let s = state(&m, k, &q, &dq);
                assert!((s.arm - fd).abs() < 1e-8, "joint {}: {} vs {fd}", k + 2, s.arm);
                assert!((s.velocity - s.arm * dq[j]).abs() < 1e-15);
            }
        }
    }

    /// tau = F dL/dq equals (r_OB x F) . z_i computed in frame {0}; forces_from_torques inverts.
    #[test]
    fn torque_by_cross_product_equals_virtual_work() {
        let m = Model::paper();
        let f = [21000.0, -15000.0, 8000.0, 3000.0, -900.0];
        for k in 0..5 {
            for q in grid(&m, k).step_by(97) {
                let tau = torques_from_forces(&m, &q, &f);
                let cross = torque_by_cross_product(&m, k, &q, f[k]).unwrap();
                assert!((tau[k + 1] - cross).abs() < 1e-9 * f[k].abs(), "joint {}: {} vs {cross}", k + 2, tau[k + 1]);
                assert!(tau[0] == 0.0 && tau[6] == 0.0);
                let back = forces_from_torques(&m, &q, &tau).unwrap();
                assert!((back[k] - f[k]).abs() < 1e-9 * f[k].abs());
            }
        }
    }

    /// The closed-form arms of CylinderArms equal state()'s over each range and a full turn,
    /// and its forces_from_torques gives the same forces and the same errors.
    #[test]
    #[allow(clippy::needless_range_loop)]
    fn closed_form_arms_equal_state() {
        let m = Model::paper();
        let arms = CylinderArms::new(&m);
        let mut worst = 0.0f64;
        for k in 0..5 {
            let j = k + 1;
            let full_turn = (0..=720).map(|s| {
                let mut q = crate::params::paper_waypoints()[s % 8];
                q[j] = -core::f64::consts::PI + core::f64::consts::PI * s as f64 / 360.0;
                q
            });
            for q in grid(&m, k).chain(full_turn) {
                let a = state(&m, k, &q, &Vec7::zeros()).arm;
                let b = arms.arm(k, q[j]);
                // Relative to the arm's scale a b (its largest value is about a b / max(a, b)).
                worst = worst.max((a - b).abs() / DEFAULT_RADII[k].1);
            }
        }
        println!("closed-form arm vs state: {worst:.1e} of b");
        assert!(worst < 1e-14, "{worst}");
        let f = [21000.0, -15000.0, 8000.0, 3000.0, -900.0];
        for q in grid(&m, 2).step_by(101) {
            let tau = torques_from_forces(&m, &q, &f);
            let a = forces_from_torques(&m, &q, &tau).unwrap();
            let b = arms.forces_from_torques(&q, &tau).unwrap();
            for k in 0..5 {
                assert!((a[k] - b[k]).abs() < 1e-12 * f[k].abs(), "{k}: {} vs {}", a[k], b[k]);
            }
            // From the placements' sin and cos of q: the same forces bit for bit.
            let p = crate::dynamics::placement::Placements::new(&m, &q);
            assert_eq!(arms.forces_from_sin_cos(&p.sin_q, &p.cos_q, &tau).unwrap(), b);
        }
        let mut bad = Model::paper();
        bad.cylinders[1].base = Vec3::new(bad.dh[2].a_prev + 0.7, 0.0, 0.0);
        let q = Vec7::zeros();
        assert!(matches!(
            CylinderArms::new(&bad).forces_from_torques(&q, &Vec7::repeat(100.0)),
            Err(ModelError::DeadCentre { joint: 3, .. })
        ));
        let mut bad = Model::paper();
        bad.cylinders[4].joint = 9;
        assert!(matches!(
            CylinderArms::new(&bad).forces_from_torques(&q, &Vec7::repeat(100.0)),
            Err(ModelError::InvalidParameter(_))
        ));
    }

    #[test]
    fn dead_centre_is_an_error() {
        let mut m = Model::paper();
        // Put the base pin of joint 3's cylinder on the line through the axis and the rod pin.
        m.cylinders[1].base = Vec3::new(m.dh[2].a_prev + 0.7, 0.0, 0.0);
        let q = Vec7::zeros();
        match forces_from_torques(&m, &q, &Vec7::repeat(100.0)) {
            Err(ModelError::DeadCentre { joint: 3, .. }) => {}
            other => panic!("expected DeadCentre on joint 3, got {other:?}"),
        }
    }
}
