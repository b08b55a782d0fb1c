//! The plan parameter file shared by `hydroarm plan`, `hydroarm simulate` and the controller
//! FMU: JSON `{"waypoints": [[q1..q7] x (K+1)], "t_seg": [t_1..t_K]}`, rad and s.
//! Extra keys (e.g. `objectives`) are allowed and ignored by readers.

use crate::objectives::Objectives;
use hydroarm_model::trajectory::Trajectory;
use hydroarm_model::{ModelError, Vec7, N};
use serde::{Deserialize, Serialize};

/// Waypoints (rad, one row of 7 joints per waypoint) and segment durations (s).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PlanFile {
    pub waypoints: Vec<[f64; N]>,
    pub t_seg: Vec<f64>,
    /// Informational: objective values of this plan (not needed to rebuild the trajectory).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub objectives: Option<Objectives>,
}

impl PlanFile {
    pub fn new(waypoints: &[Vec7], t_seg: &[f64], objectives: Option<Objectives>) -> Self {
        PlanFile {
            waypoints: waypoints.iter().map(|w| core::array::from_fn(|j| w[j])).collect(),
            t_seg: t_seg.to_vec(),
            objectives,
        }
    }

    /// The paper's plan (Tables 5/6, GA segment times).
    pub fn paper() -> Self {
        Self::new(&hydroarm_model::params::paper_waypoints(), &hydroarm_model::params::PAPER_SEGMENT_TIMES, None)
    }

    pub fn waypoints_vec7(&self) -> Vec<Vec7> {
        self.waypoints.iter().map(|w| Vec7::from(*w)).collect()
    }

    /// Checks shape (K+1 waypoints, K > 0 positive finite times) and builds the trajectory.
    pub fn trajectory(&self) -> Result<Trajectory, ModelError> {
        Trajectory::through_waypoints(&self.waypoints_vec7(), &self.t_seg)
    }

    pub fn from_json(s: &str) -> Result<Self, ModelError> {
        let p: PlanFile =
            serde_json::from_str(s).map_err(|e| ModelError::InvalidParameter(format!("plan file: {e}")))?;
        p.trajectory()?;
        Ok(p)
    }

    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).unwrap_or_default()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_and_validation() {
        let p = PlanFile::paper();
        let q = PlanFile::from_json(&p.to_json()).unwrap();
        assert_eq!(p, q);
        assert!(PlanFile::from_json(r#"{"waypoints": [[0,0,0,0,0,0,0]], "t_seg": []}"#).is_err());
        assert!(PlanFile::from_json(r#"{"waypoints": [[0,0,0,0,0,0,0],[1,1,1,1,1,1,1]], "t_seg": [-1]}"#).is_err());
        let ok = PlanFile::from_json(r#"{"waypoints": [[0,0,0,0,0,0,0],[1,1,1,1,1,1,1]], "t_seg": [2.0], "note": 1}"#)
            .unwrap();
        assert_eq!(ok.t_seg, vec![2.0]);
    }
}
