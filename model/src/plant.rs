//! The plant as an ODE: dynamics + friction + cylinder forces + external torque + end stops,
//! and its integration over a communication step with sub-steps of the fourth-order
//! Runge-Kutta-Nystrom method ([`crate::integrator::rkn4_step`], "RKN4"; step-size rule below).
//! The plant FMU and every in-process simulation call exactly this.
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
//! # Step-size rule
//!
//! A communication step h is cut into `n = ceil(h / h_max - 1e-9)` equal slots of `h / n`
//! (`h_max` default 1 ms). A slot is one RKN4 step if none of its four stage evaluations and
//! not its end state has a joint beyond a stop: then `tau_stop` is exactly zero in every
//! evaluation, the step is an RKN4 step of the smooth stop-free ODE, whose 1 ms accuracy on
//! the paper scenario equals 0.5 ms's (README, Performance). Otherwise (a stage or the end
//! beyond a stop, checked before each forward dynamics so an abort costs nothing further, or
//! a non-finite value) the slot is thrown away and redone from its start as
//! `ceil(slot / h_contact - 1e-9)` equal RKN4 sub-steps (`h_contact` default 0.5 ms): every
//! slot in which a stop acts is integrated exactly as the fixed 0.5 ms integrator does, with
//! `w h = 0.05`, inside RKN4's stability region (for this critically damped contact
//! `w h < 1.33`; RK4's bound is 2.79) by a factor 27, and still by 2.7 where the effective
//! inertia of a joint is ten times smaller than D_ii (w then sqrt(10) times larger, damping
//! ratio 3.2, bound `w h < 0.44`); at 1 ms the contact is under-resolved (a boom resting on
//! its stops keeps creeping at 1e-2 rad/s). The decision is per slot from the slot's own
//! start state, so the result is deterministic and does not depend on the communication step
//! as long as the slots coincide (1, 5, 20 ms steps with the defaults give bit-identical
//! results, contacts included). A grazing contact that starts and ends between two stage
//! points of a slot (0.5 ms apart) is not seen; fixed 0.5 ms steps had the same blind spot,
//! 0.25 ms wide.
//!
//! `h_contact >= h_max` (or end stops off) makes every slot a single RKN4 step without any
//! check: the fixed-step integrator with step <= h_max (so `h_max = h_contact = 5e-4` is
//! fixed 0.5 ms steps, and `h_max` alone below 5e-4 gives a fine reference).
//!
//! # Why RKN4
//!
//! Runge-Kutta-Nystrom of order 4 has RK4's order, velocity stages and weights, but evaluates
//! stages 2 and 3 at one position, so the forward dynamics' q-only half (pass 2a of the ABA:
//! transforms and articulated inertias, [`aba::Articulated`]) is computed 3 times per step, not
//! 4. On the paper scenario at 1 ms it changes CE and EC by less than their printed digits
//! against RK4, except tsmc_leso's nominal EC, which RK4 at 1 ms had 9e-5 off the converged
//! value and RKN4 matches to 5e-9 (README, The plant FMU); its stability bound for stiff
//! critically damped contact is about half RK4's, which `h_contact` leaves a wide margin to.

use crate::dynamics::{self, aba};
use crate::integrator::{rkn4_step, substeps, Position};
use crate::simd::all_finite;
use crate::{cylinders, friction, Model, ModelError, Vec7, N};

/// Natural frequency (rad/s) and damping ratio of the default end stops.
pub const STOP_OMEGA: f64 = 100.0;
pub const STOP_ZETA: f64 = 1.0;
/// D_ii at waypoint 1 (kg m^2), the inertia the default end stops are tuned for (SPEC.md;
/// the test `default_stops_match_inertia` checks it against the model).
pub const STOP_REFERENCE_INERTIA: [f64; N] = [1816.4, 1638.6, 1180.9, 209.45, 42.839, 26.052, 0.783];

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
        PlantConfig {
            stop_stiffness: k,
            stop_damping: c,
            ..Self::default()
        }
    }

    /// h_max and h_contact finite and > 0, stop stiffness and damping finite and >= 0 (plain
    /// loops: [`advance`] runs it on every call, [`Prepared`] once).
    pub fn validate(&self) -> Result<(), ModelError> {
        for (name, h) in [("h_max", self.h_max), ("h_contact", self.h_contact)] {
            if !(h.is_finite() && h > 0.0) {
                return Err(ModelError::InvalidParameter(format!(
                    "{name} must be finite and > 0, got {h}"
                )));
            }
        }
        let mut ok = true;
        for i in 0..N {
            let (k, c) = (self.stop_stiffness[i], self.stop_damping[i]);
            ok &= k.is_finite() & (k >= 0.0) & c.is_finite() & (c >= 0.0);
        }
        if !ok {
            return Err(ModelError::InvalidParameter(
                "end-stop stiffness and damping must be finite and >= 0".into(),
            ));
        }
        Ok(())
    }
}

impl Default for PlantConfig {
    /// Friction on, end stops on (tuned as in the module docs), h_max = 1e-3 s,
    /// h_contact = 5e-4 s.
    fn default() -> Self {
        let (k, c) = Self::stops_for(&Vec7::from(STOP_REFERENCE_INERTIA), STOP_OMEGA, STOP_ZETA);
        PlantConfig {
            friction_on: true,
            end_stops_on: true,
            stop_stiffness: k,
            stop_damping: c,
            h_max: 1e-3,
            h_contact: 5e-4,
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
    fn is_finite(&self) -> bool {
        all_finite(self.q.as_slice()) & all_finite(self.dq.as_slice())
    }
}

/// The torques acting at one state (N m), each with its sign in the equation of motion:
/// `D ddq + H dq + G = applied + cylinder - friction + stop`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PlantTorques {
    /// tau + tau_ext.
    pub applied: Vec7,
    /// Cylinder forces times moment arms.
    pub cylinder: Vec7,
    /// Friction Ff(dq) of Eq. 47 (zero if friction is off); it is subtracted.
    pub friction: Vec7,
    /// End-stop torque (zero inside the range or if stops are off).
    pub stop: Vec7,
}

impl PlantTorques {
    /// Net generalised force on the right-hand side (N m).
    pub fn total(&self) -> Vec7 {
        self.applied + self.cylinder - self.friction + self.stop
    }
}

/// End-stop torque (N m), see the module docs.
pub fn stop_torque(model: &Model, cfg: &PlantConfig, q: &Vec7, dq: &Vec7) -> Vec7 {
    let mut t = Vec7::zeros();
    if !cfg.end_stops_on {
        return t;
    }
    for i in 0..N {
        let (lo, hi) = (model.limits.q_min[i], model.limits.q_max[i]);
        let (k, c) = (cfg.stop_stiffness[i], cfg.stop_damping[i]);
        if q[i] > hi {
            t[i] = (-k * (q[i] - hi) - c * dq[i]).min(0.0);
        } else if q[i] < lo {
            t[i] = (-k * (q[i] - lo) - c * dq[i]).max(0.0);
        }
    }
    t
}

/// Friction torque Ff(dq) (N m) as the plant applies it (zero if friction is off).
#[inline]
pub fn friction_torque(model: &Model, cfg: &PlantConfig, dq: &Vec7) -> Vec7 {
    if cfg.friction_on {
        friction::friction_torque(&model.friction, dq)
    } else {
        Vec7::zeros()
    }
}

/// Every torque acting at `state` with `inputs`.
pub fn torques(model: &Model, cfg: &PlantConfig, state: &PlantState, inputs: &PlantInputs) -> PlantTorques {
    PlantTorques {
        applied: inputs.tau + inputs.tau_ext,
        cylinder: cylinders::torques_from_forces(model, &state.q, &inputs.cylinder_force),
        friction: friction_torque(model, cfg, &state.dq),
        stop: stop_torque(model, cfg, &state.q, &state.dq),
    }
}

/// Joint acceleration ddq (rad/s^2) at `state` with `inputs` (forward dynamics of the net torque).
pub fn acceleration(
    model: &Model,
    cfg: &PlantConfig,
    state: &PlantState,
    inputs: &PlantInputs,
) -> Result<Vec7, ModelError> {
    acceleration_under(model, state, &torques(model, cfg, state, inputs))
}

/// Forward dynamics of the net torque of `t` (the torques at `state`).
fn acceleration_under(model: &Model, state: &PlantState, t: &PlantTorques) -> Result<Vec7, ModelError> {
    finite_acceleration(dynamics::forward_dynamics(model, &state.q, &state.dq, &t.total())?)
}

/// `a` if finite, else the plant's NonFinite error.
#[inline(always)]
fn finite_acceleration(a: Vec7) -> Result<Vec7, ModelError> {
    if all_finite(a.as_slice()) {
        Ok(a)
    } else {
        Err(ModelError::NonFinite {
            what: "plant acceleration",
        })
    }
}

/// Which joints are beyond an end stop (outside the Table 2 range), for the FMU's warning.
#[inline]
pub fn joints_beyond_stops(model: &Model, q: &Vec7) -> [bool; N] {
    // `|`, not `||`: both comparisons of every joint, branch-free (packed compares).
    core::array::from_fn(|i| (q[i] > model.limits.q_max[i]) | (q[i] < model.limits.q_min[i]))
}

/// What the plant reports at one instant (the FMU's outputs besides q, dq and the pose).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PlantOutputs {
    /// Joint acceleration (rad/s^2); depends directly on the inputs.
    pub ddq: Vec7,
    /// Every torque acting (N m); `friction` is the FMU's `tau_f`.
    pub torques: PlantTorques,
    /// Cylinder length (m), rate (m/s) and moment arm (m) of joints 2..6.
    pub cylinders: [cylinders::CylinderState; 5],
    /// Joints beyond an end stop.
    pub beyond_stops: [bool; N],
}

/// The outputs at `state` with `inputs`.
pub fn outputs(
    model: &Model,
    cfg: &PlantConfig,
    state: &PlantState,
    inputs: &PlantInputs,
) -> Result<PlantOutputs, ModelError> {
    let t = torques(model, cfg, state, inputs);
    Ok(PlantOutputs {
        ddq: acceleration_under(model, state, &t)?,
        torques: t,
        cylinders: cylinders::states(model, &state.q, &state.dq),
        beyond_stops: joints_beyond_stops(model, &state.q),
    })
}

/// Total mechanical energy (J): kinetic + gravitational + end-stop springs (if on).
pub fn energy(model: &Model, cfg: &PlantConfig, state: &PlantState) -> f64 {
    // Both terms from one set of placements (as dynamics::kinetic_energy + potential_energy).
    let p = dynamics::placement::Placements::new(model, &state.q);
    let v = dynamics::coriolis::Velocities::new(&p, &state.dq);
    let mut e = dynamics::energy::kinetic(model, &p, &v) + dynamics::energy::potential(model, &p);
    if cfg.end_stops_on {
        for i in 0..N {
            let over = (state.q[i] - model.limits.q_max[i]).max(0.0) + (model.limits.q_min[i] - state.q[i]).max(0.0);
            e += 0.5 * cfg.stop_stiffness[i] * over * over;
        }
    }
    e
}

/// How [`advance_observed`] covered one communication step (cost counters).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct AdvanceStats {
    /// Slots of `h / ceil(h / h_max)` (module docs, step-size rule).
    pub slots: usize,
    /// Slots redone with `h_contact` sub-steps because a stop acted.
    pub contact_slots: usize,
    /// Accepted RKN4 steps.
    pub steps: usize,
    /// Forward-dynamics evaluations, including those of rejected single-step attempts.
    pub stages: usize,
}

/// What [`advance_prepared`] needs of `(model, cfg)` that does not change from one
/// communication step to the next: the config's validation ([`PlantConfig::validate`]) and
/// the links' rigid spatial inertias and the constant part of the link transforms for the
/// forward dynamics ([`aba::Linked`]), and the friction coefficients laid out for Eq. 47's
/// evaluation ([`friction::FrictionTerms`]). It is a function of `model.links`, `model.dh`, `model.gravity`,
/// `model.friction` and of `cfg`'s h_max, h_contact, stop stiffness and damping only: build it again after changing
/// any of them (the plant FMU does when a parameter is set). It also lends the steps the
/// storage of the q-only half of the forward dynamics (in `linked`, written at a stage before
/// it is read, so no value passes from one call to the next): kept here, it is not built
/// (2 kB zero-filled) for every step.
#[derive(Debug, Clone)]
pub struct Prepared {
    cfg: Result<(), ModelError>,
    linked: aba::Linked,
    /// `model.friction` laid out for the evaluation ([`friction::FrictionTerms`]).
    friction: friction::FrictionTerms,
    /// The slots of the last communication step, for the next of the same size.
    slots: Slots,
}

/// How a communication step of `h` is cut (module docs, step-size rule): `n` slots of `dt`,
/// a slot in which a stop acts into `k` sub-steps of `ds` (s). A function of the four keys
/// only, so kept for the next step with the same keys (the same integers and sizes, bit for
/// bit, without the two `ceil`s).
#[derive(Debug, Clone, Copy)]
struct Slots {
    /// Bits of h, h_max, h_contact (NaN before the first step: never a valid h) and end stops on.
    key: ([u64; 3], bool),
    n: usize,
    dt: f64,
    k: usize,
    ds: f64,
}

impl Slots {
    const NONE: Slots = Slots {
        key: ([u64::MAX; 3], false),
        n: 0,
        dt: 0.0,
        k: 0,
        ds: 0.0,
    };

    /// For a step of `h` (s) under `cfg`.
    #[cold]
    #[inline(never)]
    fn new(cfg: &PlantConfig, h: f64) -> Slots {
        let n = substeps(h, cfg.h_max);
        let dt = h / n as f64;
        // Sub-steps of a slot in which a stop acts; 1: every slot is one unchecked RKN4 step.
        let k = if cfg.end_stops_on {
            substeps(dt, cfg.h_contact)
        } else {
            1
        };
        Slots {
            key: Slots::key(cfg, h),
            n,
            dt,
            k,
            ds: dt / k as f64,
        }
    }

    #[inline(always)]
    fn key(cfg: &PlantConfig, h: f64) -> ([u64; 3], bool) {
        (
            [h.to_bits(), cfg.h_max.to_bits(), cfg.h_contact.to_bits()],
            cfg.end_stops_on,
        )
    }
}

impl PartialEq for Prepared {
    /// Equal what they were built from (`kept` is scratch storage).
    fn eq(&self, o: &Prepared) -> bool {
        self.cfg == o.cfg && self.linked == o.linked && self.friction == o.friction
    }
}

impl Prepared {
    pub fn new(model: &Model, cfg: &PlantConfig) -> Self {
        Prepared {
            cfg: cfg.validate(),
            linked: aba::Linked::new(model),
            friction: friction::FrictionTerms::new(&model.friction),
            slots: Slots::NONE,
        }
    }

    /// [`friction_torque`]`(model, cfg, dq)` (N m) for the `model` this was built for, bit for
    /// bit, from the kept coefficients.
    #[inline]
    pub fn friction_torque(&self, cfg: &PlantConfig, dq: &Vec7) -> Vec7 {
        if cfg.friction_on {
            friction::friction_torque_terms(&self.friction, dq)
        } else {
            Vec7::zeros()
        }
    }
}

/// Advance `state` by `h` seconds with inputs held, by the step-size rule of the module docs.
/// On error (h <= 0, bad config, non-finite input or state) `state` is left unchanged.
pub fn advance(
    model: &Model,
    cfg: &PlantConfig,
    state: &mut PlantState,
    inputs: &PlantInputs,
    h: f64,
) -> Result<(), ModelError> {
    advance_observed(model, cfg, state, inputs, h, |_, _| {}).map(|_| ())
}

/// [`advance`], calling `observe(t, state)` after every accepted RKN4 step with the time `t` (s)
/// since the start of the communication step (the FMU logs stop entries from it). A slot
/// taken as one step never ends beyond a stop.
pub fn advance_observed(
    model: &Model,
    cfg: &PlantConfig,
    state: &mut PlantState,
    inputs: &PlantInputs,
    h: f64,
    observe: impl FnMut(f64, &PlantState),
) -> Result<AdvanceStats, ModelError> {
    let mut observe = observe;
    advance_prepared(
        model,
        cfg,
        &mut Prepared::new(model, cfg),
        state,
        inputs,
        h,
        None,
        |t, s, _| observe(t, s),
    )
}

/// [`advance_observed`] with `prep` = `Prepared::new(model, cfg)` kept by the caller (the same
/// result and the same errors, in the same order, bit for bit).
///
/// `start_friction`, if given, must be `friction_torque(model, cfg, &state.dq)` (what the
/// plant FMU has already computed for its `tau_f` output at this state): the first stage
/// evaluation, at the start state, then takes it instead of evaluating Eq. 47 again (the same
/// value, so the same result bit for bit; one friction evaluation less per step).
///
/// `observe(t, state, stopped)` is told besides whether a stop acts at `state`: `stopped` is
/// `cfg.end_stops_on && beyond_any_stop(model, &state.q)`, known without a test after a slot
/// taken as one RKN4 step (which never ends beyond a stop).
#[allow(clippy::too_many_arguments)]
pub fn advance_prepared(
    model: &Model,
    cfg: &PlantConfig,
    prep: &mut Prepared,
    state: &mut PlantState,
    inputs: &PlantInputs,
    h: f64,
    start_friction: Option<&Vec7>,
    mut observe: impl FnMut(f64, &PlantState, bool),
) -> Result<AdvanceStats, ModelError> {
    // (`0 < h <= MAX` is `h` finite and > 0, NaN excluded: two comparisons.)
    if !(h > 0.0 && h <= f64::MAX) {
        return Err(ModelError::InvalidParameter(format!(
            "communication step must be finite and > 0, got {h}"
        )));
    }
    if let Err(e) = &prep.cfg {
        return Err(e.clone());
    }
    if !state.is_finite() {
        return Err(ModelError::NonFinite { what: "plant state" });
    }
    let inputs_finite =
        all_finite(inputs.tau.as_slice()) & all_finite(inputs.tau_ext.as_slice()) & all_finite(&inputs.cylinder_force);
    if !inputs_finite {
        return Err(ModelError::NonFinite { what: "plant inputs" });
    }
    if prep.slots.key != Slots::key(cfg, h) {
        prep.slots = Slots::new(cfg, h);
    }
    let Slots { n, dt, k, ds, .. } = prep.slots;
    let kept = &mut prep.linked;
    let held = Held::new(model, cfg, &prep.friction, inputs);
    let mut st = AdvanceStats {
        slots: n,
        ..Default::default()
    };
    let mut s = *state;
    for j in 0..n {
        // Friction at this slot's start state if known (only at the step's start).
        let start = if j == 0 { start_friction } else { None };
        if k > 1 {
            if let Some(next) = free_step(&held, kept, &s, dt, start, &mut st.stages) {
                s = next;
                st.steps += 1;
                observe((j + 1) as f64 * dt, &s, false);
                continue;
            }
            st.contact_slots += 1;
        }
        for i in 0..k {
            let mut first = if i == 0 { start } else { None };
            let (q, dq) = rkn4_step(&s.q, &s.dq, ds, |at, q, dq| {
                st.stages += 1;
                held.acceleration(at, kept, q, dq, true, first.take())
            })?;
            s = PlantState { q, dq };
            if !s.is_finite() {
                return Err(ModelError::NonFinite { what: "plant state" });
            }
            st.steps += 1;
            observe(
                (j * k + i + 1) as f64 * ds,
                &s,
                cfg.end_stops_on && beyond_any_stop(model, &s.q),
            );
        }
    }
    *state = s;
    Ok(st)
}

/// What every stage of one communication step shares: the inputs are held, so tau + tau_ext
/// is summed once, and the cylinder torques are known to be zero when every force is
/// (`cylinders::torques_from_forces` skips a zero force: the same +0.0 entries).
struct Held<'a> {
    model: &'a Model,
    cfg: &'a PlantConfig,
    /// `model.friction` as [`Prepared`] keeps it.
    friction: &'a friction::FrictionTerms,
    inputs: &'a PlantInputs,
    applied: Vec7,
    cylinders: bool,
    /// `applied + 0` (the zero cylinder torques added, as in [`acceleration`]), used where
    /// `cylinders` is false.
    applied_no_cylinders: Vec7,
}

impl<'a> Held<'a> {
    #[inline(always)]
    fn new(
        model: &'a Model,
        cfg: &'a PlantConfig,
        friction: &'a friction::FrictionTerms,
        inputs: &'a PlantInputs,
    ) -> Self {
        let applied = inputs.tau + inputs.tau_ext;
        Held {
            model,
            cfg,
            friction,
            inputs,
            applied,
            cylinders: inputs.cylinder_force.iter().any(|&f| f != 0.0),
            applied_no_cylinders: applied + Vec7::zeros(),
        }
    }

    /// [`acceleration`] at (q, dq), bit for bit: the same net torque `applied + cylinder -
    /// friction + stop` summed in the same order. `stops` false where no joint is beyond a
    /// stop (then `stop_torque` is exactly zero, and zero is added); `friction` is
    /// `friction_torque(model, cfg, dq)` where the caller has it. `at` is the integrator's
    /// [`Position`]: the q-only half of the forward dynamics is computed into `kept`, except
    /// again at the position before, where it is taken from `kept` (bit for bit the same).
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn acceleration(
        &self,
        at: Position,
        kept: &mut aba::Linked,
        q: &Vec7,
        dq: &Vec7,
        stops: bool,
        friction: Option<&Vec7>,
    ) -> Result<Vec7, ModelError> {
        let (model, cfg) = (self.model, self.cfg);
        // applied + cylinder, in this order.
        let applied = if self.cylinders {
            self.applied + cylinders::torques_from_forces(model, q, &self.inputs.cylinder_force)
        } else {
            self.applied_no_cylinders
        };
        let stop = if stops {
            stop_torque(model, cfg, q, dq)
        } else {
            Vec7::zeros()
        };
        let friction = match friction {
            Some(f) => *f,
            None if cfg.friction_on => friction::friction_torque_terms(self.friction, dq),
            None => Vec7::zeros(),
        };
        let total = applied - friction + stop;
        if at != Position::Again {
            kept.compute(model, q)?;
        }
        finite_acceleration(kept.forward_dynamics(dq, &total))
    }
}

/// Whether any joint is beyond its stop: exactly where `stop_torque` can be nonzero. Every
/// joint is compared (no early exit, no branch per joint: packed compares and one test).
#[inline(always)]
pub fn beyond_any_stop(model: &Model, q: &Vec7) -> bool {
    let (lo, hi) = (&model.limits.q_min, &model.limits.q_max);
    let mut any = false;
    for i in 0..N {
        any |= (q[i] > hi[i]) | (q[i] < lo[i]);
    }
    any
}

/// One RKN4 step of `dt` from `s` if no stage and not the end has a joint beyond a stop and
/// everything stays finite; `None` (at the first stage beyond a stop, before its forward
/// dynamics) otherwise.
#[inline]
fn free_step(
    held: &Held,
    kept: &mut aba::Linked,
    s: &PlantState,
    dt: f64,
    start_friction: Option<&Vec7>,
    stages: &mut usize,
) -> Option<PlantState> {
    let model = held.model;
    let mut first = start_friction;
    let (q, dq) = rkn4_step(
        &s.q,
        &s.dq,
        dt,
        #[inline(always)]
        |at, q, dq| {
            // (Stage 3 is at stage 2's position, already checked.)
            if at != Position::Again && beyond_any_stop(model, q) {
                return Err(());
            }
            *stages += 1;
            held.acceleration(at, kept, q, dq, false, first.take()).map_err(|_| ())
        },
    )
    .ok()?;
    let next = PlantState { q, dq };
    (next.is_finite() && !beyond_any_stop(model, &next.q)).then_some(next)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    /// The stage evaluation of `advance` (inputs summed once, zero cylinder forces skipped,
    /// rigid inertias kept, no stop torque where no joint is beyond a stop, the q-only half of
    /// the forward dynamics kept and used again at the same q) equals `acceleration` bit for bit: inside and beyond the stops, with zero (also -0.0) and
    /// nonzero cylinder forces, for the paper's arm and one with payload and mass scale.
    #[test]
    fn stage_equals_acceleration_bit_for_bit() {
        let mut r = rand::rngs::SmallRng::seed_from_u64(0x5a6e);
        for model in [Model::paper(), Model::paper().with_uncertainty(12.0, 1.15).unwrap()] {
            let cfg = PlantConfig::for_model(&model);
            let lim = model.limits;
            for k in 0..600 {
                let inputs = PlantInputs {
                    tau: Vec7::from_fn(|i, _| r.gen_range(-lim.tau_max[i]..lim.tau_max[i])),
                    cylinder_force: match k % 3 {
                        0 => [0.0; 5],
                        1 => [-0.0, 0.0, -0.0, 0.0, 0.0],
                        _ => core::array::from_fn(|_| r.gen_range(-5e4..5e4)),
                    },
                    tau_ext: Vec7::from_fn(|_, _| r.gen_range(-50.0..50.0)),
                };
                let terms = friction::FrictionTerms::new(&model.friction);
                let held = Held::new(&model, &cfg, &terms, &inputs);
                // Half of the states a little beyond the range (stops acting).
                let over = if k % 2 == 0 { 0.0 } else { 0.05 };
                let q = Vec7::from_fn(|i, _| r.gen_range(lim.q_min[i] - over..lim.q_max[i] + over));
                let dq = Vec7::from_fn(|i, _| r.gen_range(-lim.dq_max[i]..lim.dq_max[i]));
                let want = acceleration(&model, &cfg, &PlantState { q, dq }, &inputs).unwrap();
                let mut kept = aba::Linked::new(&model);
                let f = friction_torque(&model, &cfg, &dq);
                let free = !beyond_any_stop(&model, &q);
                for at in [Position::Once, Position::Shared] {
                    let got = held.acceleration(at, &mut kept, &q, &dq, true, None).unwrap();
                    assert_eq!(got.map(f64::to_bits), want.map(f64::to_bits), "state {k}, {at:?}");
                    let got = held.acceleration(at, &mut kept, &q, &dq, true, Some(&f)).unwrap();
                    assert_eq!(
                        got.map(f64::to_bits),
                        want.map(f64::to_bits),
                        "state {k}, {at:?}, friction given"
                    );
                    if free {
                        let got = held.acceleration(at, &mut kept, &q, &dq, false, None).unwrap();
                        assert_eq!(
                            got.map(f64::to_bits),
                            want.map(f64::to_bits),
                            "state {k}, {at:?}, no stop"
                        );
                    }
                }
                // Again at the kept q, with other rates: as evaluated afresh.
                let dq2 = Vec7::from_fn(|i, _| r.gen_range(-lim.dq_max[i]..lim.dq_max[i]));
                let want2 = acceleration(&model, &cfg, &PlantState { q, dq: dq2 }, &inputs).unwrap();
                let got = held
                    .acceleration(Position::Again, &mut kept, &q, &dq2, true, None)
                    .unwrap();
                assert_eq!(got.map(f64::to_bits), want2.map(f64::to_bits), "state {k}, again");
            }
        }
    }

    /// The friction at the start state, passed in, gives the same step bit for bit as
    /// evaluating it (one slot, several slots, a slot redone because a stop acts); a wrong
    /// value would change the result, so it is used where it belongs (the first stage only).
    #[test]
    fn start_friction_gives_the_same_step() {
        let model = Model::paper();
        let cfg = PlantConfig::default();
        let mut prep = Prepared::new(&model, &cfg);
        let lim = model.limits;
        let mut r = rand::rngs::SmallRng::seed_from_u64(0xf51c);
        let mut contact_seen = false;
        for k in 0..60 {
            // Every third state starts beyond joint 4's upper stop, moving outwards.
            let mut q = Vec7::from_fn(|i, _| r.gen_range(lim.q_min[i] + 0.1..lim.q_max[i] - 0.1));
            let mut dq = Vec7::from_fn(|i, _| r.gen_range(-lim.dq_max[i]..lim.dq_max[i]));
            if k % 3 == 0 {
                q[3] = lim.q_max[3] + 1e-3;
                dq[3] = 0.5;
            }
            let inputs = PlantInputs {
                tau: Vec7::from_fn(|i, _| r.gen_range(-0.3 * lim.tau_max[i]..0.3 * lim.tau_max[i])),
                ..Default::default()
            };
            let h = [1e-3, 5e-3, 2.5e-3][k % 3];
            let s0 = PlantState { q, dq };
            let (mut want, mut got, mut wrong) = (s0, s0, s0);
            let st = advance_prepared(&model, &cfg, &mut prep, &mut want, &inputs, h, None, |_, _, _| {}).unwrap();
            contact_seen |= st.contact_slots > 0;
            let f = friction_torque(&model, &cfg, &dq);
            advance_prepared(&model, &cfg, &mut prep, &mut got, &inputs, h, Some(&f), |_, _, _| {}).unwrap();
            assert_eq!(got.q.map(f64::to_bits), want.q.map(f64::to_bits), "state {k}");
            assert_eq!(got.dq.map(f64::to_bits), want.dq.map(f64::to_bits), "state {k}");
            let off = f + Vec7::repeat(1.0);
            advance_prepared(
                &model,
                &cfg,
                &mut prep,
                &mut wrong,
                &inputs,
                h,
                Some(&off),
                |_, _, _| {},
            )
            .unwrap();
            assert_ne!(wrong.dq, want.dq, "state {k}: the given friction is not used");
        }
        assert!(contact_seen, "no slot was redone for a stop");
    }

    #[test]
    fn prepared_keeps_the_config_error() {
        let m = Model::paper();
        let bad = PlantConfig {
            h_contact: f64::NAN,
            ..PlantConfig::default()
        };
        let mut prep = Prepared::new(&m, &bad);
        let mut s = PlantState::at_rest(crate::params::paper_waypoints()[0]);
        let e = advance_prepared(
            &m,
            &bad,
            &mut prep,
            &mut s,
            &PlantInputs::default(),
            1e-3,
            None,
            |_, _, _| {},
        );
        assert_eq!(e.unwrap_err(), bad.validate().unwrap_err());
        // The step size is checked first, as by `advance`.
        let e = advance_prepared(
            &m,
            &bad,
            &mut prep,
            &mut s,
            &PlantInputs::default(),
            -1.0,
            None,
            |_, _, _| {},
        );
        assert_eq!(
            e,
            advance_observed(&m, &bad, &mut s, &PlantInputs::default(), -1.0, |_, _| {})
        );
        let stiff = PlantConfig {
            stop_damping: Vec7::from_fn(|i, _| if i == 3 { -1.0 } else { 0.0 }),
            ..PlantConfig::default()
        };
        assert!(matches!(stiff.validate(), Err(ModelError::InvalidParameter(_))));
    }
}
