//! The controller's outputs at one instant, stored as one flat array in the order of the
//! controller FMU's output blocks, so that any run of them is one slice
//! ([`ControlOutputs::as_slice`]): the FMU hands out a master's kept list of outputs as plain
//! copies from it, without a lookup per call. Named accessors give each quantity.
use hydroarm_model::{Vec7, N};
use std::ops::Range;

/// Number of cylinder forces (joints 2..6).
const NCYL: usize = 5;

/// Where each output is in [`ControlOutputs::as_slice`] (11 blocks, 75 values).
pub mod range {
    use super::{Range, N, NCYL};
    pub const TAU: Range<usize> = 0..N;
    pub const CYLINDER_FORCE: Range<usize> = TAU.end..TAU.end + NCYL;
    pub const Q_D: Range<usize> = CYLINDER_FORCE.end..CYLINDER_FORCE.end + N;
    pub const DQ_D: Range<usize> = Q_D.end..Q_D.end + N;
    pub const DDQ_D: Range<usize> = DQ_D.end..DQ_D.end + N;
    pub const E: Range<usize> = DDQ_D.end..DDQ_D.end + N;
    pub const S: Range<usize> = E.end..E.end + N;
    pub const F_OBS: Range<usize> = S.end..S.end + N;
    pub const F_FUZZY: Range<usize> = F_OBS.end..F_OBS.end + N;
    pub const TAU_UNSAT: Range<usize> = F_FUZZY.end..F_FUZZY.end + N;
    pub const F_RL: Range<usize> = TAU_UNSAT.end..TAU_UNSAT.end + N;
    /// The length of the flat array.
    pub const LEN: usize = F_RL.end;
}

/// Everything the controller outputs at one instant (see the accessors for units).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ControlOutputs {
    v: [f64; range::LEN],
}

impl Default for ControlOutputs {
    fn default() -> Self {
        ControlOutputs { v: [0.0; range::LEN] }
    }
}

macro_rules! joint_outputs {
    ($($(#[$doc:meta])* $get:ident, $set:ident, $r:ident;)*) => {$(
        $(#[$doc])*
        #[inline(always)]
        pub fn $get(&self) -> Vec7 {
            Vec7::from_column_slice(&self.v[range::$r])
        }
        #[inline(always)]
        pub fn $set(&mut self, x: &Vec7) {
            self.v[range::$r].copy_from_slice(x.as_slice());
        }
    )*};
}

impl ControlOutputs {
    /// All outputs in the order of [`range`].
    #[inline(always)]
    pub fn as_slice(&self) -> &[f64] {
        &self.v
    }
    /// All outputs in the order of [`range`], to write (an FMU state read back).
    #[inline(always)]
    pub fn as_mut_slice(&mut self) -> &mut [f64] {
        &mut self.v
    }
    /// The torque for joints 2..6 as cylinder forces through the current moment arm (N).
    #[inline(always)]
    pub fn cylinder_force(&self) -> [f64; NCYL] {
        let mut f = [0.0; NCYL];
        f.copy_from_slice(&self.v[range::CYLINDER_FORCE]);
        f
    }
    #[inline(always)]
    pub fn set_cylinder_force(&mut self, f: &[f64; NCYL]) {
        self.v[range::CYLINDER_FORCE].copy_from_slice(f);
    }
    joint_outputs! {
        /// Saturated joint torque command (N m).
        tau, set_tau, TAU;
        /// Torque before saturation (N m).
        tau_unsat, set_tau_unsat, TAU_UNSAT;
        /// Reference position (rad).
        q_d, set_q_d, Q_D;
        /// Reference velocity (rad/s).
        dq_d, set_dq_d, DQ_D;
        /// Reference acceleration (rad/s^2).
        ddq_d, set_ddq_d, DDQ_D;
        /// Tracking error e = q - q_d (rad).
        e, set_e, E;
        /// Sliding variable (rad/s): Eq. 31 for afsmc/afsmc_nofuzzy/smc_exp; for tsmc_leso the
        /// terminal surface s_t (rad).
        s, set_s, S;
        /// Disturbance estimate (N m): F_hat = D u_eq (Eq. 36), or F_leso = -D x3 for
        /// tsmc_leso. Convention: estimates the lumped F of `D ddq + H dq + G + F = tau`, i.e.
        /// friction minus external torque plus model error.
        f_obs, set_f_obs, F_OBS;
        /// Fuzzy compensation F_fuzzy (N m), zero unless afsmc. Eq. 37
        f_fuzzy, set_f_fuzzy, F_FUZZY;
        /// Reaching-law torque F_RL = D rl(s) (N m). Eq. 40
        f_rl, set_f_rl, F_RL;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The blocks tile the array in order, and each accessor reads what its setter wrote
    /// there and nothing else.
    #[test]
    fn blocks_tile_the_array() {
        use range::*;
        let all = [TAU, CYLINDER_FORCE, Q_D, DQ_D, DDQ_D, E, S, F_OBS, F_FUZZY, TAU_UNSAT, F_RL];
        assert_eq!(all[0].start, 0);
        for w in all.windows(2) {
            assert_eq!(w[0].end, w[1].start);
        }
        assert_eq!(all[10].end, LEN);
        assert_eq!(LEN, 10 * N + NCYL);
        let mut o = ControlOutputs::default();
        let x = Vec7::from_fn(|i, _| i as f64 + 0.25);
        o.set_f_obs(&x);
        o.set_cylinder_force(&[1.0, 2.0, 3.0, 4.0, 5.0]);
        assert_eq!(o.f_obs(), x);
        assert_eq!(&o.as_slice()[F_OBS], x.as_slice());
        assert_eq!(o.cylinder_force(), [1.0, 2.0, 3.0, 4.0, 5.0]);
        assert_eq!(o.s(), Vec7::zeros());
        assert_eq!(o.as_slice().iter().filter(|&&v| v != 0.0).count(), 12);
    }
}
