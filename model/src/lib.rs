//! The 7-DOF redundant hydraulic manipulator of Wang, Su & Li (Appl. Sci. 2026, 16, 6373).
//!
//! [`Model`] holds the parameters ([`params`]); [`Derived`] what follows from them, built once
//! by [`Derived::new`]; each consumer keeps its own work space (e.g. [`plant::Workspace`]).
//! Each algorithm lives in its own module, its fast path tested against a readable reference
//! ([`dynamics::reference`]). The crate's map is model/README.md.
//!
//! Units: SI throughout (m, kg, s, rad, N, N m) unless a name says otherwise.

// `!(x > 0.0)` and the like are how a NaN fails a test: every such comparison is meant.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod cylinders;
pub mod derived;
pub mod dynamics;
pub mod error;
pub mod friction;
pub mod ik;
pub mod integrator;
pub mod kinematics;
pub mod metrics;
pub mod params;
pub mod plant;
pub mod simd;
pub mod trajectory;

pub use derived::Derived;
pub use error::ModelError;
pub use params::Model;

/// Number of joints.
pub const N: usize = 7;
/// Joint-space vector (rad, rad/s, N m ... depending on use).
pub type Vec7 = nalgebra::SVector<f64, 7>;
/// Joint-space matrix (e.g. inertia matrix in kg m^2).
pub type Mat7 = nalgebra::SMatrix<f64, 7, 7>;
pub type Vec3 = nalgebra::Vector3<f64>;
pub type Mat3 = nalgebra::Matrix3<f64>;
/// Homogeneous transform.
pub type Iso3 = nalgebra::Isometry3<f64>;
