//! Seventh-order (septic) joint trajectories through waypoints (Sec. 4.1).
//!
//! Each segment is a degree-7 polynomial in the local time t in [0, T] fixing position,
//! velocity, acceleration and jerk at both ends (Eq. 25). With zero velocity, acceleration and
//! jerk at every waypoint (the paper's case) it reduces to
//! `q = q0 + (qf - q0)(35u^4 - 84u^5 + 70u^6 - 20u^7)`, u = t/T.

use crate::{ModelError, Vec7, N};
use nalgebra::{SMatrix, SVector};

mod table;
pub use table::ReferenceTable;

/// Boundary values at one end of a segment: position, velocity, acceleration, jerk.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Boundary {
    pub q: f64,
    pub dq: f64,
    pub ddq: f64,
    pub dddq: f64,
}

/// Coefficients c0..c7 of one scalar septic segment, `q(t) = sum c_k t^k` (Eq. 25).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Septic {
    pub c: [f64; 8],
    /// Duration T (s).
    pub duration: f64,
}

/// Sample of a joint trajectory: position (rad), velocity (rad/s), acceleration (rad/s^2),
/// jerk (rad/s^3).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Sample {
    pub q: Vec7,
    pub dq: Vec7,
    pub ddq: Vec7,
    pub dddq: Vec7,
}

/// Position (rad), velocity (rad/s) and acceleration (rad/s^2) of a trajectory at one instant:
/// a [`Sample`] without the jerk, what a tracking controller reads at every step.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Reference {
    pub q: Vec7,
    pub dq: Vec7,
    pub ddq: Vec7,
}

impl Septic {
    /// General solution with arbitrary boundary values (Eq. 25): solves the 8x8 linear system.
    pub fn new(start: Boundary, end: Boundary, duration: f64) -> Result<Self, ModelError> {
        if !(duration.is_finite() && duration > 0.0) {
            return Err(ModelError::InvalidParameter(format!("segment time must be > 0, got {duration}")));
        }
        let t = duration;
        // c0..c3 follow from the start values directly.
        let c0 = start.q;
        let c1 = start.dq;
        let c2 = start.ddq / 2.0;
        let c3 = start.dddq / 6.0;
        // Remaining c4..c7 from the end conditions (position, velocity, acceleration, jerk at T).
        let mut a = SMatrix::<f64, 4, 4>::zeros();
        for k in 4..8 {
            let kf = k as f64;
            a[(0, k - 4)] = t.powi(k as i32);
            a[(1, k - 4)] = kf * t.powi(k as i32 - 1);
            a[(2, k - 4)] = kf * (kf - 1.0) * t.powi(k as i32 - 2);
            a[(3, k - 4)] = kf * (kf - 1.0) * (kf - 2.0) * t.powi(k as i32 - 3);
        }
        let rhs = SVector::<f64, 4>::new(
            end.q - (c0 + c1 * t + c2 * t * t + c3 * t.powi(3)),
            end.dq - (c1 + 2.0 * c2 * t + 3.0 * c3 * t * t),
            end.ddq - (2.0 * c2 + 6.0 * c3 * t),
            end.dddq - 6.0 * c3,
        );
        let x = a.lu().solve(&rhs).ok_or_else(|| ModelError::InvalidParameter("singular septic system".into()))?;
        Ok(Septic { c: [c0, c1, c2, c3, x[0], x[1], x[2], x[3]], duration })
    }

    /// Rest-to-rest segment (zero velocity, acceleration and jerk at both ends).
    pub fn rest_to_rest(q0: f64, qf: f64, duration: f64) -> Result<Self, ModelError> {
        if !(duration.is_finite() && duration > 0.0) {
            return Err(ModelError::InvalidParameter(format!("segment time must be > 0, got {duration}")));
        }
        let dq = qf - q0;
        let t = duration;
        Ok(Septic {
            c: [
                q0,
                0.0,
                0.0,
                0.0,
                35.0 * dq / t.powi(4),
                -84.0 * dq / t.powi(5),
                70.0 * dq / t.powi(6),
                -20.0 * dq / t.powi(7),
            ],
            duration,
        })
    }

    /// (q, dq, ddq, dddq) at local time t (clamped to [0, T]).
    #[inline]
    pub fn eval(&self, t: f64) -> [f64; 4] {
        let t = t.clamp(0.0, self.duration);
        let c = &self.c;
        let (mut p, mut v, mut a, mut j) = (0.0, 0.0, 0.0, 0.0);
        // Horner's scheme on the polynomial and its first three derivatives.
        for k in (0..8).rev() {
            let kf = k as f64;
            p = p * t + c[k];
            if k >= 1 {
                v = v * t + kf * c[k];
            }
            if k >= 2 {
                a = a * t + kf * (kf - 1.0) * c[k];
            }
            if k >= 3 {
                j = j * t + kf * (kf - 1.0) * (kf - 2.0) * c[k];
            }
        }
        [p, v, a, j]
    }
}

/// A joint trajectory: one septic per joint per segment, holding the last waypoint afterwards.
#[derive(Debug, Clone, PartialEq)]
pub struct Trajectory {
    /// `segments[s][j]`: segment s of joint j.
    pub segments: Vec<[Septic; N]>,
    /// Start time of each segment (s), plus the end time as last element.
    pub breaks: Vec<f64>,
}

/// Segment index and local time at absolute time t (s) for `n` segments starting at `breaks`:
/// the last segment whose start is <= t (linear scan: 7 segments), or the first. Needs n >= 1.
#[inline]
fn locate(breaks: &[f64], n: usize, t: f64) -> (usize, f64) {
    let mut s = 0;
    while s + 1 < n && t >= breaks[s + 1] {
        s += 1;
    }
    (s, t - breaks[s])
}

impl Trajectory {
    /// Rest-to-rest septic segments through `waypoints` with `times[s]` the duration of segment s.
    pub fn through_waypoints(waypoints: &[Vec7], times: &[f64]) -> Result<Self, ModelError> {
        if waypoints.len() < 2 || times.len() != waypoints.len() - 1 {
            return Err(ModelError::InvalidParameter(format!(
                "{} waypoints need {} segment times, got {}",
                waypoints.len(),
                waypoints.len().saturating_sub(1),
                times.len()
            )));
        }
        if waypoints.iter().any(|w| w.iter().any(|x| !x.is_finite())) {
            return Err(ModelError::NonFinite { what: "waypoints" });
        }
        let mut segments = Vec::with_capacity(times.len());
        let mut breaks = Vec::with_capacity(times.len() + 1);
        let mut t0 = 0.0;
        breaks.push(t0);
        for (s, &ts) in times.iter().enumerate() {
            let mut seg = [Septic { c: [0.0; 8], duration: 1.0 }; N];
            for j in 0..N {
                seg[j] = Septic::rest_to_rest(waypoints[s][j], waypoints[s + 1][j], ts)?;
            }
            segments.push(seg);
            t0 += ts;
            breaks.push(t0);
        }
        Ok(Trajectory { segments, breaks })
    }

    /// The paper's trajectory: Tables 5/6 waypoints, GA segment times.
    pub fn paper() -> Self {
        Self::through_waypoints(&crate::params::paper_waypoints(), &crate::params::PAPER_SEGMENT_TIMES)
            .expect("paper trajectory is valid")
    }

    /// Total duration (s).
    pub fn duration(&self) -> f64 {
        *self.breaks.last().unwrap_or(&0.0)
    }

    /// Sample at absolute time t (s); before 0 the first waypoint, after the end the last one
    /// (at rest).
    pub fn sample(&self, t: f64) -> Sample {
        let mut out = Sample::default();
        if self.segments.is_empty() {
            return out;
        }
        let (s, local) = locate(&self.breaks, self.segments.len(), t);
        for j in 0..N {
            let [p, v, a, jk] = self.segments[s][j].eval(local);
            out.q[j] = p;
            if local >= 0.0 && local <= self.segments[s][j].duration {
                out.dq[j] = v;
                out.ddq[j] = a;
                out.dddq[j] = jk;
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn general_solution_matches_rest_to_rest() {
        let a = Septic::new(Boundary { q: 0.3, ..Default::default() }, Boundary { q: -0.7, ..Default::default() }, 1.7)
            .unwrap();
        let b = Septic::rest_to_rest(0.3, -0.7, 1.7).unwrap();
        for k in 0..8 {
            assert!((a.c[k] - b.c[k]).abs() < 1e-10, "c{k}: {} vs {}", a.c[k], b.c[k]);
        }
    }

    #[test]
    fn general_solution_meets_nonzero_boundaries() {
        let s = Boundary { q: 0.1, dq: 0.2, ddq: -0.3, dddq: 0.4 };
        let e = Boundary { q: 1.1, dq: -0.5, ddq: 0.6, dddq: -0.7 };
        let p = Septic::new(s, e, 2.3).unwrap();
        let a = p.eval(0.0);
        let b = p.eval(2.3);
        for (x, y) in a.iter().zip([s.q, s.dq, s.ddq, s.dddq]) {
            assert!((x - y).abs() < 1e-12);
        }
        for (x, y) in b.iter().zip([e.q, e.dq, e.ddq, e.dddq]) {
            assert!((x - y).abs() < 1e-9, "{x} vs {y}");
        }
    }

    #[test]
    fn paper_trajectory_passes_waypoints_at_rest() {
        let tr = Trajectory::paper();
        let w = crate::params::paper_waypoints();
        assert!((tr.duration() - 13.87).abs() < 1e-12);
        for (k, t) in tr.breaks.iter().enumerate() {
            let s = tr.sample(*t);
            assert!((s.q - w[k]).abs().max() < 1e-12, "waypoint {k}");
            assert!(s.dq.abs().max() < 1e-9 && s.ddq.abs().max() < 1e-9);
        }
        let after = tr.sample(20.0);
        assert!((after.q - w[7]).abs().max() < 1e-12 && after.dq.abs().max() == 0.0);
    }

    #[test]
    fn bad_times_are_errors() {
        let w = crate::params::paper_waypoints();
        assert!(Trajectory::through_waypoints(&w, &[1.0; 6]).is_err());
        assert!(Trajectory::through_waypoints(&w, &[1.0, 1.0, 1.0, -1.0, 1.0, 1.0, 1.0]).is_err());
    }
}
