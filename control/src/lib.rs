//! Trajectory-tracking controllers of Sec. 5 of the paper and the methods it is compared with.
//!
//! - [`sliding`]: e, s = de + C e, reference velocity/acceleration (Eqs. 30-31);
//! - [`observer`]: sliding mode disturbance observer (Eqs. 32-36);
//! - [`fuzzy`]: adaptive fuzzy estimator of the observer residual (Eqs. 37-39);
//! - [`reaching_law`]: fast reaching law (Eq. 40), exponential law with saturation;
//! - [`tsmc_leso`]: the existing method \[9\] (terminal SMC + linear ESO);
//! - [`cholesky`]: the solve with D(q) for the nominal acceleration;
//! - [`method`], [`params`], [`controller`]: the sampled controller (Eq. 41) used by the FMU
//!   ([`controller::Sampled`]), [`clock`]: its time when a host steps it;
//! - [`closed_loop`]: in-process plant + controller co-simulation and the paper's metrics.

// `!(x > 0.0)` and the like are how a NaN fails a test: every such comparison is meant.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod cholesky;
pub mod clock;
pub mod closed_loop;
pub mod controller;
pub mod fuzzy;
pub mod method;
pub mod observer;
pub mod outputs;
pub mod params;
pub mod reaching_law;
pub mod sliding;
pub mod tsmc_leso;

pub use controller::{ControlOutputs, Controller, Evaluation, Sampled, STATE_LEN};
pub use method::Method;
pub use params::ControllerParams;
