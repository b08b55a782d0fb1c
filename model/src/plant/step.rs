//! The plant's integration over one communication step: the step-size rule, the contact
//! refinement and the observer of every accepted sub-step.
//!
//! A communication step h is cut into `n = ceil(h / h_max - 1e-9)` equal slots of `h / n`
//! (`h_max` default 1 ms). A slot is one RKN4 step if none of its four stage evaluations and
//! not its end state has a joint beyond a stop: then `tau_stop` is exactly zero in every
//! evaluation, the step is an RKN4 step of the smooth stop-free ODE, whose 1 ms accuracy on
//! the paper scenario equals 0.5 ms's. Otherwise (a stage or the end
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
//! transforms and articulated inertias, [`aba::Articulated::compute`]) is computed 3 times per step, not
//! 4. On the paper scenario at 1 ms it changes CE and EC by less than their printed digits
//! against RK4, except tsmc_leso's nominal EC, which RK4 at 1 ms had 9e-5 off the converged
//! value and RKN4 matches to 5e-9; its stability bound for stiff
//! critically damped contact is about half RK4's, which `h_contact` leaves a wide margin to.

#[cfg(test)]
use super::ode::friction_torque;
use super::ode::{beyond_any_stop, HeldInputs};
use super::{Plant, PlantConfig, PlantInputs, PlantState, STOP_OVERTRAVEL};
use crate::dynamics::aba;
use crate::integrator::{rkn4_step, substeps, Position};
use crate::simd::{all_finite, all_finite_and_within};
use crate::{Model, ModelError, Vec7};

/// How [`Plant::advance`] covered one communication step (cost counters).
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
    /// `n * k` (saturating): the sub-steps if a stop acted in every slot.
    most: usize,
}

impl Slots {
    const NONE: Slots = Slots { key: ([u64::MAX; 3], false), n: 0, dt: 0.0, k: 0, ds: 0.0, most: 0 };

    /// For a step of `h` (s) under `cfg`.
    #[cold]
    #[inline(never)]
    fn new(cfg: &PlantConfig, h: f64) -> Slots {
        let n = substeps(h, cfg.h_max);
        let dt = h / n as f64;
        // Sub-steps of a slot in which a stop acts; 1: every slot is one unchecked RKN4 step.
        let k = if cfg.end_stops_on { substeps(dt, cfg.h_contact) } else { 1 };
        Slots { key: Slots::key(cfg, h), n, dt, k, ds: dt / k as f64, most: n.saturating_mul(k) }
    }

    #[inline(always)]
    fn key(cfg: &PlantConfig, h: f64) -> ([u64; 3], bool) {
        ([h.to_bits(), cfg.h_max.to_bits(), cfg.h_contact.to_bits()], cfg.end_stops_on)
    }
}

/// The scratch space of [`Plant::advance`], kept by a caller that steps at every
/// communication step (the plant FMU): the q-only half of the forward dynamics (written at a
/// stage before it is read), the cut of the last step (a function of its size and the config,
/// `Slots`). What it keeps is a function of its key (the step size and the config), so one
/// work space serves any plant and any step.
#[derive(Debug, Clone)]
pub struct Workspace {
    aba: aba::Articulated,
    slots: Slots,
}

impl Default for Workspace {
    fn default() -> Self {
        Workspace { aba: aba::Articulated::default(), slots: Slots::NONE }
    }
}

impl PartialEq for Workspace {
    /// Work spaces are interchangeable: what one remembers only saves work.
    fn eq(&self, _: &Workspace) -> bool {
        true
    }
}

impl Plant {
    /// [`Plant::friction_torque`] at `dq` (rad/s), remembered by the plant: the first stage of
    /// the next step from a state with these rates takes it instead of evaluating Eq. 47 again.
    /// (A plant's parameters never change, so what it remembers is of its own friction.)
    #[inline]
    pub fn remember_friction_torque(&mut self, dq: &Vec7) -> Vec7 {
        let f = self.friction_torque(dq);
        self.remembered = Some((*dq, f));
        f
    }

    /// The friction remembered at joint rates `dq` (bit for bit), if any.
    #[inline(always)]
    fn remembered_at(&self, dq: &Vec7) -> Option<&Vec7> {
        match &self.remembered {
            Some((at, f)) if at.map(f64::to_bits) == dq.map(f64::to_bits) => Some(f),
            _ => None,
        }
    }

    /// Advance `state` by `h` seconds with `inputs` held, by the step-size rule of the module
    /// docs, calling `observe(t, state, stopped)` after every accepted RKN4 step with the time
    /// `t` (s) since the start of the step and whether a stop acts at `state` (`stopped` is
    /// `end_stops_on && beyond_any_stop(model, &state.q)`, known without a test after a slot
    /// taken as one RKN4 step, which never ends beyond a stop). On error (h not finite or not
    /// positive or needing more than `max_substeps` sub-steps, a bad config, a non-finite
    /// input or state, a non-positive-definite inertia, a sub-step outside the physical range:
    /// module docs) `state` is left unchanged.
    #[inline]
    pub fn advance(
        &self,
        ws: &mut Workspace,
        state: &mut PlantState,
        inputs: &PlantInputs,
        h: f64,
        observe: impl FnMut(f64, &PlantState, bool),
    ) -> Result<AdvanceStats, ModelError> {
        self.advance_with::<false>(ws, state, inputs, &PlantInputs::default(), h, observe)
    }

    /// [`Plant::advance`] with the inputs ramping over the step: at time `t` (s) since its
    /// start every RKN4 stage sees `inputs + rates * t` (`rates` in N m/s, N/s). Rates all
    /// zero give [`Plant::advance`]'s result (the same held values, up to the sign of a zero).
    pub fn advance_ramped(
        &self,
        ws: &mut Workspace,
        state: &mut PlantState,
        inputs: &PlantInputs,
        rates: &PlantInputs,
        h: f64,
        observe: impl FnMut(f64, &PlantState, bool),
    ) -> Result<AdvanceStats, ModelError> {
        if !inputs_finite(rates) {
            return Err(ModelError::NonFinite { what: "plant input rates" });
        }
        self.advance_with::<true>(ws, state, inputs, rates, h, observe)
    }

    /// The step of [`Plant::advance`] (`RAMP` false: `rates` unused, the stages see `inputs`)
    /// and of [`Plant::advance_ramped`].
    #[inline(always)]
    fn advance_with<const RAMP: bool>(
        &self,
        ws: &mut Workspace,
        state: &mut PlantState,
        inputs: &PlantInputs,
        rates: &PlantInputs,
        h: f64,
        mut observe: impl FnMut(f64, &PlantState, bool),
    ) -> Result<AdvanceStats, ModelError> {
        // (`0 < h <= MAX` is `h` finite and > 0, NaN excluded.)
        if !(h > 0.0 && h <= f64::MAX) {
            return Err(ModelError::InvalidParameter(format!("communication step must be finite and > 0, got {h}")));
        }
        if let Err(e) = &self.checked {
            return Err(e.clone());
        }
        if !state.is_finite() {
            return Err(ModelError::NonFinite { what: "plant state" });
        }
        if !inputs_finite(inputs) {
            return Err(ModelError::NonFinite { what: "plant inputs" });
        }
        let (model, cfg) = (self.model(), &self.cfg);
        let Workspace { aba, slots } = ws;
        if slots.key != Slots::key(cfg, h) {
            *slots = Slots::new(cfg, h);
        }
        let Slots { n, dt, k, ds, most, .. } = *slots;
        if most > cfg.max_substeps {
            return Err(too_many_substeps(cfg, h, k));
        }
        // The friction at the start state, if remembered.
        let start_friction = self.remembered_at(&state.dq);
        let held = HeldInputs::new(self, inputs);
        let stages = Stages::<RAMP> { held, inputs, rates };
        let mut st = AdvanceStats { slots: n, ..Default::default() };
        let mut s = *state;
        for j in 0..n {
            // Friction at this slot's start state if known (only at the step's start).
            let start = if j == 0 { start_friction } else { None };
            if k > 1 {
                // (The slot's start time only where the stages need it.)
                let t0 = if RAMP { j as f64 * dt } else { 0.0 };
                if let Some(next) = free_step(&stages, aba, &s, t0, dt, start, &mut st.stages) {
                    s = next;
                    st.steps += 1;
                    observe((j + 1) as f64 * dt, &s, false);
                    continue;
                }
                st.contact_slots += 1;
            }
            for i in 0..k {
                let mut first = if i == 0 { start } else { None };
                let t0 = if RAMP { (j * k + i) as f64 * ds } else { 0.0 };
                let mut stage = 0;
                let (q, dq) = rkn4_step(&s.q, &s.dq, ds, |at, q, dq| {
                    st.stages += 1;
                    let t = stage_time::<RAMP>(t0, ds, &mut stage);
                    stages.acceleration(t, at, aba, q, dq, true, first.take())
                })?;
                s = PlantState { q, dq };
                self.check_range(&s)?;
                st.steps += 1;
                observe((j * k + i + 1) as f64 * ds, &s, cfg.end_stops_on && beyond_any_stop(model, &s.q));
            }
        }
        *state = s;
        Ok(st)
    }
}

/// Every input finite.
#[inline(always)]
fn inputs_finite(u: &PlantInputs) -> bool {
    all_finite(u.tau.as_slice()) & all_finite(u.tau_ext.as_slice()) & all_finite(&u.cylinder_force)
}

/// RKN4's stage times as fractions of the step: stage 1 at the start, 2 and 3 at the middle,
/// 4 at the end.
const STAGE_AT: [f64; 4] = [0.0, 0.5, 0.5, 1.0];

/// The time (s since the start of the communication step) of the next stage of an RKN4 step
/// of `h` from `t0`, `stage` counting the stages; 0 (unused) unless `RAMP`.
#[inline(always)]
fn stage_time<const RAMP: bool>(t0: f64, h: f64, stage: &mut usize) -> f64 {
    if !RAMP {
        return 0.0;
    }
    let t = t0 + STAGE_AT[*stage & 3] * h;
    *stage += 1;
    t
}

/// The right-hand side at the stages of a step: the held inputs, or (`RAMP`) `inputs + rates t`.
struct Stages<'a, const RAMP: bool> {
    held: HeldInputs<'a>,
    inputs: &'a PlantInputs,
    rates: &'a PlantInputs,
}

impl<const RAMP: bool> Stages<'_, RAMP> {
    /// [`HeldInputs::acceleration`] with the inputs at time `t` (s since the step's start).
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn acceleration(
        &self,
        t: f64,
        at: Position,
        aba: &mut aba::Articulated,
        q: &Vec7,
        dq: &Vec7,
        stops: bool,
        friction: Option<&Vec7>,
    ) -> Result<Vec7, ModelError> {
        if !RAMP {
            return self.held.acceleration(at, aba, q, dq, stops, friction);
        }
        let (u, r) = (self.inputs, self.rates);
        let now = PlantInputs {
            tau: u.tau + r.tau * t,
            cylinder_force: core::array::from_fn(|k| u.cylinder_force[k] + r.cylinder_force[k] * t),
            tau_ext: u.tau_ext + r.tau_ext * t,
        };
        HeldInputs::new(self.held.plant, &now).acceleration(at, aba, q, dq, stops, friction)
    }
}

impl Plant {
    /// `s`, the end of a sub-step of a slot in which a stop acts, inside the physical range
    /// (module docs). Apart from the step's common path, which only needs [`in_range`].
    #[inline(never)]
    fn check_range(&self, s: &PlantState) -> Result<(), ModelError> {
        let (model, cfg) = (self.model(), &self.cfg);
        if !in_range(self, s) || cfg.end_stops_on && !within_overtravel(model, &s.q) {
            return Err(outside_range(model, cfg, s));
        }
        Ok(())
    }
}

/// Advance `state` by `h` seconds with inputs held ([`Plant::advance`], the plant and its
/// work space built for this call). On error `state` is left unchanged.
pub fn advance(
    model: &Model,
    cfg: &PlantConfig,
    state: &mut PlantState,
    inputs: &PlantInputs,
    h: f64,
) -> Result<AdvanceStats, ModelError> {
    Plant::new(model, cfg).advance(&mut Workspace::default(), state, inputs, h, |_, _, _| {})
}

/// One RKN4 step of `dt` from `s` (at `t0` s into the communication step) if no stage and
/// not the end has a joint beyond a stop and everything stays finite; `None` (at the first
/// stage beyond a stop, before its forward dynamics) otherwise.
#[inline]
fn free_step<const RAMP: bool>(
    stages: &Stages<RAMP>,
    aba: &mut aba::Articulated,
    s: &PlantState,
    t0: f64,
    dt: f64,
    start_friction: Option<&Vec7>,
    count: &mut usize,
) -> Option<PlantState> {
    let model = stages.held.plant.model();
    let mut first = start_friction;
    let mut stage = 0;
    let (q, dq) = rkn4_step(
        &s.q,
        &s.dq,
        dt,
        #[inline(always)]
        |at, q, dq| {
            let t = stage_time::<RAMP>(t0, dt, &mut stage);
            // (Stage 3 is at stage 2's position, already checked.)
            if at != Position::Again && beyond_any_stop(model, q) {
                return Err(());
            }
            *count += 1;
            stages.acceleration(t, at, aba, q, dq, false, first.take()).map_err(|_| ())
        },
    )
    .ok()?;
    let next = PlantState { q, dq };
    (in_range(stages.held.plant, &next) && !beyond_any_stop(model, &next.q)).then_some(next)
}

/// `s` finite with every joint rate within `dq_bound` (the physical range but for the stops'
/// overtravel), in one test that costs what the finiteness test of a state did.
#[inline(always)]
fn in_range(plant: &Plant, s: &PlantState) -> bool {
    all_finite_and_within(s.q.as_slice(), s.dq.as_slice(), plant.dq_scale)
}

/// Every joint angle `q` (rad) within [`STOP_OVERTRAVEL`] of its range.
#[inline(always)]
fn within_overtravel(model: &Model, q: &Vec7) -> bool {
    let (lo, hi) = (&model.limits.q_min, &model.limits.q_max);
    let mut ok = true;
    for i in 0..q.len() {
        ok &= (q[i] <= hi[i] + STOP_OVERTRAVEL) & (q[i] >= lo[i] - STOP_OVERTRAVEL);
    }
    ok
}

/// The error of a step of `h` (s) cut into slots of up to `k` sub-steps, more than
/// `max_substeps` allows.
#[cold]
#[inline(never)]
fn too_many_substeps(cfg: &PlantConfig, h: f64, k: usize) -> ModelError {
    let (h_max, h_contact, max) = (cfg.h_max, cfg.h_contact, cfg.max_substeps);
    // (As floats: n saturates for a huge h.)
    let n = (h / h_max - 1e-9).ceil().max(1.0);
    let most = n * k as f64;
    ModelError::InvalidParameter(format!(
        "communication step h = {h} s needs {n:e} RKN4 sub-steps of h_max = {h_max} s ({most:e} if an end stop acts \
         in every one, h_contact = {h_contact} s), more than the bound max_substeps = {max}: take shorter steps or \
         raise the parameter max_substeps"
    ))
}

/// What puts `s` outside the physical range (module docs): the first non-finite value, joint
/// rate beyond `dq_bound` or joint beyond its stop's overtravel.
#[cold]
#[inline(never)]
fn outside_range(model: &Model, cfg: &PlantConfig, s: &PlantState) -> ModelError {
    let (lo, hi) = (&model.limits.q_min, &model.limits.q_max);
    let what = (0..s.q.len())
        .find_map(|i| {
            let (j, q, dq) = (i + 1, s.q[i], s.dq[i]);
            if !q.is_finite() {
                Some(format!("joint {j} angle q = {q}"))
            } else if !(dq.abs() <= cfg.dq_bound) {
                Some(format!("joint {j} rate dq = {dq:e} rad/s beyond the bound dq_bound = {} rad/s", cfg.dq_bound))
            } else if cfg.end_stops_on && !(q <= hi[i] + STOP_OVERTRAVEL && q >= lo[i] - STOP_OVERTRAVEL) {
                Some(format!(
                    "joint {j} at q = {q:e} rad, more than {STOP_OVERTRAVEL} rad beyond its end stop range [{}, {}] rad",
                    lo[i], hi[i]
                ))
            } else {
                None
            }
        })
        .unwrap_or_else(|| "state".into());
    ModelError::Unphysical(what)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    /// The friction remembered at the start state gives the same step bit for bit as
    /// evaluating it (one slot, several slots, a slot redone because a stop acts); it is used
    /// where it belongs (a wrong value remembered would change the step), and only for the
    /// rates it was computed for.
    #[test]
    fn remembered_friction_gives_the_same_step() {
        let model = Model::paper();
        let cfg = PlantConfig::default();
        let mut plant = Plant::new(&model, &cfg);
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
            let step = |plant: &Plant, ws: &mut Workspace| {
                let mut s = s0;
                let st = plant.advance(ws, &mut s, &inputs, h, |_, _, _| {}).unwrap();
                (s, st)
            };
            let bits = |s: &PlantState| (s.q.map(f64::to_bits), s.dq.map(f64::to_bits));
            plant.remembered = None;
            let (want, st) = step(&plant, &mut Workspace::default());
            contact_seen |= st.contact_slots > 0;
            let mut ws = Workspace::default();
            assert_eq!(plant.remember_friction_torque(&dq), friction_torque(&model, &cfg, &dq));
            assert_eq!(bits(&step(&plant, &mut ws).0), bits(&want), "state {k}");
            // This plant's friction at other rates: not used.
            plant.remember_friction_torque(&(dq * 0.5));
            assert_eq!(bits(&step(&plant, &mut ws).0), bits(&want), "state {k}, other rates");
            plant.remember_friction_torque(&dq);
            plant.remembered.as_mut().unwrap().1 += Vec7::repeat(1.0);
            assert_ne!(step(&plant, &mut ws).0.dq, want.dq, "state {k}: the remembered friction is not used");
        }
        assert!(contact_seen, "no slot was redone for a stop");
    }

    /// Zero rates give the held step bit for bit (inside and across a stop contact, several
    /// slots); a rate changes the step, and the ramp of a constant rate over one step equals
    /// two half steps, the second starting from the ramp's value at the middle.
    #[test]
    fn ramped_inputs() {
        let model = Model::paper();
        let plant = Plant::new(&model, &PlantConfig::default());
        let lim = model.limits;
        let mut r = rand::rngs::SmallRng::seed_from_u64(0x4a3);
        for k in 0..20 {
            let mut q = Vec7::from_fn(|i, _| r.gen_range(lim.q_min[i] + 0.1..lim.q_max[i] - 0.1));
            if k % 2 == 0 {
                q[3] = lim.q_max[3] - 1e-4;
            }
            let s0 = PlantState { q, dq: Vec7::from_fn(|i, _| if i == 3 { 0.4 } else { 0.0 }) };
            let inputs = PlantInputs {
                tau: Vec7::from_fn(|i, _| r.gen_range(-0.3 * lim.tau_max[i]..0.3 * lim.tau_max[i])),
                cylinder_force: core::array::from_fn(|_| r.gen_range(-1e4..1e4)),
                tau_ext: Vec7::from_fn(|_, _| r.gen_range(-50.0..50.0)),
            };
            let step = |u: &PlantInputs, rates: Option<&PlantInputs>, h: f64, s: &PlantState| {
                let mut s = *s;
                let mut ws = Workspace::default();
                match rates {
                    None => plant.advance(&mut ws, &mut s, u, h, |_, _, _| {}).unwrap(),
                    Some(d) => plant.advance_ramped(&mut ws, &mut s, u, d, h, |_, _, _| {}).unwrap(),
                };
                s
            };
            let bits = |s: &PlantState| (s.q.map(f64::to_bits), s.dq.map(f64::to_bits));
            let h = 5e-3;
            assert_eq!(bits(&step(&inputs, Some(&PlantInputs::default()), h, &s0)), bits(&step(&inputs, None, h, &s0)));
            let rates = PlantInputs {
                tau: Vec7::from_fn(|i, _| 1e3 * (i as f64 - 3.0)),
                cylinder_force: [2e4; 5],
                tau_ext: Vec7::repeat(-40.0),
            };
            let whole = step(&inputs, Some(&rates), 1e-3, &s0);
            assert_ne!(bits(&whole), bits(&step(&inputs, None, 1e-3, &s0)), "state {k}");
            // One slot of 1 ms = two of 0.5 ms: the same RKN4 stages only if the slots are
            // the same, so compare with h_max = 0.5 ms on both sides.
            let fine = PlantConfig { h_max: 5e-4, ..PlantConfig::default() };
            let plant2 = Plant::new(&model, &fine);
            let run = |u: &PlantInputs, h: f64, s: &PlantState| {
                let mut s = *s;
                plant2.advance_ramped(&mut Workspace::default(), &mut s, u, &rates, h, |_, _, _| {}).unwrap();
                s
            };
            let mid = PlantInputs {
                tau: inputs.tau + rates.tau * 5e-4,
                cylinder_force: core::array::from_fn(|c| inputs.cylinder_force[c] + rates.cylinder_force[c] * 5e-4),
                tau_ext: inputs.tau_ext + rates.tau_ext * 5e-4,
            };
            let two = run(&mid, 5e-4, &run(&inputs, 5e-4, &s0));
            let one = run(&inputs, 1e-3, &s0);
            let d = (two.q - one.q).amax().max((two.dq - one.dq).amax());
            assert!(d < 1e-12, "state {k}: {d:e}");
        }
    }

    #[test]
    fn plant_keeps_the_config_error() {
        let m = Model::paper();
        let bad = PlantConfig { h_contact: f64::NAN, ..PlantConfig::default() };
        let plant = Plant::new(&m, &bad);
        let mut ws = Workspace::default();
        let mut s = PlantState::at_rest(crate::params::paper_waypoints()[0]);
        let s0 = s;
        let e = plant.advance(&mut ws, &mut s, &PlantInputs::default(), 1e-3, |_, _, _| {});
        assert_eq!(e.unwrap_err(), bad.validate().unwrap_err());
        assert_eq!(s, s0);
        // The step size is checked first.
        let e = plant.advance(&mut ws, &mut s, &PlantInputs::default(), -1.0, |_, _, _| {});
        assert!(matches!(e, Err(ModelError::InvalidParameter(m)) if m.contains("communication step")));
        let stiff = PlantConfig {
            stop_damping: Vec7::from_fn(|i, _| if i == 3 { -1.0 } else { 0.0 }),
            ..PlantConfig::default()
        };
        assert!(matches!(stiff.validate(), Err(ModelError::InvalidParameter(_))));
    }
}
