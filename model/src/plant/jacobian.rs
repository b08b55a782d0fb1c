//! The exact Jacobian of the plant's acceleration `ddq = f(q, dq, tau, F, tau_ext)`, the
//! right-hand side the RKN4 steps evaluate ([`super::acceleration`]), for hosts that ask for
//! partial derivatives (the plant FMU's fmi2GetDirectionalDerivative). Not on any per-step
//! path.
//!
//! With `D ddq = u(q, dq) := tau + tau_ext + F dL/dq(q) - Ff(dq) + tau_stop(q, dq) - H dq - G`:
//!
//! - `d ddq / d tau = d ddq / d tau_ext = D(q)^-1`, from the library's D (CRBA) and its
//!   Cholesky factor;
//! - `d ddq / d F_k = D^-1 e_j dL_k/dq_j` (cylinder k on joint j);
//! - `d ddq / d q` and `d ddq / d dq` by forward-mode dual numbers (`num-dual`'s `DualSVec64<14>`,
//!   one pass seeded with the 14 states) through the reference articulated-body algorithm
//!   ([`crate::dynamics::reference::aba`], generic over nalgebra's `RealField`) and through the
//!   torques written here over the same generic scalar: the friction of Eq. 47, the cylinder
//!   moment arms and the end-stop spring-dampers. Each of these equals its f64 counterpart in
//!   the library (tested to a few ulps), so the derivative is that of the function the
//!   integrator evaluates.
//!
//! The end-stop torque is piecewise smooth (zero inside the range, `min(0, -k (q - q_max) - c
//! dq)` beyond it, mirrored below); its derivative is that of the piece the state is on.
use super::{PlantConfig, PlantInputs, PlantState};
use crate::dynamics::{self, placement::twist_sin_cos, reference};
use crate::params::{DhRow, FrictionParams};
use crate::{cylinders::CylinderPins, Mat7, Model, ModelError, Vec7, N};
use nalgebra::{convert, RealField, SMatrix, SVector, Vector3};
use num_dual::{try_jacobian, Dual64};

/// Number of cylinder forces (joints 2..6).
const NCYL: usize = 5;

/// The partial derivatives of ddq (rad/s^2) at one state and inputs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AccelerationJacobian {
    /// ddq itself (rad/s^2), as [`super::acceleration`] gives it.
    pub ddq: Vec7,
    /// d ddq / d q (1/s^2).
    pub d_q: Mat7,
    /// d ddq / d dq (1/s).
    pub d_dq: Mat7,
    /// d ddq / d tau = D(q)^-1 (1/(kg m^2)); also d ddq / d tau_ext.
    pub d_tau: Mat7,
    /// d ddq / d F (rad/s^2 per N), column k = cylinder of joint k + 2.
    pub d_cylinder_force: SMatrix<f64, N, NCYL>,
}

/// A direction in the space of (state, inputs): the seed of [`AccelerationJacobian::apply`].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Direction {
    /// rad, rad/s.
    pub q: Vec7,
    pub dq: Vec7,
    /// N m, N, N m.
    pub tau: Vec7,
    pub cylinder_force: [f64; NCYL],
    pub tau_ext: Vec7,
}

impl AccelerationJacobian {
    /// `J v`: the change of ddq (rad/s^2) along the direction `v`.
    pub fn apply(&self, v: &Direction) -> Vec7 {
        self.d_q * v.q
            + self.d_dq * v.dq
            + self.d_tau * (v.tau + v.tau_ext)
            + self.d_cylinder_force * SVector::from(v.cylinder_force)
    }
}

/// The Jacobian of ddq at `state` with `inputs` (module docs). Errors as [`super::acceleration`]
/// (an inertia that is not positive definite, a non-finite result).
pub fn jacobian(
    model: &Model,
    cfg: &PlantConfig,
    state: &PlantState,
    inputs: &PlantInputs,
) -> Result<AccelerationJacobian, ModelError> {
    let ddq = super::acceleration(model, cfg, state, inputs)?;
    let d_inv = dynamics::mass_matrix(model, &state.q).cholesky().ok_or(ModelError::NotPositiveDefinite)?.inverse();
    let x = SVector::<f64, 14>::from_fn(|i, _| if i < N { state.q[i] } else { state.dq[i - N] });
    let (_, j) = try_jacobian(
        |x: SVector<_, 14>| {
            let q = x.fixed_rows::<N>(0).into_owned();
            let dq = x.fixed_rows::<N>(N).into_owned();
            let torque = net_torque(model, cfg, &q, &dq, inputs);
            reference::aba::forward_dynamics(model, &q, &dq, &torque)
        },
        x,
    )?;
    let d_cylinder_force = SMatrix::<f64, N, NCYL>::from_fn(|r, k| {
        let pins = &model.cylinders[k];
        match pins.joint.checked_sub(1).filter(|&j| j < N) {
            Some(jt) => d_inv[(r, jt)] * moment_arm(&model.dh[jt], pins, state.q[jt]),
            None => 0.0,
        }
    });
    let (d_q, d_dq) = (j.fixed_columns::<N>(0).into_owned(), j.fixed_columns::<N>(N).into_owned());
    let all = d_q.iter().chain(d_dq.iter()).chain(d_inv.iter()).chain(d_cylinder_force.iter());
    if !all.into_iter().all(|x| x.is_finite()) {
        return Err(ModelError::NonFinite { what: "plant acceleration Jacobian" });
    }
    Ok(AccelerationJacobian { ddq, d_q, d_dq, d_tau: d_inv, d_cylinder_force })
}

/// `J v` without forming J (rad/s^2): `D^-1 (v.tau + v.tau_ext + v.F dL/dq)` by a Cholesky
/// solve, plus, where `v` moves the state, one pass of a single dual number (`Dual64`, seeded
/// `q + eps v.q`, `dq + eps v.dq`) through the generic right-hand side. What a host asking
/// for one seed at a time needs; equal to [`AccelerationJacobian::apply`] of [`jacobian`] up
/// to rounding.
pub fn directional(
    model: &Model,
    cfg: &PlantConfig,
    state: &PlantState,
    inputs: &PlantInputs,
    v: &Direction,
) -> Result<Vec7, ModelError> {
    let mut torque = v.tau + v.tau_ext;
    for (k, pins) in model.cylinders.iter().enumerate() {
        if let Some(j) = pins.joint.checked_sub(1).filter(|&j| j < N) {
            torque[j] += v.cylinder_force[k] * moment_arm(&model.dh[j], pins, state.q[j]);
        }
    }
    let chol = dynamics::mass_matrix(model, &state.q).cholesky().ok_or(ModelError::NotPositiveDefinite)?;
    let mut out = chol.solve(&torque);
    if v.q.iter().chain(v.dq.iter()).any(|&x| x != 0.0) {
        let q = SVector::<Dual64, N>::from_fn(|i, _| Dual64::new(state.q[i], v.q[i]));
        let dq = SVector::<Dual64, N>::from_fn(|i, _| Dual64::new(state.dq[i], v.dq[i]));
        let t = net_torque(model, cfg, &q, &dq, inputs);
        out += reference::aba::forward_dynamics(model, &q, &dq, &t)?.map(|a| a.eps);
    }
    if !out.iter().all(|x| x.is_finite()) {
        return Err(ModelError::NonFinite { what: "plant acceleration derivative" });
    }
    Ok(out)
}

/// dFf_i / d dq_i (N m s/rad), the diagonal of the friction's Jacobian as the plant applies it
/// (zero if friction is off): Eq. 47 differentiated with a dual number per joint.
pub fn friction_slope(model: &Model, cfg: &PlantConfig, dq: &Vec7) -> Vec7 {
    if !cfg.friction_on {
        return Vec7::zeros();
    }
    Vec7::from_fn(|i, _| joint_friction(&model.friction, i, Dual64::from_re(dq[i]).derivative()).eps)
}

/// The net torque (N m) `tau + tau_ext + cylinder - friction + stop` over a generic scalar.
fn net_torque<T: RealField + Copy>(
    model: &Model,
    cfg: &PlantConfig,
    q: &SVector<T, N>,
    dq: &SVector<T, N>,
    inputs: &PlantInputs,
) -> SVector<T, N> {
    let mut t = (inputs.tau + inputs.tau_ext).map(convert::<f64, T>);
    for (k, pins) in model.cylinders.iter().enumerate() {
        if let Some(j) = pins.joint.checked_sub(1).filter(|&j| j < N) {
            t[j] += moment_arm(&model.dh[j], pins, q[j]) * convert(inputs.cylinder_force[k]);
        }
    }
    for i in 0..N {
        if cfg.friction_on {
            t[i] -= joint_friction(&model.friction, i, dq[i]);
        }
        if cfg.end_stops_on {
            t[i] += joint_stop(model, cfg, i, q[i], dq[i]);
        }
    }
    t
}

/// Eq. 47 for joint `i` at rate `v` (rad/s): `a1 (tanh(b1 v) - tanh(b2 v)) + a2 tanh(b3 v) + a3 v`.
fn joint_friction<T: RealField + Copy>(p: &FrictionParams, i: usize, v: T) -> T {
    let (a, b) = (p.a[i].map(convert::<f64, T>), p.b[i].map(convert::<f64, T>));
    a[0] * ((b[0] * v).tanh() - (b[1] * v).tanh()) + a[1] * (b[2] * v).tanh() + a[2] * v
}

/// The end-stop torque (N m) of joint `i` ([`super::stop_torque`]).
fn joint_stop<T: RealField + Copy>(model: &Model, cfg: &PlantConfig, i: usize, q: T, dq: T) -> T {
    let (lo, hi) = (convert::<f64, T>(model.limits.q_min[i]), convert::<f64, T>(model.limits.q_max[i]));
    let (k, c) = (convert::<f64, T>(cfg.stop_stiffness[i]), convert::<f64, T>(cfg.stop_damping[i]));
    let zero = T::zero();
    if q > hi {
        let t = -k * (q - hi) - c * dq;
        if t < zero {
            t
        } else {
            zero
        }
    } else if q < lo {
        let t = -k * (q - lo) - c * dq;
        if t > zero {
            t
        } else {
            zero
        }
    } else {
        zero
    }
}

/// The moment arm dL/dq (m) of the cylinder with `pins` on the joint of D-H `row` at angle `q`
/// (rad) ([`crate::cylinders::state`]): `u . (z x (P_B - o))` with `u` the unit vector A -> B.
fn moment_arm<T: RealField + Copy>(row: &DhRow, pins: &CylinderPins, q: T) -> T {
    let (sa, ca) = twist_sin_cos(row.alpha_prev);
    let (sa, ca): (T, T) = (convert(sa), convert(ca));
    let (sq, cq) = q.sin_cos();
    let b: Vector3<T> = pins.rod.map(convert);
    let o = Vector3::new(convert(row.a_prev), -sa * convert(row.d), ca * convert(row.d));
    let z = Vector3::new(T::zero(), -sa, ca);
    let (x, y) = (cq * b.x - sq * b.y, sq * b.x + cq * b.y);
    let pb = o + Vector3::new(x, ca * y - sa * b.z, sa * y + ca * b.z);
    let ab = pb - pins.base.map(convert::<f64, T>);
    let length = ab.norm();
    if length > T::zero() {
        ab.dot(&z.cross(&(pb - o))) / length
    } else {
        T::zero()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plant::{acceleration, friction_torque, stop_torque};
    use rand::{Rng, SeedableRng};

    /// A random state and inputs: half of the states with joint 3 beyond its upper stop (the
    /// stop acting, on the smooth piece: moving further out) and joint 6 beyond its lower one.
    fn sample(r: &mut impl Rng, model: &Model, k: usize) -> (PlantState, PlantInputs) {
        let lim = model.limits;
        let mut q = Vec7::from_fn(|i, _| r.gen_range(lim.q_min[i] + 0.05..lim.q_max[i] - 0.05));
        let mut dq = Vec7::from_fn(|i, _| r.gen_range(-lim.dq_max[i]..lim.dq_max[i]));
        if k % 2 == 1 {
            (q[2], dq[2]) = (lim.q_max[2] + r.gen_range(1e-3..2e-2), r.gen_range(0.05..0.5));
            (q[5], dq[5]) = (lim.q_min[5] - r.gen_range(1e-3..2e-2), -r.gen_range(0.05..0.5));
        }
        let inputs = PlantInputs {
            tau: Vec7::from_fn(|i, _| r.gen_range(-0.5 * lim.tau_max[i]..0.5 * lim.tau_max[i])),
            cylinder_force: core::array::from_fn(|_| r.gen_range(-2e4..2e4)),
            tau_ext: Vec7::from_fn(|_, _| r.gen_range(-50.0..50.0)),
        };
        (PlantState { q, dq }, inputs)
    }

    /// Every seed direction (the 14 states and 19 inputs, one at a time) against central
    /// finite differences of the library's ddq at 20 random states: the largest error of a
    /// column below 1e-6 of the column's largest entry (relative per direction). Steps: 1e-5
    /// rad, 1e-4 rad/s, 1e-3 N m, 1e-2 N: truncation ~h^2 (ddq is linear in the inputs and
    /// quadratic in dq away from friction) and rounding ~1e-16 |ddq| / h, with |ddq| up to
    /// ~1e5 rad/s^2 in a stop, both well below 1e-6 of the smallest column.
    #[test]
    fn jacobian_matches_central_differences() {
        let mut r = rand::rngs::SmallRng::seed_from_u64(0x1ac0b1);
        for model in [Model::paper(), Model::paper().with_uncertainty(12.0, 1.15).unwrap()] {
            let cfg = PlantConfig::for_model(&model);
            for k in 0..20 {
                let (s, u) = sample(&mut r, &model, k);
                let jac = jacobian(&model, &cfg, &s, &u).unwrap();
                assert_eq!(jac.ddq, acceleration(&model, &cfg, &s, &u).unwrap());
                let scales = [1e-5; 7].into_iter().chain([1e-4; 7]).chain([1e-3; 7]).chain([1e-2; 5]).chain([1e-3; 7]);
                for (d, h) in scales.enumerate() {
                    let mut v = Direction::default();
                    match d {
                        0..7 => v.q[d] = 1.0,
                        7..14 => v.dq[d - 7] = 1.0,
                        14..21 => v.tau[d - 14] = 1.0,
                        21..26 => v.cylinder_force[d - 21] = 1.0,
                        _ => v.tau_ext[d - 26] = 1.0,
                    }
                    let at = |e: f64| {
                        let st = PlantState { q: s.q + v.q * e, dq: s.dq + v.dq * e };
                        let mut inp = u;
                        inp.tau += v.tau * e;
                        inp.tau_ext += v.tau_ext * e;
                        for c in 0..NCYL {
                            inp.cylinder_force[c] += v.cylinder_force[c] * e;
                        }
                        acceleration(&model, &cfg, &st, &inp).unwrap()
                    };
                    let fd = (at(h) - at(-h)) / (2.0 * h);
                    let exact = jac.apply(&v);
                    let err = (fd - exact).amax() / exact.amax().max(1e-300);
                    assert!(err < 1e-6, "state {k}, direction {d}: relative error {err:e}\n{exact}\n{fd}");
                }
            }
        }
    }

    /// The directional form equals the Jacobian applied to the same direction (random
    /// directions mixing states and inputs, and inputs alone), to 1e-12 of its size.
    #[test]
    fn directional_equals_the_jacobian_applied() {
        let mut r = rand::rngs::SmallRng::seed_from_u64(0xd17);
        let model = Model::paper();
        let cfg = PlantConfig::default();
        for k in 0..20 {
            let (s, u) = sample(&mut r, &model, k);
            let jac = jacobian(&model, &cfg, &s, &u).unwrap();
            let mut v = Direction {
                q: Vec7::from_fn(|_, _| r.gen_range(-1.0..1.0)),
                dq: Vec7::from_fn(|_, _| r.gen_range(-1.0..1.0)),
                tau: Vec7::from_fn(|_, _| r.gen_range(-100.0..100.0)),
                cylinder_force: core::array::from_fn(|_| r.gen_range(-1e3..1e3)),
                tau_ext: Vec7::from_fn(|_, _| r.gen_range(-10.0..10.0)),
            };
            if k % 2 == 0 {
                (v.q, v.dq) = (Vec7::zeros(), Vec7::zeros());
            }
            let (want, got) = (jac.apply(&v), directional(&model, &cfg, &s, &u, &v).unwrap());
            assert!((want - got).amax() <= 1e-12 * want.amax(), "state {k}: {want} vs {got}");
        }
    }

    /// d ddq / d tau is D^-1 of the library's D: D J_tau = 1 to 1e-12 at 20 random states.
    #[test]
    fn torque_jacobian_is_the_inverse_inertia() {
        let mut r = rand::rngs::SmallRng::seed_from_u64(0xd1);
        let model = Model::paper();
        let cfg = PlantConfig::default();
        for k in 0..20 {
            let (s, u) = sample(&mut r, &model, k);
            let jac = jacobian(&model, &cfg, &s, &u).unwrap();
            let err = (dynamics::mass_matrix(&model, &s.q) * jac.d_tau - Mat7::identity()).amax();
            assert!(err < 1e-12, "state {k}: |D J_tau - 1| = {err:e}");
        }
    }

    /// The generic torques equal the library's f64 ones (a few ulps: libm's tanh against the
    /// library's branch-free one), inside and beyond the stops.
    #[test]
    fn generic_torques_equal_the_library() {
        let mut r = rand::rngs::SmallRng::seed_from_u64(0x70);
        let model = Model::paper();
        let cfg = PlantConfig::default();
        for k in 0..200 {
            let (s, u) = sample(&mut r, &model, k);
            let ff = friction_torque(&model, &cfg, &s.dq);
            let stop = stop_torque(&model, &cfg, &s.q, &s.dq);
            let cyl = crate::cylinders::torques_from_forces(&model, &s.q, &u.cylinder_force);
            let want = u.tau + u.tau_ext + cyl - ff + stop;
            let got = net_torque::<f64>(&model, &cfg, &s.q, &s.dq, &u);
            assert!((got - want).amax() <= 1e-12 * want.amax(), "state {k}: {got} vs {want}");
            for i in 0..N {
                let fi = joint_friction(&model.friction, i, s.dq[i]);
                assert!((fi - ff[i]).abs() <= 4.0 * f64::EPSILON * ff[i].abs().max(1.0), "joint {i}");
            }
            for c in 0..NCYL {
                let j = model.cylinders[c].joint - 1;
                let want = crate::cylinders::state(&model, c, &s.q, &s.dq).arm;
                assert!((moment_arm(&model.dh[j], &model.cylinders[c], s.q[j]) - want).abs() < 1e-15);
            }
        }
    }

    /// The friction slope against central differences of the library's friction, and zero
    /// with friction off.
    #[test]
    fn friction_slope_matches_differences() {
        let model = Model::paper();
        let cfg = PlantConfig::default();
        let dq = Vec7::from([0.3, -2.0, 1e-3, 0.0, -0.05, 3.3, -0.7]);
        let slope = friction_slope(&model, &cfg, &dq);
        let h = 1e-7;
        for i in 0..N {
            let mut e = Vec7::zeros();
            e[i] = h;
            let fd =
                (friction_torque(&model, &cfg, &(dq + e)) - friction_torque(&model, &cfg, &(dq - e)))[i] / (2.0 * h);
            assert!((fd - slope[i]).abs() < 1e-6 * slope[i].abs().max(1.0), "joint {i}: {fd} vs {}", slope[i]);
        }
        let off = PlantConfig { friction_on: false, ..cfg };
        assert_eq!(friction_slope(&model, &off, &dq), Vec7::zeros());
    }
}
