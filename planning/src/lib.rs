//! Trajectory planning of Sec. 4: septic segments through joint waypoints, a real-coded GA
//! over the segment times on the weighted objective f = w1 S1 + w2 S2 + w3 S3 + w4 S4 with the
//! Table 2 limits as constraints, and IK of Cartesian waypoints with a GA over the redundant q2.
//!
//! Modules: [`poly`] (exact polynomial calculus), [`objectives`] (S1..S4, f),
//! [`constraints`] (Table 2 limits), [`ga`] (the GA), [`timing`] (the segment-time problem),
//! [`ik_waypoints`] (Cartesian waypoints), [`plan_file`] (the JSON parameter file), `plot`
//! (convergence PNG, feature `plot`).

// `!(x > 0.0)` and the like are how a NaN fails a test: every such comparison is meant.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod constraints;
pub mod ga;
pub mod ik_waypoints;
pub mod objectives;
pub mod plan_file;
#[cfg(feature = "plot")]
pub mod plot;
pub mod poly;
pub mod timing;

pub use ga::{GaConfig, GaResult};
pub use objectives::{Definitions, Objectives, Weights};
pub use plan_file::PlanFile;
pub use timing::{PlanResult, TimingEvaluation, TimingProblem};
