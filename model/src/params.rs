//! The constant description of the arm: D-H table (Table 1), link inertial data (Appendix A),
//! joint limits (Table 2), torque limits, friction coefficients (Tables 7/8), hydraulic cylinder
//! pins (our choice, see [`crate::cylinders`]), waypoints (Tables 5/6) and segment times.
//!
//! Verified readings (SPEC.md): modified (Craig) D-H with
//! `T(i-1,i) = RotX(alpha_{i-1}) TransX(a_{i-1}) RotZ(q_i) TransZ(d_i)`; alpha_1 = -90 deg,
//! alpha_5 = alpha_6 = +90 deg; inertia tensors about the link's centre of mass with axes
//! parallel to frame {i}, products of inertia positive as printed; g = 9.8 m/s^2 along -Z0.

use crate::cylinders::CylinderPins;
use crate::{Mat3, Vec3, Vec7, N};
use serde::{Deserialize, Serialize};

/// One row of the modified D-H table. The joint variable q_i is added to theta (offset 0).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct DhRow {
    /// alpha_{i-1} (rad): twist about X_{i-1}.
    pub alpha_prev: f64,
    /// a_{i-1} (m): distance along X_{i-1}.
    pub a_prev: f64,
    /// d_i (m): offset along Z_i.
    pub d: f64,
}

/// Inertial data of one link, expressed in its frame {i}.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LinkInertia {
    /// Mass (kg).
    pub mass: f64,
    /// Centre of mass in frame {i} (m).
    pub com: Vec3,
    /// Inertia tensor about the centre of mass, axes parallel to frame {i} (kg m^2).
    pub inertia_com: Mat3,
}

/// Joint limits of Table 2 and the torque limits.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct JointLimits {
    /// Lower end of the joint range (rad).
    pub q_min: Vec7,
    /// Upper end of the joint range (rad).
    pub q_max: Vec7,
    /// Maximum |velocity| (rad/s).
    pub dq_max: Vec7,
    /// Maximum |acceleration| (rad/s^2).
    pub ddq_max: Vec7,
    /// Maximum |jerk| (rad/s^3).
    pub dddq_max: Vec7,
    /// Maximum |torque| (N m).
    pub tau_max: Vec7,
}

/// Joint friction of Eq. 47: `Ff = a1 (tanh(b1 dq) - tanh(b2 dq)) + a2 tanh(b3 dq) + a3 dq`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FrictionParams {
    /// (a1 (N m), a2 (N m), a3 (N m s/rad)) per joint (Table 7).
    pub a: [[f64; 3]; N],
    /// (b1, b2, b3) (s/rad) per joint (Table 8).
    pub b: [[f64; 3]; N],
}

/// The parameters of the manipulator (the "Model" of Pinocchio's Model/Data split; what
/// follows from them is [`crate::Derived`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Model {
    pub dh: [DhRow; N],
    /// Link inertial data, a payload included ([`Model::with_uncertainty`]).
    pub links: [LinkInertia; N],
    /// Gravitational acceleration (m/s^2), acting along -Z0.
    pub gravity: f64,
    pub limits: JointLimits,
    pub friction: FrictionParams,
    /// Cylinder pins of joints 2..6 (index 0 is joint 2).
    pub cylinders: [CylinderPins; 5],
}

fn deg(x: f64) -> f64 {
    x.to_radians()
}

fn sym(xx: f64, yy: f64, zz: f64, xy: f64, xz: f64, yz: f64) -> Mat3 {
    Mat3::new(xx, xy, xz, xy, yy, yz, xz, yz, zz)
}

/// D-H table (Table 1, SPEC.md signs).
pub fn paper_dh() -> [DhRow; N] {
    let r = |alpha_deg: f64, a_mm: f64, d_mm: f64| DhRow {
        alpha_prev: deg(alpha_deg),
        a_prev: a_mm * 1e-3,
        d: d_mm * 1e-3,
    };
    [
        r(0.0, 0.0, 143.0),
        r(-90.0, 270.0, 0.0),
        r(0.0, 870.0, 0.0),
        r(0.0, 1787.0, 0.0),
        r(0.0, 1020.0, 0.0),
        r(90.0, 210.0, 130.0),
        r(90.0, 0.0, 760.0),
    ]
}

/// Link inertial data (Appendix A, Table A1).
pub fn paper_links() -> [LinkInertia; N] {
    let l = |m: f64, c: [f64; 3], i: Mat3| LinkInertia { mass: m, com: Vec3::new(c[0], c[1], c[2]), inertia_com: i };
    [
        l(158.026, [0.037, 0.000, 0.070], sym(10.000, 12.755, 7.157, 0.001, 0.788, 0.010)),
        l(60.595, [0.132, 0.542, 0.001], sym(4.984, 2.182, 6.940, 1.266, 0.003, 0.007)),
        l(84.995, [0.884, 0.114, 0.000], sym(1.679, 17.312, 18.492, 0.804, 0.011, 0.004)),
        l(68.303, [0.332, 0.017, 0.002], sym(2.076, 8.495, 10.322, 0.050, 0.009, 0.001)),
        l(44.202, [0.062, 0.187, 0.061], sym(1.690, 2.428, 3.138, 0.961, 0.048, 0.209)),
        l(14.487, [0.058, 0.063, 0.028], sym(0.271, 0.355, 0.426, 0.125, 0.042, 0.025)),
        l(28.147, [0.000, 0.000, 0.175], sym(0.645, 0.913, 0.783, 0.001, 0.002, 0.001)),
    ]
}

/// Joint limits (Table 2) and torque limits (SPEC.md).
// The paper prints 3.14, 1.57...: its rounded numbers, not pi (so not `consts::PI`).
#[allow(clippy::approx_constant)]
pub fn paper_limits() -> JointLimits {
    JointLimits {
        q_min: Vec7::from([-3.14, -1.55, 0.69, -0.08, -0.24, 1.02, -3.14]),
        q_max: Vec7::from([3.14, -0.87, 1.39, 1.13, 1.46, 2.41, 3.14]),
        dq_max: Vec7::from([2.61, 2.61, 3.14, 3.14, 3.35, 3.35, 3.35]),
        ddq_max: Vec7::repeat(3.52),
        dddq_max: Vec7::repeat(3.32),
        tau_max: Vec7::from([9000.0, 8000.0, 7000.0, 3000.0, 800.0, 100.0, 50.0]),
    }
}

/// Friction coefficients (Tables 7 and 8).
pub fn paper_friction() -> FrictionParams {
    FrictionParams {
        a: [[0.4, 0.2, 0.02]; N],
        b: [
            [2.0, 0.4, 1.0],
            [5.0, 1.0, 1.0],
            [3.0, 0.6, 1.0],
            [4.0, 0.5, 1.0],
            [1.0, 0.65, 1.0],
            [3.0, 0.55, 1.0],
            [4.0, 0.45, 1.0],
        ],
    }
}

/// The 8 joint-space waypoints of Tables 5 and 6 (rad); waypoint 1 is the initial state.
// Degrees converted to 4 decimals as printed (0.7854, 1.0472...), not exact fractions of pi.
#[allow(clippy::approx_constant)]
pub fn paper_waypoints() -> [Vec7; 8] {
    // Rows of Tables 5/6 are joints, columns are waypoints; here one array per waypoint.
    const J: [[f64; 8]; N] = [
        [0.0, 0.1745, 0.3491, 0.5236, 0.6981, 0.7854, 0.8727, 1.0472],
        [-1.2217, -1.3089, -1.3963, -1.3089, -1.3089, -1.3089, -1.3963, -1.3089],
        [1.0472, 0.9599, 0.8727, 0.7854, 0.9599, 1.0472, 0.9599, 0.7854],
        [0.5236, 0.3491, 0.4363, 0.5236, 0.1745, 0.3491, 0.4363, 0.5236],
        [0.6109, 0.6981, 0.7854, 1.0472, 0.8727, 1.0472, 0.9599, 0.5236],
        [1.7453, 1.9199, 1.8326, 1.5708, 1.6581, 1.6581, 1.7453, 1.7453],
        [0.0, 0.0873, 0.1745, 0.1745, 0.2618, 0.1745, 0.0873, 0.0],
    ];
    core::array::from_fn(|w| Vec7::from_fn(|j, _| J[j][w]))
}

/// Segment times after the paper's GA (s); total 13.87 s.
pub const PAPER_SEGMENT_TIMES: [f64; 7] = [1.82, 1.78, 2.20, 2.12, 1.92, 1.69, 2.34];
/// Unoptimised baseline segment times (s).
pub const BASELINE_SEGMENT_TIMES: [f64; 7] = [2.5; 7];
/// Tool origin at waypoint 1 according to the paper (Table 3), mm.
pub const PAPER_WAYPOINT1_TOOL_MM: [f64; 3] = [3942.13, 131.97, 211.427];

impl Model {
    /// The arm as published: nominal masses, no payload, g = 9.8 m/s^2.
    pub fn paper() -> Self {
        Model {
            dh: paper_dh(),
            links: paper_links(),
            gravity: 9.8,
            limits: paper_limits(),
            friction: paper_friction(),
            cylinders: crate::cylinders::default_pins(),
        }
    }

    /// `links` rebuilt from the paper's data (Table A1) with a mass scale (every link's mass and
    /// inertia multiplied by `mass_scale`) and a payload point mass (kg) at the origin of frame
    /// {7}; the other parameters kept.
    pub fn with_uncertainty(mut self, payload_mass: f64, mass_scale: f64) -> Result<Self, crate::ModelError> {
        if !(mass_scale.is_finite() && mass_scale > 0.0) {
            return Err(crate::ModelError::InvalidParameter(format!(
                "mass_scale must be finite and > 0, got {mass_scale}"
            )));
        }
        if !(payload_mass.is_finite() && payload_mass >= 0.0) {
            return Err(crate::ModelError::InvalidParameter(format!(
                "payload_mass must be finite and >= 0, got {payload_mass}"
            )));
        }
        let mut links = paper_links();
        for l in links.iter_mut() {
            l.mass *= mass_scale;
            l.inertia_com *= mass_scale;
        }
        if payload_mass > 0.0 {
            // Point mass at the origin of {7}: combine CoM, shift both inertias (parallel axes).
            let l = links[6];
            let m = l.mass + payload_mass;
            let c = l.com * (l.mass / m);
            let shift = |mass: f64, r: Vec3| mass * (Mat3::identity() * r.dot(&r) - r * r.transpose());
            let inertia = l.inertia_com + shift(l.mass, l.com - c) + shift(payload_mass, -c);
            links[6] = LinkInertia { mass: m, com: c, inertia_com: inertia };
        }
        self.links = links;
        Ok(self)
    }
}

impl Default for Model {
    fn default() -> Self {
        Model::paper()
    }
}
