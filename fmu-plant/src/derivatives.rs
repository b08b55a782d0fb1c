//! The plant's derivatives for a master: partial derivatives (fmi2GetDirectionalDerivative),
//! time derivatives of outputs (fmi2GetRealOutputDerivatives, order 1) and the input ramps
//! (fmi2SetRealInputDerivatives), all from [`hydroarm_model::plant::jacobian`] (its directional
//! form: one seed, one dual pass only where the seed moves the state) and the state.
//!
//! # Partial derivatives
//!
//! - Step Mode (the knowns are the inputs tau, cyl{2..6}.F, tau_ext): `d ddq / d tau =
//!   d ddq / d tau_ext = D(q)^-1`, `d ddq / d F_k = D^-1 e_j dL_k/dq_j`; every other output
//!   (q, dq, tau_f, cyl.*, ee.*, energy) is a function of the state alone, so its partials by
//!   the inputs at the instant are exactly 0 (as their empty `dependencies` declare).
//! - Initialization Mode (the knowns may also be the initial=exact parameters): besides the
//!   inputs, the derivatives by q0 and dq0 of q (identity), dq (identity), ddq (the state
//!   Jacobian d ddq/dq, d ddq/d dq) and tau_f (dFf/d dq, diagonal). The other initial
//!   unknowns by q0/dq0, and anything by another parameter, are not provided: a nonzero
//!   seed there is refused (fmi2Error naming the pair), a zero seed adds nothing.
//! - Model Exchange's Continuous-Time Mode (for the ME machinery): the knowns may be the states
//!   q, dq, with the same partials as by q0, dq0 at initialisation (the state derivatives
//!   der(q) = dq and der(dq) = ddq are the ME variables' to map here).
//!
//! # Output derivatives (order 1)
//!
//! `d q/dt = dq`, `d dq/dt = ddq`, `d tau_f/dt = dFf/d dq * ddq` and `d cyl.L/dt = cyl.v`,
//! exact at the current state and inputs (the inputs as set). Other outputs: fmi2Error.
//!
//! # Input derivatives (order 1)
//!
//! The derivative of an input stays until it is set again (FMI 2.0, 4.2.1; a new value of
//! the input does not reset it) and makes the next steps ramp the input from the value set:
//! over the step from t_c, `u(t) = u + du (t - t_c)` at every RKN4 stage. All derivatives 0
//! (the start) is the held input bit for bit. A master that interpolates sets the value and
//! the derivative at every communication point; the outputs at a communication point are
//! those of the inputs as set.
use crate::{Plant, NCYL};
use hydroarm_fmi_export::{Context, DerivativeMode, FmuError};
use hydroarm_model::plant::jacobian::{directional, friction_slope, Direction};
use hydroarm_model::plant::PlantInputs;
use hydroarm_model::N;

/// First value references of the blocks (variables.rs; the test `value_references_match`
/// checks them against the declarations).
pub(crate) const TAU: u32 = 10;
pub(crate) const CYL_F: u32 = 20;
pub(crate) const TAU_EXT: u32 = 30;
pub(crate) const Q: u32 = 100;
pub(crate) const DQ: u32 = 110;
pub(crate) const DDQ: u32 = 120;
pub(crate) const TAU_F: u32 = 130;
pub(crate) const CYL_L: u32 = 140;
pub(crate) const Q0: u32 = 200;
pub(crate) const DQ0: u32 = 210;

/// `vr - base` if `vr` is in the block of `n` starting at `base`.
fn within(vr: u32, base: u32, n: usize) -> Option<usize> {
    vr.checked_sub(base).map(|k| k as usize).filter(|&k| k < n)
}

impl Plant {
    pub(crate) fn partial_derivatives(
        &mut self,
        mode: DerivativeMode,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
        out: &mut [f64],
    ) -> Result<(), FmuError> {
        let init = mode == DerivativeMode::Initialization;
        // Model Exchange's knowns include the continuous states q, dq themselves.
        let states = mode == DerivativeMode::ContinuousTime;
        // The seed as a direction in (state, inputs); a known nothing here differentiates by
        // is refused if its seed is nonzero.
        let mut v = Direction::default();
        for (&vr, &s) in knowns.iter().zip(seed) {
            if let Some(i) = within(vr, TAU, N) {
                v.tau[i] += s;
            } else if let Some(k) = within(vr, CYL_F, NCYL) {
                v.cylinder_force[k] += s;
            } else if let Some(i) = within(vr, TAU_EXT, N) {
                v.tau_ext[i] += s;
            } else if let Some(i) = within(vr, Q0, N).filter(|_| init) {
                v.q[i] += s;
            } else if let Some(i) = within(vr, DQ0, N).filter(|_| init) {
                v.dq[i] += s;
            } else if let Some(i) = within(vr, Q, N).filter(|_| states) {
                v.q[i] += s;
            } else if let Some(i) = within(vr, DQ, N).filter(|_| states) {
                v.dq[i] += s;
            } else if s != 0.0 {
                return Err(FmuError::new(format!(
                    "partial derivatives by value reference {vr} are not provided (only by the inputs, q0 and dq0)"
                )));
            }
        }
        let by_state = v.q.iter().chain(v.dq.iter()).any(|&x| x != 0.0);
        let mut ddq = None;
        for (o, &vr) in out.iter_mut().zip(unknowns) {
            *o = if let Some(i) = within(vr, DDQ, N) {
                if ddq.is_none() {
                    let d = directional(&self.model, &self.cfg, &self.state, &self.inputs, &v)
                        .map_err(|e| crate::model_err("plant acceleration derivative", e))?;
                    ddq = Some(d);
                }
                ddq.expect("just computed")[i]
            } else if let Some(i) = within(vr, Q, N) {
                v.q[i]
            } else if let Some(i) = within(vr, DQ, N) {
                v.dq[i]
            } else if let Some(i) = within(vr, TAU_F, N) {
                if v.dq[i] == 0.0 {
                    0.0
                } else {
                    friction_slope(&self.model, &self.cfg, &self.state.dq)[i] * v.dq[i]
                }
            } else if by_state {
                return Err(FmuError::new(format!(
                    "partial derivatives of value reference {vr} by the state (q0, dq0) are not provided"
                )));
            } else {
                // A function of the state alone: no input reaches it at the instant.
                0.0
            };
        }
        Ok(())
    }

    pub(crate) fn first_output_derivatives(
        &mut self,
        _ctx: &Context,
        vrs: &[u32],
        out: &mut [f64],
    ) -> Result<(), FmuError> {
        for (o, &vr) in out.iter_mut().zip(vrs) {
            *o = if let Some(i) = within(vr, Q, N) {
                self.state.dq[i]
            } else if let Some(i) = within(vr, DQ, N) {
                self.outputs()?.ddq[i]
            } else if let Some(i) = within(vr, TAU_F, N) {
                let a = self.outputs()?.ddq[i];
                friction_slope(&self.model, &self.cfg, &self.state.dq)[i] * a
            } else if let Some(k) = within(vr, CYL_L, NCYL) {
                self.outputs()?.cylinders[k].velocity
            } else {
                return Err(FmuError::new(format!(
                    "the time derivative of value reference {vr} is not provided (only of q, dq, tau_f and cyl.L)"
                )));
            };
        }
        Ok(())
    }

    pub(crate) fn set_input_rates(&mut self, vrs: &[u32], values: &[f64]) -> Result<(), FmuError> {
        let mut ramp = self.ramp.unwrap_or_default();
        for (&vr, &x) in vrs.iter().zip(values) {
            if let Some(i) = within(vr, TAU, N) {
                ramp.tau[i] = x;
            } else if let Some(k) = within(vr, CYL_F, NCYL) {
                ramp.cylinder_force[k] = x;
            } else if let Some(i) = within(vr, TAU_EXT, N) {
                ramp.tau_ext[i] = x;
            } else {
                return Err(FmuError::new(format!("value reference {vr} is not an input of the plant")));
            }
        }
        self.ramp = (ramp != PlantInputs::default()).then_some(ramp);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use hydroarm_fmi_export::FmuModel;
    use hydroarm_model::plant::jacobian::jacobian;
    use hydroarm_model::Vec7;

    /// In Continuous-Time Mode the states q, dq are knowns: d ddq by them is the model's state
    /// Jacobian, q and dq by themselves the identity, tau_f by dq the friction slope; in Step
    /// Mode a state is no known (refused with a nonzero seed).
    #[test]
    fn continuous_time_knowns_are_the_states() {
        let mut p = <Plant as FmuModel>::new();
        p.rebuild().unwrap();
        p.inputs.tau = Vec7::repeat(100.0);
        p.state.dq = Vec7::repeat(0.3);
        let j = jacobian(&p.model, &p.cfg, &p.state, &p.inputs).unwrap();
        let slope = friction_slope(&p.model, &p.cfg, &p.state.dq);
        let unknowns: Vec<u32> = (0..N as u32).map(|i| DDQ + i).chain([Q + 2, DQ + 4, TAU_F + 4]).collect();
        for k in 0..N {
            for (base, m) in [(Q, &j.d_q), (DQ, &j.d_dq)] {
                let mut out = vec![f64::NAN; unknowns.len()];
                let mode = DerivativeMode::ContinuousTime;
                p.partial_derivatives(mode, &unknowns, &[base + k as u32], &[1.0], &mut out).unwrap();
                for i in 0..N {
                    assert_eq!(out[i], m[(i, k)], "d ddq[{i}] / d vr {}", base + k as u32);
                }
                assert_eq!(out[N], f64::from(base == Q && k == 2));
                assert_eq!(out[N + 1], f64::from(base == DQ && k == 4));
                assert_eq!(out[N + 2], if base == DQ && k == 4 { slope[4] } else { 0.0 });
                let step = p.partial_derivatives(DerivativeMode::Step, &unknowns, &[base], &[1.0], &mut out);
                assert!(step.is_err());
            }
        }
    }

    /// The blocks above are where variables.rs declares them.
    #[test]
    fn value_references_match() {
        let vars = hydroarm_fmi_export::description::variables::<Plant>().unwrap();
        let vr = |name: &str| vars.iter().find(|v| v.name == name).unwrap_or_else(|| panic!("{name}")).vr;
        let blocks = [
            (TAU, "tau[{}]", N),
            (TAU_EXT, "tau_ext[{}]", N),
            (Q, "q[{}]", N),
            (DQ, "dq[{}]", N),
            (DDQ, "ddq[{}]", N),
            (TAU_F, "tau_f[{}]", N),
            (Q0, "q0[{}]", N),
            (DQ0, "dq0[{}]", N),
        ];
        for (base, pattern, n) in blocks {
            for i in 0..n {
                assert_eq!(vr(&pattern.replace("{}", &(i + 1).to_string())), base + i as u32, "{pattern} {i}");
            }
        }
        for k in 0..NCYL {
            assert_eq!(vr(&format!("cyl{}.F", k + 2)), CYL_F + k as u32);
            assert_eq!(vr(&format!("cyl{}.L", k + 2)), CYL_L + k as u32);
        }
    }
}
