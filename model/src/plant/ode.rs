//! The plant's equation of motion: every torque acting at a state, the joint acceleration,
//! the outputs and the energy (module docs of [`super`] for the equation and the end stops).

use super::{Plant, PlantConfig, PlantInputs, PlantState};
use crate::dynamics::{self, aba};
use crate::integrator::Position;
use crate::simd::all_finite;
use crate::{cylinders, friction, kinematics, Model, ModelError, Vec7, N};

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

/// Friction torque Ff(dq) (N m) as the plant applies it (zero if friction is off); with a
/// [`Plant`] kept, [`Plant::friction_torque`].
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
        Err(ModelError::NonFinite { what: "plant acceleration" })
    }
}

/// Which joints are beyond an end stop (outside the Table 2 range), for the FMU's warning.
#[inline]
pub fn joints_beyond_stops(model: &Model, q: &Vec7) -> [bool; N] {
    // `|`, not `||`: both comparisons of every joint, branch-free (packed compares).
    core::array::from_fn(|i| (q[i] > model.limits.q_max[i]) | (q[i] < model.limits.q_min[i]))
}

/// What the plant reports at one instant (the FMU's outputs besides q and dq).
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
    /// The tool frame {7} in the base frame.
    pub tool: kinematics::ToolPose,
    /// Total mechanical energy (J), [`energy`].
    pub energy: f64,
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
        tool: kinematics::ToolPose::at(model, &state.q),
        energy: energy(model, cfg, state),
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

/// The right-hand side of the ODE at the stages of one communication step, the inputs held:
/// tau + tau_ext is summed once, and the cylinder torques are known to be zero when every
/// force is (`cylinders::torques_from_forces` skips a zero force: the same +0.0 entries).
pub(super) struct HeldInputs<'a> {
    pub(super) plant: &'a Plant,
    inputs: &'a PlantInputs,
    applied: Vec7,
    cylinders: bool,
    /// `applied + 0` (the zero cylinder torques added, as in [`acceleration`]), used where
    /// `cylinders` is false.
    applied_no_cylinders: Vec7,
}

impl<'a> HeldInputs<'a> {
    #[inline(always)]
    pub(super) fn new(plant: &'a Plant, inputs: &'a PlantInputs) -> Self {
        let applied = inputs.tau + inputs.tau_ext;
        HeldInputs {
            plant,
            inputs,
            applied,
            cylinders: inputs.cylinder_force.iter().any(|&f| f != 0.0),
            applied_no_cylinders: applied + Vec7::zeros(),
        }
    }

    /// [`acceleration`] at (q, dq), bit for bit: the same net torque `applied + cylinder -
    /// friction + stop` summed in the same order. `stops` false where no joint is beyond a
    /// stop (then `stop_torque` is exactly zero, and zero is added); `friction` is the
    /// plant's friction at `dq` where the caller has it. `at` is the integrator's
    /// [`Position`]: the q-only half of the forward dynamics is computed into `aba`, except
    /// again at the position before, where it is taken from `aba` (bit for bit the same).
    #[inline(always)]
    pub(super) fn acceleration(
        &self,
        at: Position,
        aba: &mut aba::Articulated,
        q: &Vec7,
        dq: &Vec7,
        stops: bool,
        friction: Option<&Vec7>,
    ) -> Result<Vec7, ModelError> {
        let (arm, cfg) = (&self.plant.arm, &self.plant.cfg);
        let model = arm.model();
        // applied + cylinder, in this order.
        let applied = if self.cylinders {
            self.applied + cylinders::torques_from_forces(model, q, &self.inputs.cylinder_force)
        } else {
            self.applied_no_cylinders
        };
        let stop = if stops { stop_torque(model, cfg, q, dq) } else { Vec7::zeros() };
        let friction = match friction {
            Some(f) => *f,
            None if cfg.friction_on => arm.friction_torque(dq),
            None => Vec7::zeros(),
        };
        let total = applied - friction + stop;
        if at != Position::Again {
            aba.compute(arm, q)?;
        }
        finite_acceleration(aba.acceleration(arm, dq, &total))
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

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    /// The stage evaluation of a step (inputs summed once, zero cylinder forces skipped, no
    /// stop torque where no joint is beyond a stop, the q-only half of the forward dynamics
    /// kept and used again at the same q) equals `acceleration` bit for bit: inside and beyond
    /// the stops, with zero (also -0.0) and nonzero cylinder forces, for the paper's arm and
    /// one with payload and mass scale.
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
                let plant = Plant::new(&model, &cfg);
                let held = HeldInputs::new(&plant, &inputs);
                // Half of the states a little beyond the range (stops acting).
                let over = if k % 2 == 0 { 0.0 } else { 0.05 };
                let q = Vec7::from_fn(|i, _| r.gen_range(lim.q_min[i] - over..lim.q_max[i] + over));
                let dq = Vec7::from_fn(|i, _| r.gen_range(-lim.dq_max[i]..lim.dq_max[i]));
                let want = acceleration(&model, &cfg, &PlantState { q, dq }, &inputs).unwrap();
                let mut kept = aba::Articulated::default();
                let f = friction_torque(&model, &cfg, &dq);
                let free = !beyond_any_stop(&model, &q);
                for at in [Position::Once, Position::Shared] {
                    let got = held.acceleration(at, &mut kept, &q, &dq, true, None).unwrap();
                    assert_eq!(got.map(f64::to_bits), want.map(f64::to_bits), "state {k}, {at:?}");
                    let got = held.acceleration(at, &mut kept, &q, &dq, true, Some(&f)).unwrap();
                    assert_eq!(got.map(f64::to_bits), want.map(f64::to_bits), "state {k}, {at:?}, friction given");
                    if free {
                        let got = held.acceleration(at, &mut kept, &q, &dq, false, None).unwrap();
                        assert_eq!(got.map(f64::to_bits), want.map(f64::to_bits), "state {k}, {at:?}, no stop");
                    }
                }
                // Again at the kept q, with other rates: as evaluated afresh.
                let dq2 = Vec7::from_fn(|i, _| r.gen_range(-lim.dq_max[i]..lim.dq_max[i]));
                let want2 = acceleration(&model, &cfg, &PlantState { q, dq: dq2 }, &inputs).unwrap();
                let got = held.acceleration(Position::Again, &mut kept, &q, &dq2, true, None).unwrap();
                assert_eq!(got.map(f64::to_bits), want2.map(f64::to_bits), "state {k}, again");
            }
        }
    }
}
