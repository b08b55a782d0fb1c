//! Cartesian waypoints -> joint waypoints by the analytic IK with a GA over q2.
use hydroarm_model::kinematics::tool_pose;
use hydroarm_model::params::paper_waypoints;
use hydroarm_model::{Model, Vec7};
use hydroarm_planning::ik_waypoints::{default_q2_ga, solve_waypoints, CartesianPose};

#[test]
fn poses_of_the_paper_waypoints_are_reached_within_the_joint_ranges() {
    let m = Model::paper();
    let w = paper_waypoints();
    let poses: Vec<_> = w.iter().map(|q| tool_pose(&m, q)).collect();
    let q = solve_waypoints(&m, &poses, &w[0], &default_q2_ga()).unwrap();
    assert_eq!(q.len(), 8);
    for (k, (qk, target)) in q.iter().zip(&poses).enumerate() {
        let p = tool_pose(&m, qk);
        let dp = (p.translation.vector - target.translation.vector).norm();
        let dr = p.rotation.angle_to(&target.rotation);
        assert!(dp < 1e-6 && dr < 1e-6, "waypoint {}: {dp} m, {dr} rad", k + 1);
        for j in 0..7 {
            assert!(
                qk[j] >= m.limits.q_min[j] - 1e-12 && qk[j] <= m.limits.q_max[j] + 1e-12,
                "waypoint {} joint {}",
                k + 1,
                j + 1
            );
        }
    }
    // The first pose with the table's own configuration as reference: the GA recovers it
    // (distance 0 is the optimum of the q2 search).
    assert!((q[0] - w[0]).norm() < 1e-3, "{:?} vs {:?}", q[0], w[0]);
    // Consecutive waypoints are no farther apart than the paper's (q2 chosen to minimise it).
    let ours: f64 = q.windows(2).map(|p| (p[1] - p[0]).norm()).sum();
    let paper: f64 = w.windows(2).map(|p| (p[1] - p[0]).norm()).sum();
    assert!(ours <= paper + 1e-6, "path length {ours} vs paper {paper}");
}

#[test]
fn unreachable_pose_is_an_error() {
    let m = Model::paper();
    let far = CartesianPose { xyz_m: [50.0, 0.0, 0.0], rpy_rad: [0.0, 0.0, 0.0] }.to_iso();
    assert!(solve_waypoints(&m, &[far], &Vec7::zeros(), &default_q2_ga()).is_err());
}

#[test]
fn pose_conversion_round_trips() {
    let p = CartesianPose { xyz_m: [3.9, 0.13, 0.21], rpy_rad: [0.3, -0.4, 1.1] };
    let q = CartesianPose::from_iso(&p.to_iso());
    for k in 0..3 {
        assert!((p.xyz_m[k] - q.xyz_m[k]).abs() < 1e-12 && (p.rpy_rad[k] - q.rpy_rad[k]).abs() < 1e-12);
    }
}
