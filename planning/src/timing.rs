//! The time-optimisation problem of Sec. 4.2: genes are the segment times t_1..t_K (s),
//! the objective is f = w1 S1 + w2 S2 + w3 S3 + w4 S4 (Eq. 29), the constraints are the
//! Table 2 limits (Eq. 30).
//!
//! Evaluation builds each rest-to-rest septic from its coefficients (no allocation) and
//! integrates exactly. S4 uses one fact of rest-to-rest septics: `q_k(t) = q_k + dq_k s(t/T_k)`
//! traces the same joint-space path whatever T_k, so `int_0^{T_k} w(q) dt = T_k m_k` with
//! `m_k = int_0^1 w(q_k + dq_k s(u)) du` computed once by Gauss-Legendre quadrature
//! (checked against the direct quadrature in the tests).

use crate::constraints::{self, LimitUsage};
use crate::ga::{self, Evaluation, GaConfig, GaResult, GenerationStats, Problem};
use crate::objectives::{self, Definitions, Objectives, Weights};
use crate::poly::Poly;
use hydroarm_model::trajectory::Trajectory;
use hydroarm_model::{Model, ModelError, Vec7, N};
use serde::{Deserialize, Serialize};

/// Segment-time optimisation over fixed joint waypoints (rest at every waypoint).
#[derive(Debug, Clone)]
pub struct TimingProblem {
    pub model: Model,
    pub waypoints: Vec<Vec7>,
    pub defs: Definitions,
    pub weights: Weights,
    /// Search box for every segment time (s).
    pub t_bounds: (f64, f64),
    /// Per-segment mean singularity integrand over the unit-time segment, m_k.
    seg_mean_singularity: Vec<f64>,
    profile: ProfileConstants,
}

/// Constants of the normalised rest-to-rest profile `s(u) = 35u^4 - 84u^5 + 70u^6 - 20u^7`
/// (computed once with the exact polynomial routines of [`crate::poly`]). For a segment of
/// amplitude dq (rad) and duration T (s), `q(t) = q0 + dq s(t/T)`, hence
/// `int_0^T |q'''| dt = |dq| A3 / T^2`, `int_0^T q'''^2 dt = dq^2 Q3 / T^5`,
/// `int_0^T |q''| dt = |dq| A2 / T`, `int_0^T q''^2 dt = dq^2 Q2 / T^3`, and the peaks of
/// |q'|, |q''|, |q'''| are `|dq| P1 / T`, `|dq| P2 / T^2`, `|dq| P3 / T^3`; the segment is
/// monotonic, so the joint range holds iff both waypoints are inside it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ProfileConstants {
    pub a2: f64,
    pub q2: f64,
    pub a3: f64,
    pub q3: f64,
    pub p1: f64,
    pub p2: f64,
    pub p3: f64,
}

impl ProfileConstants {
    pub fn septic() -> Self {
        let s = Poly::from_coeffs(&[0.0, 0.0, 0.0, 0.0, 35.0, -84.0, 70.0, -20.0]);
        let (d1, d2, d3) = (s.derivative(1), s.derivative(2), s.derivative(3));
        ProfileConstants {
            a2: d2.integral_abs(0.0, 1.0),
            q2: d2.integral_sq(0.0, 1.0),
            a3: d3.integral_abs(0.0, 1.0),
            q3: d3.integral_sq(0.0, 1.0),
            p1: d1.max_abs_on(0.0, 1.0),
            p2: d2.max_abs_on(0.0, 1.0),
            p3: d3.max_abs_on(0.0, 1.0),
        }
    }
}

/// Objectives and limit usage of one set of segment times.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TimingEvaluation {
    pub times: Vec<f64>,
    pub objectives: Objectives,
    pub limits: LimitUsage,
}

/// A finished optimisation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PlanResult {
    pub best: TimingEvaluation,
    pub ga: GaResult,
}

impl TimingProblem {
    /// Problem over `waypoints` (at least 2) with the segment-time box `t_bounds` (s).
    pub fn new(
        model: Model,
        waypoints: Vec<Vec7>,
        defs: Definitions,
        weights: Weights,
        t_bounds: (f64, f64),
    ) -> Result<Self, ModelError> {
        if waypoints.len() < 2 {
            return Err(ModelError::InvalidParameter(format!("need at least 2 waypoints, got {}", waypoints.len())));
        }
        if !(t_bounds.0 > 0.0 && t_bounds.1 > t_bounds.0 && t_bounds.1.is_finite()) {
            return Err(ModelError::InvalidParameter(format!(
                "segment time bounds must satisfy 0 < lo < hi, got {t_bounds:?}"
            )));
        }
        if !(defs.u > 0.0) {
            return Err(ModelError::InvalidParameter("singularity threshold u must be > 0".into()));
        }
        let unit = Trajectory::through_waypoints(&waypoints, &vec![1.0; waypoints.len() - 1])?;
        let seg_mean_singularity = objectives::singularity_segment_integrals(&model, &unit, &defs);
        Ok(TimingProblem {
            model,
            waypoints,
            defs,
            weights,
            t_bounds,
            seg_mean_singularity,
            profile: ProfileConstants::septic(),
        })
    }

    /// The paper's arm, waypoints (Tables 5/6), definitions and weights; times in [0.3, 6] s.
    pub fn paper() -> Self {
        Self::new(
            Model::paper(),
            hydroarm_model::params::paper_waypoints().to_vec(),
            Definitions::default(),
            Weights::default(),
            (0.3, 6.0),
        )
        .expect("paper problem is valid")
    }

    pub fn segments(&self) -> usize {
        self.waypoints.len() - 1
    }

    /// Shortest feasible time of each segment (s) from the velocity/acceleration/jerk limits.
    pub fn min_feasible_times(&self) -> Vec<f64> {
        (0..self.segments())
            .map(|k| {
                (0..N)
                    .map(|j| {
                        constraints::min_rest_to_rest_time(
                            self.waypoints[k + 1][j] - self.waypoints[k][j],
                            j,
                            &self.model.limits,
                        )
                    })
                    .fold(0.0, f64::max)
            })
            .collect()
    }

    /// S1..S4, f and limit usage for segment times `times` (s), by the profile scaling laws
    /// of [`ProfileConstants`] (O(K N) flops, no allocation but the returned vector).
    #[allow(clippy::needless_range_loop)]
    pub fn evaluate_times(&self, times: &[f64]) -> Result<TimingEvaluation, ModelError> {
        let k = self.segments();
        if times.len() != k {
            return Err(ModelError::InvalidParameter(format!("{k} segments need {k} times, got {}", times.len())));
        }
        if let Some(t) = times.iter().find(|t| !(t.is_finite() && **t > 0.0)) {
            return Err(ModelError::InvalidParameter(format!("segment time must be > 0, got {t}")));
        }
        let c = &self.profile;
        let lim = &self.model.limits;
        let mut total = 0.0;
        let (mut ja, mut js, mut aa, mut as_) = ([0.0; N], [0.0; N], [0.0; N], [0.0; N]);
        let mut sing = 0.0;
        let mut usage = LimitUsage::default();
        // Each segment is monotonic between its waypoints: the range holds iff every
        // waypoint is inside it (each waypoint counted once).
        for q in &self.waypoints {
            for j in 0..N {
                let ex = (lim.q_min[j] - q[j]).max(0.0) + (q[j] - lim.q_max[j]).max(0.0);
                usage.range_excess_rad = usage.range_excess_rad.max(ex);
                usage.violation += ex;
            }
        }
        for s in 0..k {
            let t = times[s];
            let (t2, t3) = (t * t, t * t * t);
            for j in 0..N {
                let d = self.waypoints[s + 1][j] - self.waypoints[s][j];
                let ad = d.abs();
                ja[j] += ad * c.a3 / t2;
                js[j] += d * d * c.q3 / (t2 * t3);
                aa[j] += ad * c.a2 / t;
                as_[j] += d * d * c.q2 / t3;
                let v = ad * c.p1 / t / lim.dq_max[j];
                let a = ad * c.p2 / t2 / lim.ddq_max[j];
                let jk = ad * c.p3 / t3 / lim.dddq_max[j];
                usage.velocity_ratio = usage.velocity_ratio.max(v);
                usage.acceleration_ratio = usage.acceleration_ratio.max(a);
                usage.jerk_ratio = usage.jerk_ratio.max(jk);
                usage.violation += (v - 1.0).max(0.0) + (a - 1.0).max(0.0) + (jk - 1.0).max(0.0);
            }
            sing += t * self.seg_mean_singularity[s];
            total += t;
        }
        let s2 = objectives::combine(self.defs.jerk, &ja, &js, total);
        let s3 = objectives::combine(self.defs.accel, &aa, &as_, total);
        let s4 = 1.0 / self.defs.u.max(sing / total);
        Ok(TimingEvaluation {
            times: times.to_vec(),
            objectives: Objectives::new([total, s2, s3, s4], &self.weights),
            limits: usage,
        })
    }

    /// Reference evaluation on the built trajectory: exact integrals of each septic's
    /// coefficients ([`objectives::evaluate`]) and exact limit extrema
    /// ([`constraints::usage`]); S4 by direct quadrature. Slower; used to check
    /// [`Self::evaluate_times`] and to report the final plan.
    pub fn evaluate_times_direct(&self, times: &[f64]) -> Result<TimingEvaluation, ModelError> {
        let tr = Trajectory::through_waypoints(&self.waypoints, times)?;
        let objectives = objectives::evaluate(&self.model, &tr, &self.defs, &self.weights);
        let limits = constraints::usage(tr.segments.iter(), &self.model.limits);
        Ok(TimingEvaluation { times: times.to_vec(), objectives, limits })
    }

    /// Optimise the segment times with the GA; `on_generation` receives every generation.
    pub fn optimise(
        &self,
        cfg: &GaConfig,
        on_generation: impl FnMut(&GenerationStats),
    ) -> Result<PlanResult, ModelError> {
        let ga = ga::run(self, cfg, on_generation)?;
        let best = self.evaluate_times_direct(&ga.best)?;
        Ok(PlanResult { best, ga })
    }
}

impl Problem for TimingProblem {
    fn dimension(&self) -> usize {
        self.segments()
    }

    fn bounds(&self) -> (Vec<f64>, Vec<f64>) {
        (vec![self.t_bounds.0; self.segments()], vec![self.t_bounds.1; self.segments()])
    }

    fn evaluate(&self, x: &[f64]) -> Evaluation {
        match self.evaluate_times(x) {
            Ok(e) => Evaluation { objective: e.objectives.f, violation: e.limits.violation },
            Err(_) => Evaluation { objective: f64::INFINITY, violation: f64::MAX },
        }
    }
}
