//! Typed errors of the model library. No function of the library panics or returns NaN on
//! bad input: it returns one of these.

use thiserror::Error;

#[derive(Debug, Clone, PartialEq, Error)]
pub enum ModelError {
    #[error("joint {joint} at {value} rad is outside its range [{min}, {max}] rad")]
    OutsideRange { joint: usize, value: f64, min: f64, max: f64 },
    #[error("non-finite value in {what}")]
    NonFinite { what: &'static str },
    #[error("Jacobian is singular (smallest singular value {sigma_min:e})")]
    SingularJacobian { sigma_min: f64 },
    #[error("inverse kinematics: target out of reach ({reason})")]
    Unreachable { reason: String },
    #[error("inverse kinematics: no solution branch within the joint limits")]
    NoFeasibleBranch,
    #[error("cylinder of joint {joint} at dead centre (moment arm {arm_m:e} m)")]
    DeadCentre { joint: usize, arm_m: f64 },
    #[error("inertia matrix is not positive definite")]
    NotPositiveDefinite,
    #[error("invalid parameter: {0}")]
    InvalidParameter(String),
    #[error("state outside the physical range: {0} (the integration diverged, or the inputs are far beyond the torque limits)")]
    Unphysical(String),
}
