//! Joint waypoints from end-effector poses (Sec. 4.3): the analytic IK holds the redundant
//! joint q2 fixed (Sec. 2.2), and a GA chooses q2 per waypoint.
//!
//! Choice (the paper does not state the GA's objective for q2): minimise the joint-space
//! distance `|q - q_prev|` (rad) to the previous waypoint (the first waypoint: to `q_start`),
//! subject to a branch inside the Table 2 ranges existing ([`hydroarm_model::ik::select`]).
//! That keeps consecutive waypoints close, hence short, smooth segments.

use crate::ga::{self, Evaluation, GaConfig, Problem};
use hydroarm_model::ik;
use hydroarm_model::{Iso3, Model, ModelError, Vec7};
use nalgebra::{Translation3, UnitQuaternion};
use serde::{Deserialize, Serialize};

/// Tool pose: position (m) in frame {0}, roll/pitch/yaw (rad),
/// `R = RotZ(yaw) RotY(pitch) RotX(roll)`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CartesianPose {
    pub xyz_m: [f64; 3],
    pub rpy_rad: [f64; 3],
}

impl CartesianPose {
    pub fn to_iso(&self) -> Iso3 {
        let [r, p, y] = self.rpy_rad;
        Iso3::from_parts(
            Translation3::new(self.xyz_m[0], self.xyz_m[1], self.xyz_m[2]),
            UnitQuaternion::from_euler_angles(r, p, y),
        )
    }

    pub fn from_iso(t: &Iso3) -> Self {
        let (r, p, y) = t.rotation.euler_angles();
        let v = t.translation.vector;
        CartesianPose { xyz_m: [v[0], v[1], v[2]], rpy_rad: [r, p, y] }
    }
}

/// One-gene problem: q2 for one target pose.
struct RedundancyProblem<'a> {
    model: &'a Model,
    target: Iso3,
    q_ref: Vec7,
}

impl RedundancyProblem<'_> {
    fn solve(&self, q2: f64) -> Result<Vec7, ModelError> {
        let branches = ik::solve_all(self.model, &self.target, q2)?;
        ik::select(self.model, &branches, &self.q_ref)
    }
}

impl Problem for RedundancyProblem<'_> {
    fn dimension(&self) -> usize {
        1
    }

    fn bounds(&self) -> (Vec<f64>, Vec<f64>) {
        (vec![self.model.limits.q_min[1]], vec![self.model.limits.q_max[1]])
    }

    fn evaluate(&self, x: &[f64]) -> Evaluation {
        match self.solve(x[0]) {
            Ok(q) => Evaluation { objective: (q - self.q_ref).norm(), violation: 0.0 },
            // No admissible branch: infeasible; prefer q2 near the reference (gives the
            // tournament a direction).
            Err(_) => Evaluation { objective: f64::INFINITY, violation: 1.0 + (x[0] - self.q_ref[1]).abs() },
        }
    }
}

/// Joint waypoints for `poses`; `q_start` is the reference for the first pose (e.g. the
/// current arm state, or the middle of the joint ranges). `cfg` is the q2 GA (a small one
/// suffices: 1 gene).
pub fn solve_waypoints(model: &Model, poses: &[Iso3], q_start: &Vec7, cfg: &GaConfig) -> Result<Vec<Vec7>, ModelError> {
    let mut out = Vec::with_capacity(poses.len());
    let mut q_ref = *q_start;
    for (k, pose) in poses.iter().enumerate() {
        let prob = RedundancyProblem { model, target: *pose, q_ref };
        let mut c = cfg.clone();
        c.seed = cfg.seed.wrapping_add(k as u64);
        c.initial = vec![vec![q_ref[1]]];
        let r = ga::run(&prob, &c, |_| {})?;
        if !r.best_eval.feasible() {
            return Err(ModelError::Unreachable {
                reason: format!("waypoint {}: no q2 in the joint range gives an admissible IK branch", k + 1),
            });
        }
        let q = prob.solve(r.best[0])?;
        out.push(q);
        q_ref = q;
    }
    Ok(out)
}

/// Default small GA for q2: 20 individuals, 40 generations, paper's Pc/Pm.
pub fn default_q2_ga() -> GaConfig {
    GaConfig { population: 20, generations: 40, ..GaConfig::default() }
}
