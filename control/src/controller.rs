//! The sampled controller: a plain struct with a pure output function and a state advance,
//! shaped for FMI co-simulation (outputs depend directly on the inputs at the same instant;
//! internal states advance over a communication step with the inputs held).
//!
//! Control laws (all in torque units, N m, before saturation):
//! - afsmc (Eq. 41): `T = D ddq_r + H dq_r + G + F_hat + F_fuzzy + F_RL`, `F_RL = D rl(s)` with
//!   rl the fast reaching law of Eq. 40 in acceleration units (rad/s^2);
//! - afsmc_nofuzzy: the same without F_fuzzy;
//! - smc_exp: `T = D ddq_r + H dq_r + G + F_hat + D rl_exp(s)`, `rl_exp = -k_sw sat(s/phi) - k s`;
//! - tsmc_leso: see [`crate::tsmc_leso`].
//!
//! with D = D(q), H = H(q, dq), G = G(q) of the controller's own (nominal) model, then
//! `tau = clamp(T, -tau_max, tau_max)` (Eq. 41 with the torque limits of Sec. 5.3). The observer
//! and the LESO see the saturated torque.

use crate::cholesky;
use crate::fuzzy::{self, FuzzyBasis, FuzzyWeights, NSETS};
use crate::method::Method;
use crate::observer::{self, ObserverState};
use crate::params::ControllerParams;
use crate::reaching_law::{exponential_saturated, FastReaching};
use crate::sliding::{sliding_state, SlidingState};
use crate::tsmc_leso::{self, LesoState};
use hydroarm_model::dynamics::{coriolis_product, crba, placement::Placements, rnea};
use hydroarm_model::simd::all_finite;
use hydroarm_model::trajectory::{ReferenceTable, Trajectory};
use hydroarm_model::{cylinders, Mat7, Model, ModelError, Vec7, N};
use std::sync::Arc;

/// Length of [`Controller::state_vector`]: z (7), u_eq (7), fuzzy weights (7 x 6), LESO x1, x2,
/// x3 (3 x 7).
pub const STATE_LEN: usize = 2 * N + N * NSETS + 3 * N;

pub use crate::outputs::ControlOutputs;

/// The controller's work space: everything it computes at one instant for given inputs
/// ([`Controller::evaluate_into`]), the outputs and the intermediate values the state advance
/// needs, and the inputs (t, q, dq) they are of. [`Sampled`] keeps one with its controller, so
/// that the step from an instant takes the evaluation of the outputs read there.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Evaluation {
    out: ControlOutputs,
    sl: SlidingState,
    /// Nominal acceleration D^-1 (tau - H dq - G) with the saturated tau (rad/s^2).
    a_nom: Vec7,
    /// Fuzzy memberships of dq (afsmc only, else zero): the output and the adaptation share them.
    xi: FuzzyWeights,
    /// The link placements of q, D(q)'s Cholesky factor (lower triangle; D above it) and the
    /// Newton-Euler pass's link forces: written over at every evaluation.
    pl: Placements,
    d: Mat7,
    wrenches: coriolis_product::LinkWrenches,
    /// The inputs (t, q, dq) the values above are of; `None` unless they are of a successful
    /// evaluation.
    of: Option<(f64, Vec7, Vec7)>,
}

impl Evaluation {
    /// Of a successful evaluation at these inputs, bit for bit.
    #[inline(always)]
    fn is_at(&self, t: f64, q: &Vec7, dq: &Vec7) -> bool {
        let bits = |v: &Vec7| v.map(f64::to_bits);
        match &self.of {
            Some((t0, q0, dq0)) => t0.to_bits() == t.to_bits() && bits(q0) == bits(q) && bits(dq0) == bits(dq),
            None => false,
        }
    }
}

impl Evaluation {
    /// The outputs of the last successful evaluation (the defaults before the first).
    #[inline(always)]
    pub fn outputs(&self) -> &ControlOutputs {
        &self.out
    }
}

/// The controller of Sec. 5 and its comparison methods.
#[derive(Debug, Clone)]
pub struct Controller {
    model: Model,
    params: ControllerParams,
    /// Constant after construction; shared (not copied) by clones, so an FMU's per-step
    /// rollback copy of the controller allocates nothing.
    trajectory: Arc<Trajectory>,
    /// The trajectory's reference with its derivative coefficients precomputed (shared too).
    reference: Arc<ReferenceTable>,
    /// The fuzzy basis of each joint (Eqs. 38-39).
    fuzzy: [FuzzyBasis; N],
    /// The fast reaching law of each joint (Eq. 40) with its layer chord precomputed.
    reaching: [FastReaching; N],
    /// Moment arms of the model's cylinders (for the force outputs).
    arms: cylinders::CylinderArms,
    obs: ObserverState,
    /// Step size h (s) and observer filter gain `1 - exp(-h/gamma)` of the last step (h = NaN
    /// before the first): a function of the constant gains and h only, kept across steps.
    /// With it the effective boundary layer of the observer over h (`observer::effective_layer`).
    obs_gain: (f64, Vec7, Vec7),
    eta: FuzzyWeights,
    leso: LesoState,
}

/// `(D a, D b)` in one pass over D, each summed as nalgebra's `D * v` (column by column): the
/// same numbers bit for bit.
#[inline(always)]
fn mul_two(d: &Mat7, a: &Vec7, b: &Vec7) -> (Vec7, Vec7) {
    let (mut da, mut db) = ([0.0; N], [0.0; N]);
    for i in 0..N {
        da[i] = d[(i, 0)] * a[0];
        db[i] = d[(i, 0)] * b[0];
    }
    for j in 1..N {
        for i in 0..N {
            da[i] += d[(i, j)] * a[j];
            db[i] += d[(i, j)] * b[j];
        }
    }
    (Vec7::from(da), Vec7::from(db))
}

/// t, q and dq all finite, as one test: `x - x` is 0 for a finite x and NaN otherwise, so the
/// sum of them over the 15 inputs (in any order) is 0 exactly when every input is finite.
#[inline(always)]
#[allow(clippy::eq_op)]
fn inputs_finite(t: f64, q: &Vec7, dq: &Vec7) -> bool {
    let z: [f64; N] = core::array::from_fn(|i| (q[i] - q[i]) + (dq[i] - dq[i]));
    ((z[0] + z[1]) + (z[2] + z[3])) + ((z[4] + z[5]) + (z[6] + (t - t))) == 0.0
}

fn check_finite(v: &Vec7, what: &'static str) -> Result<(), ModelError> {
    if all_finite(v.as_slice()) {
        Ok(())
    } else {
        Err(ModelError::NonFinite { what })
    }
}

impl Controller {
    /// Controller with its own nominal `model`, validated `params` and the reference
    /// `trajectory`; internal state as after [`Controller::reset`].
    pub fn new(model: Model, params: ControllerParams, trajectory: Trajectory) -> Result<Self, ModelError> {
        params.validate()?;
        if trajectory.segments.is_empty() {
            return Err(ModelError::InvalidParameter("trajectory has no segment".into()));
        }
        let fuzzy = params.fuzzy_sets().map(FuzzyBasis::new);
        let reaching = core::array::from_fn(|i| FastReaching::new(params.fast_reaching_gains(i)));
        let arms = cylinders::CylinderArms::new(&model);
        let mut c = Controller {
            model,
            params,
            reference: Arc::new(ReferenceTable::new(&trajectory)),
            trajectory: Arc::new(trajectory),
            fuzzy,
            reaching,
            arms,
            obs: ObserverState::default(),
            obs_gain: (f64::NAN, Vec7::zeros(), Vec7::zeros()),
            eta: [[0.0; NSETS]; N],
            leso: LesoState::default(),
        };
        c.reset();
        Ok(c)
    }

    /// The paper's arm, trajectory and default gains for `method`.
    pub fn paper(method: Method) -> Result<Self, ModelError> {
        Self::new(Model::paper(), ControllerParams::paper(method)?, Trajectory::paper())
    }

    /// Initial state: z = 0 (so sigma(0) = s(0), zero when starting on the reference),
    /// u_eq = 0, fuzzy weights 0, LESO at the reference start (x1 = q_d(0), x2 = dq_d(0), x3 = 0).
    pub fn reset(&mut self) {
        self.obs = ObserverState::default();
        self.eta = [[0.0; NSETS]; N];
        let s0 = self.trajectory.sample(0.0);
        self.leso = LesoState { x1: s0.q, x2: s0.dq, x3: Vec7::zeros() };
    }

    pub fn params(&self) -> &ControllerParams {
        &self.params
    }
    pub fn model(&self) -> &Model {
        &self.model
    }
    pub fn trajectory(&self) -> &Trajectory {
        &self.trajectory
    }
    pub fn method(&self) -> Method {
        self.params.method
    }

    /// The outputs and intermediate values at time `t` (s) for the inputs `q` (rad), `dq`
    /// (rad/s), written into `ev`; see [`Controller::outputs`] for the errors. On error the
    /// outputs in `ev` are unchanged and `ev` is of no evaluation.
    pub fn evaluate_into(&self, t: f64, q: &Vec7, dq: &Vec7, ev: &mut Evaluation) -> Result<(), ModelError> {
        ev.of = None;
        if !inputs_finite(t, q, dq) {
            if !t.is_finite() {
                return Err(ModelError::NonFinite { what: "controller time t" });
            }
            check_finite(q, "controller input q")?;
            check_finite(dq, "controller input dq")?;
        }
        let p = &self.params;
        let r = self.reference.reference(t); // Trajectory::sample (q, dq, ddq) bit for bit
        ev.sl = sliding_state(&p.c, q, dq, &r.q, &r.dq, &r.ddq);
        let sl = &ev.sl;
        // D, and the products with H and G, from one set of link placements. H = H(q, dq) is
        // the Christoffel-consistent Coriolis matrix, never formed: `D ddq_r + H dq_r + G` and
        // `H dq + G` come from one recursive pass (coriolis_product::with_bias), `H dq + G`
        // alone from the RNEA.
        let pl = &mut ev.pl;
        pl.update(&self.model, q);
        let pl = &ev.pl;
        let d = &mut ev.d;
        crba::crba_into(&self.model, pl, d);
        let sliding_law = p.method != Method::TsmcLeso;
        let (law, h_dq_g) = if sliding_law {
            coriolis_product::with_bias_in(&mut ev.wrenches, &self.model, pl, dq, &sl.dq_r, &sl.ddq_r)
        } else {
            (Vec7::zeros(), rnea::rnea(&self.model, pl, dq, &Vec7::zeros(), 1.0))
        };

        let f_obs;
        let mut f_fuzzy = Vec7::zeros();
        let mut f_rl = Vec7::zeros();
        let mut s_out = sl.s;
        let xi = &mut ev.xi;
        let tau_unsat = match p.method {
            Method::Afsmc | Method::AfsmcNoFuzzy | Method::SmcExp => {
                if p.method == Method::Afsmc {
                    *xi = fuzzy::bases_with(&self.fuzzy, dq);
                    f_fuzzy = fuzzy::output_from(&self.eta, xi); // Eq. 37
                } else {
                    *xi = [[0.0; NSETS]; N];
                }
                for i in 0..N {
                    f_rl[i] = if p.method == Method::SmcExp {
                        exponential_saturated(p.exp_k_sw[i], p.exp_k[i], p.exp_phi[i], sl.s[i])
                    } else {
                        self.reaching[i].eval(sl.s[i]) // Eq. 40
                    };
                }
                // The reaching law prescribes ds/dt (Eq. 40, rad/s^2): its torque is D times it,
                // so that ds/dt = rl(s) holds joint by joint despite the coupling of D. With
                // F_hat = D u_eq (Eq. 36, observer::estimate) in the same pass over D.
                (f_obs, f_rl) = mul_two(d, &self.obs.u_eq, &f_rl);
                law + f_obs + f_fuzzy + f_rl // Eq. 41: law = D ddq_r + H dq_r + G
            }
            Method::TsmcLeso => {
                let mut ddq_c = Vec7::zeros();
                for i in 0..N {
                    let tg = p.tsmc_gains(i);
                    s_out[i] = tsmc_leso::surface(&tg, sl.e[i], sl.de[i]);
                    ddq_c[i] = tsmc_leso::commanded_acceleration(&tg, r.ddq[i], sl.e[i], sl.de[i]);
                }
                *xi = [[0.0; NSETS]; N];
                f_obs = -(*d * self.leso.x3);
                *d * ddq_c + h_dq_g + f_obs
            }
        };
        if !all_finite(tau_unsat.as_slice()) {
            return Err(ModelError::NonFinite { what: "controller torque" });
        }
        // `f64::clamp` without its per-call assert `min <= max` (tau_max is validated finite
        // and >= 0): the same comparisons in the same order.
        let tau = Vec7::from_fn(|i, _| {
            let (x, lo, hi) = (tau_unsat[i], -p.tau_max[i], p.tau_max[i]);
            if x < lo {
                lo
            } else if x > hi {
                hi
            } else {
                x
            }
        });
        // D is not needed after this: its Cholesky factor is written over it.
        let mut a_nom = tau - h_dq_g;
        if cholesky::solve_in_place(d, &mut a_nom).is_none() {
            return Err(ModelError::NotPositiveDefinite);
        }
        // The arms from the sin and cos of q that the placements computed (as forces_from_torques).
        let (sin_q, cos_q) = pl.sin_cos_q();
        let cylinder_force = self.arms.forces_from_sin_cos(sin_q, cos_q, &tau)?;
        let o = &mut ev.out;
        o.set_tau(&tau);
        o.set_cylinder_force(&cylinder_force);
        o.set_tau_unsat(&tau_unsat);
        o.set_q_d(&r.q);
        o.set_dq_d(&r.dq);
        o.set_ddq_d(&r.ddq);
        o.set_e(&sl.e);
        o.set_s(&s_out);
        o.set_f_obs(&f_obs);
        o.set_f_fuzzy(&f_fuzzy);
        o.set_f_rl(&f_rl);
        ev.a_nom = a_nom;
        ev.of = Some((t, *q, *dq));
        Ok(())
    }

    /// Outputs at time `t` (s) for the measured joint positions `q` (rad) and velocities `dq`
    /// (rad/s): a pure function of the internal state and these inputs. Error on non-finite
    /// input, non-positive-definite D, or a cylinder at dead centre.
    pub fn outputs(&self, t: f64, q: &Vec7, dq: &Vec7) -> Result<ControlOutputs, ModelError> {
        let mut ev = Evaluation::default();
        self.evaluate_into(t, q, dq, &mut ev)?;
        Ok(ev.out)
    }

    /// Advance the internal states (observer z and u_eq, fuzzy weights, LESO) from `t` to
    /// `t + h` with the inputs `q`, `dq` held, using the saturated torque that
    /// [`Controller::outputs`] returns at `t` for these inputs. On error the state is unchanged.
    pub fn advance(&mut self, t: f64, h: f64, q: &Vec7, dq: &Vec7) -> Result<(), ModelError> {
        if !(h.is_finite() && h > 0.0) {
            return Err(ModelError::InvalidParameter(format!("step h must be finite and > 0, got {h}")));
        }
        let mut ev = Evaluation::default();
        self.evaluate_into(t, q, dq, &mut ev)?;
        self.step(&ev, h, q, dq)
    }

    /// The advance from `ev`, the evaluation at the current state and (t, q, dq).
    fn step(&mut self, ev: &Evaluation, h: f64, q: &Vec7, dq: &Vec7) -> Result<(), ModelError> {
        if !(h.is_finite() && h > 0.0) {
            return Err(ModelError::InvalidParameter(format!("step h must be finite and > 0, got {h}")));
        }
        let p = &self.params;
        match p.method {
            Method::Afsmc | Method::AfsmcNoFuzzy | Method::SmcExp => {
                if self.obs_gain.0 != h {
                    self.obs_gain =
                        (h, observer::filter_gain(&p.gamma, h), observer::effective_layer(&p.eps, &p.eps_layer, h));
                }
                observer::step_with_layer(
                    &mut self.obs,
                    &p.eps,
                    &self.obs_gain.2,
                    &self.obs_gain.1,
                    &ev.sl.s,
                    &ev.a_nom,
                    &ev.sl.ddq_r,
                    h,
                );
                if p.method == Method::Afsmc {
                    // The memberships of dq of the evaluation: advance's dq is evaluate's.
                    // The rate of Eq. 37 entry by entry (fuzzy::weight_rate_from), only for
                    // the joints that adapt: no 42-entry rate array.
                    for i in 0..N {
                        // Anti-windup: no adaptation while the joint's torque is saturated
                        // (the fuzzy term cannot act there, it would only wind up).
                        if ev.out.as_slice()[crate::outputs::range::TAU_UNSAT][i].abs() > p.tau_max[i] {
                            continue;
                        }
                        for l in 0..NSETS {
                            self.eta[i][l] += h * fuzzy::weight_rate_of(ev.xi[i][l], p.fuzzy_rho[i], ev.sl.s[i]);
                        }
                    }
                }
            }
            Method::TsmcLeso => {
                tsmc_leso::leso_step(&mut self.leso, &p.leso_omega, q, dq, &ev.a_nom, h, p.leso_substeps);
            }
        }
        Ok(())
    }

    /// Flat copy of the internal state, layout: `z[7]`, `u_eq[7]`, `eta[7][6]` (joint-major),
    /// LESO `x1[7]`, `x2[7]`, `x3[7]`; length [`STATE_LEN`].
    pub fn state_vector(&self) -> Vec<f64> {
        let mut v = Vec::with_capacity(STATE_LEN);
        v.extend(self.obs.z.iter());
        v.extend(self.obs.u_eq.iter());
        for row in &self.eta {
            v.extend(row.iter());
        }
        v.extend(self.leso.x1.iter());
        v.extend(self.leso.x2.iter());
        v.extend(self.leso.x3.iter());
        v
    }

    /// Restore a state from [`Controller::state_vector`]; error (state unchanged) on a wrong
    /// length or a non-finite entry.
    pub fn set_state_vector(&mut self, v: &[f64]) -> Result<(), ModelError> {
        if v.len() != STATE_LEN {
            return Err(ModelError::InvalidParameter(format!(
                "controller state has {STATE_LEN} entries, got {}",
                v.len()
            )));
        }
        if v.iter().any(|x| !x.is_finite()) {
            return Err(ModelError::NonFinite { what: "controller state vector" });
        }
        let take = |k: usize| Vec7::from_fn(|i, _| v[k * N + i]);
        self.obs.z = take(0);
        self.obs.u_eq = take(1);
        for i in 0..N {
            for l in 0..NSETS {
                self.eta[i][l] = v[2 * N + i * NSETS + l];
            }
        }
        let base = 2 * N + N * NSETS;
        let take2 = |k: usize| Vec7::from_fn(|i, _| v[base + k * N + i]);
        self.leso.x1 = take2(0);
        self.leso.x2 = take2(1);
        self.leso.x3 = take2(2);
        Ok(())
    }
}

/// A controller sampled by a host: at each instant the host reads the outputs at (t, q, dq),
/// then advances over the step with those inputs held. The evaluation of the outputs is kept
/// with the controller, and the step from the same instant and inputs takes it instead of
/// evaluating again (the same numbers): it is taken only while no state change came between,
/// because the evaluation and the state it is of are kept together.
#[derive(Debug, Clone)]
pub struct Sampled {
    ctrl: Controller,
    ev: Evaluation,
    /// `ev` is of `ctrl`'s current internal state (set by a successful evaluation, cleared by
    /// every change of the state).
    current: bool,
}

impl Sampled {
    pub fn new(ctrl: Controller) -> Self {
        Sampled { ctrl, ev: Evaluation::default(), current: false }
    }

    pub fn controller(&self) -> &Controller {
        &self.ctrl
    }

    /// The outputs at time `t` (s) for the inputs `q` (rad), `dq` (rad/s), kept for the step
    /// (see [`Controller::outputs`] for the errors; on error the outputs are unchanged).
    pub fn evaluate(&mut self, t: f64, q: &Vec7, dq: &Vec7) -> Result<&ControlOutputs, ModelError> {
        self.current = false;
        self.ctrl.evaluate_into(t, q, dq, &mut self.ev)?;
        self.current = true;
        Ok(&self.ev.out)
    }

    /// The outputs of the last evaluation (or those written through [`Sampled::outputs_mut`]).
    #[inline(always)]
    pub fn outputs(&self) -> &ControlOutputs {
        &self.ev.out
    }

    /// The outputs to write, e.g. those of a restored FMU state: reported until the next
    /// evaluation, never stepped from.
    pub fn outputs_mut(&mut self) -> &mut ControlOutputs {
        self.current = false;
        &mut self.ev.out
    }

    /// [`Controller::advance`] from `t` over `h` with `q`, `dq` held, taking the kept evaluation
    /// if it is of the current state at these inputs. On error the state is unchanged.
    pub fn advance(&mut self, t: f64, h: f64, q: &Vec7, dq: &Vec7) -> Result<(), ModelError> {
        if self.current && self.ev.is_at(t, q, dq) {
            self.ctrl.step(&self.ev, h, q, dq)?;
        } else {
            self.ctrl.advance(t, h, q, dq)?;
        }
        self.current = false;
        Ok(())
    }

    /// [`Controller::state_vector`].
    pub fn state_vector(&self) -> Vec<f64> {
        self.ctrl.state_vector()
    }

    /// [`Controller::set_state_vector`]; the kept evaluation is then of no state.
    pub fn set_state_vector(&mut self, v: &[f64]) -> Result<(), ModelError> {
        self.current = false;
        self.ctrl.set_state_vector(v)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// inputs_finite is "t, every q_i and every dq_i is_finite" for each special value at each
    /// of the 15 positions, among finite values of every kind.
    #[test]
    fn inputs_finite_is_is_finite_at_every_position() {
        let finite = [0.0, -0.0, 1.5, -2.0e300, f64::MAX, f64::MIN, f64::MIN_POSITIVE, 5e-324];
        let special = [f64::NAN, -f64::NAN, f64::INFINITY, f64::NEG_INFINITY];
        for (k, &base) in finite.iter().enumerate() {
            let q = Vec7::from_fn(|i, _| finite[(i + k) % finite.len()]);
            let dq = Vec7::from_fn(|i, _| finite[(i + 3 * k + 1) % finite.len()]);
            assert!(inputs_finite(base, &q, &dq));
            for &x in &special {
                assert!(!inputs_finite(x, &q, &dq));
                for i in 0..N {
                    let (mut qx, mut dqx) = (q, dq);
                    qx[i] = x;
                    dqx[i] = x;
                    assert!(!inputs_finite(base, &qx, &dq), "q[{i}] = {x}");
                    assert!(!inputs_finite(base, &q, &dqx), "dq[{i}] = {x}");
                }
            }
        }
    }
}
