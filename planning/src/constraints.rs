//! Table 2 limits as constraints of the time optimisation (Eq. 30): joint range, and
//! `|dq| <= dq_max`, `|ddq| <= ddq_max`, `|dddq| <= dddq_max` on every segment.
//!
//! Checked exactly: the extrema of each segment's polynomial and of its derivatives are at
//! the segment ends or at the real roots of the next derivative (found by bracketing and
//! bisection, [`crate::poly::Poly::range_on`]).

use crate::poly::Poly;
use hydroarm_model::params::JointLimits;
use hydroarm_model::trajectory::Septic;
use hydroarm_model::N;
use serde::{Deserialize, Serialize};

/// Worst use of each limit over a trajectory, as a ratio (1 = at the limit) for the
/// derivatives, and the largest range excess (rad, 0 when inside).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct LimitUsage {
    pub range_excess_rad: f64,
    pub velocity_ratio: f64,
    pub acceleration_ratio: f64,
    pub jerk_ratio: f64,
    /// Sum of all excesses (range in rad, derivatives in relative units); 0 iff feasible.
    pub violation: f64,
}

impl LimitUsage {
    /// Within tolerance `tol` of every limit.
    pub fn feasible(&self, tol: f64) -> bool {
        self.violation <= tol
    }

    /// Worst of both ratios, violations summed.
    pub fn merge(&mut self, o: &LimitUsage) {
        self.range_excess_rad = self.range_excess_rad.max(o.range_excess_rad);
        self.velocity_ratio = self.velocity_ratio.max(o.velocity_ratio);
        self.acceleration_ratio = self.acceleration_ratio.max(o.acceleration_ratio);
        self.jerk_ratio = self.jerk_ratio.max(o.jerk_ratio);
        self.violation += o.violation;
    }
}

/// Limit usage of joint `j` along one septic segment.
pub fn segment_usage(s: &Septic, j: usize, lim: &JointLimits) -> LimitUsage {
    let p = Poly::from_coeffs(&s.c);
    let t = s.duration;
    let (lo, hi) = p.range_on(0.0, t);
    let range_excess = (lim.q_min[j] - lo).max(0.0) + (hi - lim.q_max[j]).max(0.0);
    let v = p.derivative(1).max_abs_on(0.0, t) / lim.dq_max[j];
    let a = p.derivative(2).max_abs_on(0.0, t) / lim.ddq_max[j];
    let k = p.derivative(3).max_abs_on(0.0, t) / lim.dddq_max[j];
    LimitUsage {
        range_excess_rad: range_excess,
        velocity_ratio: v,
        acceleration_ratio: a,
        jerk_ratio: k,
        violation: range_excess + (v - 1.0).max(0.0) + (a - 1.0).max(0.0) + (k - 1.0).max(0.0),
    }
}

/// Limit usage of a set of segments (one septic per joint each).
pub fn usage<'a>(segments: impl IntoIterator<Item = &'a [Septic; N]>, lim: &JointLimits) -> LimitUsage {
    let mut u = LimitUsage::default();
    for seg in segments {
        for (j, s) in seg.iter().enumerate() {
            u.merge(&segment_usage(s, j, lim));
        }
    }
    u
}

/// Shortest duration (s) of a rest-to-rest septic of amplitude `dq` (rad) on joint `j` that
/// meets the velocity, acceleration and jerk limits. With `q = q0 + dq s(t/T)`, the peaks
/// are `|dq| max|s'|/T`, `|dq| max|s''|/T^2`, `|dq| max|s'''|/T^3`.
pub fn min_rest_to_rest_time(dq: f64, j: usize, lim: &JointLimits) -> f64 {
    // Peaks of the normalised profile s(u) = 35u^4 - 84u^5 + 70u^6 - 20u^7 (computed, not
    // tabulated, from the same root finder).
    let s = Poly::from_coeffs(&[0.0, 0.0, 0.0, 0.0, 35.0, -84.0, 70.0, -20.0]);
    let d = dq.abs();
    let v = s.derivative(1).max_abs_on(0.0, 1.0);
    let a = s.derivative(2).max_abs_on(0.0, 1.0);
    let k = s.derivative(3).max_abs_on(0.0, 1.0);
    (d * v / lim.dq_max[j]).max((d * a / lim.ddq_max[j]).sqrt()).max((d * k / lim.dddq_max[j]).cbrt())
}
