//! The plant: dynamics + friction + cylinder forces + external torque + end stops as an ODE
//! ([`ode`]), and its integration over a communication step with sub-steps of the
//! fourth-order Runge-Kutta-Nystrom method ([`step`]: the step-size rule and the contact
//! refinement); [`stops`] tells when a joint enters an end stop. The plant FMU and every
//! in-process simulation call exactly this.
//!
//! `D(q) ddq + H(q, dq) dq + G(q) = tau + tau_cyl + tau_ext - Ff(dq) + tau_stop(q, dq)` with
//! `tau_cyl = F dL/dq` (joints 2..6), Ff of Eq. 47 (if `friction_on`) and the end-stop torque
//! (if `end_stops_on`).
//!
//! # End stops
//!
//! Beyond a Table 2 limit a joint meets a stiff spring-damper: for `q > q_max`,
//! `tau_stop = min(0, -k (q - q_max) - c dq)` (and mirrored below `q_min`); inside the closed
//! range `[q_min, q_max]` it is exactly zero. The `min` makes the contact unilateral (a stop
//! pushes, never pulls the joint back out). Defaults: `k_i = D_ii w^2`, `c_i = 2 zeta D_ii w`
//! with `D_ii` the inertia diagonal at waypoint 1, `w = 100 rad/s` and `zeta = 1` (critically
//! damped for the joint's own inertia). The 8000 N m torque limit of joint 2 pushes it only
//! 3e-5 rad into its stop.
//!
//! # Bounded work and the physical range
//!
//! A communication step costs at most `max_substeps` RKN4 sub-steps (counted as if a stop
//! acted in every slot); a longer one is refused before any work with an error naming the
//! bound, so `h = 1e6` or `1e300` s answers at once. Every accepted sub-step must end inside
//! the physical range: finite, every `|dq_i| <= dq_bound` and, with end stops on, every joint
//! within [`STOP_OVERTRAVEL`] of its range. A sub-step outside it (the explicit integrator
//! past its stability bound at the rate reached, or inputs so far beyond the torque limits
//! that the exact motion itself leaves the range, e.g. `tau = 1e12` N m) ends the step with
//! an error and the state of the step's start kept: a step never returns an absurd state.
//! Inside the range the checks cost nothing extra (they replace the finiteness test).
//!
//! # Model, derived, work space
//!
//! The parameters are a [`Model`] and a [`PlantConfig`]; [`Plant::new`] builds from them
//! everything the steps need (the [`Derived`] model and the config's check) and a [`Workspace`]
//! is the scratch space of the steps. The free functions ([`advance`], [`acceleration`],
//! [`outputs`], ...) take the parameters and build what they need per call.

pub mod jacobian;
pub mod ode;
pub mod step;
pub mod stops;

pub use ode::{
    acceleration, beyond_any_stop, energy, friction_torque, joints_beyond_stops, outputs, stop_torque, torques,
    PlantOutputs, PlantTorques,
};
pub use step::{advance, AdvanceStats, Workspace};
pub use stops::{StopContacts, StopEntry};

use crate::simd::all_finite;
use crate::{dynamics, Derived, Model, ModelError, Vec7, N};

/// Natural frequency (rad/s) and damping ratio of the default end stops.
pub const STOP_OMEGA: f64 = 100.0;
pub const STOP_ZETA: f64 = 1.0;
/// D_ii at waypoint 1 (kg m^2), the inertia the default end stops are tuned for (SPEC.md;
/// the test `default_stops_match_inertia` checks it against the model).
pub const STOP_REFERENCE_INERTIA: [f64; N] = [1816.4, 1638.6, 1180.9, 209.45, 42.839, 26.052, 0.783];

/// How far (rad) a joint may be beyond an active end stop before the state counts as outside
/// the physical range (module docs): the default stops hold the torque limit at 3e-5 rad, so
/// 1 rad means a stop torque of about 2000 times the torque limit.
pub const STOP_OVERTRAVEL: f64 = 1.0;
/// Default `max_substeps` (10^7: 10^4 s in 1 ms slots, 5000 s if a stop acted in every slot;
/// about a minute of computing).
pub const MAX_SUBSTEPS: usize = 10_000_000;
/// Default `dq_bound` (rad/s): 300 times the Table 2 rate limits.
pub const DQ_BOUND: f64 = 1e3;

/// Switches and parameters of the plant that are not part of the rigid-body model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlantConfig {
    /// Joint friction of Eq. 47 on/off.
    pub friction_on: bool,
    /// Mechanical end stops at the Table 2 ranges on/off.
    pub end_stops_on: bool,
    /// End-stop stiffness (N m/rad) and damping (N m s/rad) per joint.
    pub stop_stiffness: Vec7,
    pub stop_damping: Vec7,
    /// Largest internal RKN4 step (s): a communication step is cut into slots of at most
    /// this, each one RKN4 step while no stop acts (module docs, step-size rule).
    pub h_max: f64,
    /// Largest RKN4 sub-step (s) of a slot in which a joint is beyond an end stop at a stage
    /// or at the end; `>= h_max` switches the refinement off.
    pub h_contact: f64,
    /// Most RKN4 sub-steps one communication step may take, counted as if a stop acted in
    /// every slot (`ceil(h / h_max) * ceil(slot / h_contact)`): a longer step is refused at
    /// once (module docs, bounded work).
    pub max_substeps: usize,
    /// Physical range of the joint rates (rad/s, every joint; >= 1, below the Table 2 rate
    /// limits it would make no sense): an accepted sub-step with a rate beyond it ends the
    /// step with an error (module docs, physical range).
    pub dq_bound: f64,
}

impl PlantConfig {
    /// End stops with natural frequency `omega` (rad/s) and damping ratio `zeta` for the
    /// inertias `d_ii` (kg m^2): `k = d w^2`, `c = 2 zeta d w`.
    pub fn stops_for(d_ii: &Vec7, omega: f64, zeta: f64) -> (Vec7, Vec7) {
        (d_ii * (omega * omega), d_ii * (2.0 * zeta * omega))
    }

    /// Default switches with the end stops tuned to `model`'s D_ii at waypoint 1 (use it
    /// with payload or mass scale).
    pub fn for_model(model: &Model) -> Self {
        let d = dynamics::mass_matrix(model, &crate::params::paper_waypoints()[0]);
        let (k, c) = Self::stops_for(&d.diagonal(), STOP_OMEGA, STOP_ZETA);
        PlantConfig { stop_stiffness: k, stop_damping: c, ..Self::default() }
    }

    /// h_max and h_contact finite and > 0, stop stiffness and damping finite and >= 0,
    /// max_substeps >= 1, dq_bound finite and >= 1 rad/s (checked once by [`Plant::new`]).
    pub fn validate(&self) -> Result<(), ModelError> {
        for (name, h) in [("h_max", self.h_max), ("h_contact", self.h_contact)] {
            if !(h.is_finite() && h > 0.0) {
                return Err(ModelError::InvalidParameter(format!("{name} must be finite and > 0, got {h}")));
            }
        }
        if self.max_substeps == 0 {
            return Err(ModelError::InvalidParameter("max_substeps must be >= 1".into()));
        }
        if !(self.dq_bound.is_finite() && self.dq_bound >= 1.0) {
            return Err(ModelError::InvalidParameter(format!(
                "dq_bound must be finite and >= 1 rad/s, got {}",
                self.dq_bound
            )));
        }
        let mut ok = true;
        for i in 0..N {
            let (k, c) = (self.stop_stiffness[i], self.stop_damping[i]);
            ok &= k.is_finite() & (k >= 0.0) & c.is_finite() & (c >= 0.0);
        }
        if !ok {
            return Err(ModelError::InvalidParameter("end-stop stiffness and damping must be finite and >= 0".into()));
        }
        Ok(())
    }
}

impl Default for PlantConfig {
    /// Friction on, end stops on (tuned as in the module docs), h_max = 1e-3 s,
    /// h_contact = 5e-4 s, [`MAX_SUBSTEPS`], [`DQ_BOUND`].
    fn default() -> Self {
        let (k, c) = Self::stops_for(&Vec7::from(STOP_REFERENCE_INERTIA), STOP_OMEGA, STOP_ZETA);
        PlantConfig {
            friction_on: true,
            end_stops_on: true,
            stop_stiffness: k,
            stop_damping: c,
            h_max: 1e-3,
            h_contact: 5e-4,
            max_substeps: MAX_SUBSTEPS,
            dq_bound: DQ_BOUND,
        }
    }
}

/// Inputs held constant over one communication step.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PlantInputs {
    /// Joint / hydraulic-motor torque (N m).
    pub tau: Vec7,
    /// Cylinder forces of joints 2..6 (N), added as F dL/dq.
    pub cylinder_force: [f64; 5],
    /// External disturbance torque (N m).
    pub tau_ext: Vec7,
}

/// Continuous state.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PlantState {
    pub q: Vec7,
    pub dq: Vec7,
}

impl PlantState {
    /// At rest at `q` (rad).
    pub fn at_rest(q: Vec7) -> Self {
        PlantState { q, dq: Vec7::zeros() }
    }
    #[inline(always)]
    pub(crate) fn is_finite(&self) -> bool {
        all_finite(self.q.as_slice()) & all_finite(self.dq.as_slice())
    }
}

/// The plant built from its parameters: the [`Derived`] model and the config, with the
/// config's check ([`PlantConfig::validate`]) kept for the steps, which report it. It owns its
/// parameters, so it cannot go stale: after a parameter change build a new one.
#[derive(Debug, Clone)]
pub struct Plant {
    arm: Derived,
    cfg: PlantConfig,
    checked: Result<(), ModelError>,
    /// `f64::MAX / dq_bound`: a joint rate times it overflows exactly beyond the bound (the
    /// range test of every sub-step, `simd::all_finite_and_within`).
    dq_scale: f64,
    /// (dq, Ff(dq)): the friction this plant last reported ([`Plant::remember_friction_torque`]).
    remembered: Option<(Vec7, Vec7)>,
}

impl Plant {
    pub fn new(model: &Model, cfg: &PlantConfig) -> Plant {
        let dq_scale = f64::MAX / cfg.dq_bound;
        Plant { arm: Derived::new(model), cfg: *cfg, checked: cfg.validate(), dq_scale, remembered: None }
    }

    #[inline(always)]
    pub fn model(&self) -> &Model {
        self.arm.model()
    }

    #[inline(always)]
    pub fn config(&self) -> &PlantConfig {
        &self.cfg
    }

    #[inline(always)]
    pub fn derived(&self) -> &Derived {
        &self.arm
    }

    /// [`friction_torque`] (N m) at joint rates `dq` (rad/s), bit for bit.
    #[inline]
    pub fn friction_torque(&self, dq: &Vec7) -> Vec7 {
        if self.cfg.friction_on {
            self.arm.friction_torque(dq)
        } else {
            Vec7::zeros()
        }
    }
}

impl PartialEq for Plant {
    /// Equal when built from equal parameters.
    fn eq(&self, o: &Plant) -> bool {
        self.arm == o.arm && self.cfg == o.cfg
    }
}
