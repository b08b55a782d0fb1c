//! Kinematics and inverse kinematics against the paper and against themselves.

use hydroarm_model::ik;
use hydroarm_model::kinematics::{self, jacobian, tool_pose, wrap_angle};
use hydroarm_model::params::{paper_waypoints, PAPER_WAYPOINT1_TOOL_MM};
use hydroarm_model::{Iso3, Model, ModelError, Vec3, Vec7, N};
use nalgebra::{Translation3, UnitQuaternion};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

/// Rotation from Z-Y-X roll, pitch, yaw (rad), the inverse of `kinematics::rpy`.
fn rotation_from_rpy(roll: f64, pitch: f64, yaw: f64) -> UnitQuaternion<f64> {
    UnitQuaternion::from_axis_angle(&Vec3::z_axis(), yaw)
        * UnitQuaternion::from_axis_angle(&Vec3::y_axis(), pitch)
        * UnitQuaternion::from_axis_angle(&Vec3::x_axis(), roll)
}

/// Rotation from the paper's `[alpha, beta, delta]` (rad), the inverse of
/// `kinematics::paper_pose_angles`:
/// `RotX(delta) RotY(beta + pi) RotZ(alpha)`.
fn rotation_from_paper_angles(alpha: f64, beta: f64, delta: f64) -> UnitQuaternion<f64> {
    UnitQuaternion::from_axis_angle(&Vec3::x_axis(), delta)
        * UnitQuaternion::from_axis_angle(&Vec3::y_axis(), beta + core::f64::consts::PI)
        * UnitQuaternion::from_axis_angle(&Vec3::z_axis(), alpha)
}

/// Position (m) and rotation (rad) error of `tool_pose(q)` against `target`.
fn pose_error(model: &Model, q: &Vec7, target: &Iso3) -> (f64, f64) {
    let t = kinematics::tool_pose(model, q);
    let dp = (t.translation.vector - target.translation.vector).norm();
    let dr = (t.rotation * target.rotation.inverse()).angle();
    (dp, dr)
}

fn random_q(m: &Model, rng: &mut StdRng) -> Vec7 {
    Vec7::from_fn(|i, _| rng.gen_range(m.limits.q_min[i]..m.limits.q_max[i]))
}

fn max_wrapped_diff(a: &Vec7, b: &Vec7) -> f64 {
    (0..N).map(|i| wrap_angle(a[i] - b[i]).abs()).fold(0.0, f64::max)
}

#[test]
fn fk_waypoint1_within_half_mm_of_paper() {
    let m = Model::paper();
    let p = tool_pose(&m, &paper_waypoints()[0]).translation.vector * 1e3;
    for k in 0..3 {
        assert!(
            (p[k] - PAPER_WAYPOINT1_TOOL_MM[k]).abs() < 0.5,
            "axis {k}: {} mm vs paper {} mm",
            p[k],
            PAPER_WAYPOINT1_TOOL_MM[k]
        );
    }
}

#[test]
fn paper_angles_of_waypoint1_match_table3() {
    // Table 3, waypoint 1: alpha = -96.933, beta = -145.6, delta = -167.85 (degrees).
    let m = Model::paper();
    let pose = tool_pose(&m, &paper_waypoints()[0]);
    let got = kinematics::paper_pose_angles(&pose).map(f64::to_degrees);
    let want = [-96.933, -145.6, -167.85];
    for k in 0..3 {
        assert!((got[k] - want[k]).abs() < 0.05, "angle {k}: {} deg vs {} deg", got[k], want[k]);
    }
    // and the angles rebuild the rotation
    let r = rotation_from_paper_angles(got[0].to_radians(), got[1].to_radians(), got[2].to_radians());
    assert!((r * pose.rotation.inverse()).angle() < 1e-12);
}

#[test]
fn rpy_round_trip() {
    let mut rng = StdRng::seed_from_u64(7);
    for _ in 0..1000 {
        let (r, p, y) = (rng.gen_range(-3.1..3.1), rng.gen_range(-1.5..1.5), rng.gen_range(-3.1..3.1));
        let pose = Iso3::from_parts(Translation3::identity(), rotation_from_rpy(r, p, y));
        let got = kinematics::rpy(&pose);
        let want = [r, p, y];
        for k in 0..3 {
            assert!((got[k] - want[k]).abs() < 1e-9, "{got:?} vs {want:?}");
        }
        // rpy is the Z-Y-X convention: the yaw-only rotation has only yaw
        let yaw_only = Iso3::from_parts(Translation3::identity(), UnitQuaternion::from_axis_angle(&Vec3::z_axis(), y));
        let g = kinematics::rpy(&yaw_only);
        assert!(g[0].abs() < 1e-12 && g[1].abs() < 1e-12 && (g[2] - y).abs() < 1e-12);
    }
}

#[test]
fn ik_round_trip_1000_random_configurations() {
    let m = Model::paper();
    let mut rng = StdRng::seed_from_u64(2026);
    let mut branch_counts = [0usize; 9];
    for trial in 0..2000 {
        let q = random_q(&m, &mut rng);
        let target = tool_pose(&m, &q);
        let branches = ik::solve_all(&m, &target, q[1]).expect("reachable by construction");
        branch_counts[branches.len()] += 1;
        let best = branches.iter().map(|b| max_wrapped_diff(b, &q)).fold(f64::INFINITY, f64::min);
        assert!(best < 1e-9, "trial {trial}: no branch reproduces q = {q:?} (best {best:e} rad)");
        for b in &branches {
            let (dp, dr) = pose_error(&m, b, &target);
            assert!(dp < 1e-9 && dr < 1e-9, "trial {trial}: branch {b:?} misses pose by {dp:e} m, {dr:e} rad");
            assert!((b[1] - q[1]).abs() < 1e-15, "q2 must be the given one");
        }
        // select with q_ref = q must return q itself (it is feasible and at distance 0)
        let s = ik::select(&m, &branches, &q).unwrap();
        assert!(max_wrapped_diff(&s, &q) < 1e-9);
        let s2 = ik::solve(&m, &target, q[1], &q).unwrap();
        assert_eq!(s, s2);
    }
    // branches come in elbow pairs; with q2 fixed the wrist flip (which moves joint 5 by
    // 2 |(a5, d6)| = 0.49 m) and the shoulder flip are often out of reach
    assert_eq!(branch_counts.iter().sum::<usize>(), 2000);
    assert!(branch_counts[1] + branch_counts[3] + branch_counts[5] + branch_counts[7] == 0, "{branch_counts:?}");
    assert!(branch_counts[4] > 0, "{branch_counts:?}");
}

#[test]
fn ik_finds_all_eight_branches_of_a_folded_arm() {
    // Folded configurations (anywhere in joint space) put the wrist near the base, where both
    // shoulder solutions, both wrist flips and both elbows reach it.
    let m = Model::paper();
    let mut rng = StdRng::seed_from_u64(8);
    let mut eight = 0;
    for _ in 0..20000 {
        let q = Vec7::from_fn(|_, _| rng.gen_range(-3.1..3.1));
        let target = tool_pose(&m, &q);
        let branches = ik::solve_all(&m, &target, q[1]).unwrap();
        let best = branches.iter().map(|b| max_wrapped_diff(b, &q)).fold(f64::INFINITY, f64::min);
        assert!(best < 1e-9, "q = {q:?}: best {best:e} rad");
        for b in &branches {
            let (dp, dr) = pose_error(&m, b, &target);
            assert!(dp < 1e-9 && dr < 1e-9, "{dp:e} m {dr:e} rad");
        }
        if branches.len() == 8 {
            // all distinct
            for i in 0..8 {
                for j in 0..i {
                    assert!(max_wrapped_diff(&branches[i], &branches[j]) > 1e-6);
                }
            }
            eight += 1;
        }
    }
    assert!(eight > 0, "no configuration with 8 branches");
}

#[test]
fn select_prefers_nearest_feasible_branch() {
    let m = Model::paper();
    let q = paper_waypoints()[0];
    let target = tool_pose(&m, &q);
    let branches = ik::solve_all(&m, &target, q[1]).unwrap();
    let s = ik::select(&m, &branches, &q).unwrap();
    assert!(max_wrapped_diff(&s, &q) < 1e-9);
    // a branch outside the limits alone is rejected
    let mut bad = q;
    bad[5] = -q[5];
    assert_eq!(ik::select(&m, &[bad], &q), Err(ModelError::NoFeasibleBranch));
    // nearest of two feasible candidates
    let mut near = q;
    near[0] += 0.01;
    let mut far = q;
    far[0] += 0.5;
    assert_eq!(ik::select(&m, &[far, near], &q).unwrap(), near);
    // non-finite q_ref
    let mut nan = q;
    nan[3] = f64::NAN;
    assert!(matches!(ik::select(&m, &branches, &nan), Err(ModelError::NonFinite { .. })));
}

#[test]
fn jacobian_matches_central_differences_of_fk() {
    let m = Model::paper();
    let mut rng = StdRng::seed_from_u64(11);
    let h = 1e-6;
    for _ in 0..200 {
        // wider than the limits: the Jacobian is geometric, valid everywhere
        let q = Vec7::from_fn(|_, _| rng.gen_range(-3.0..3.0));
        let j = jacobian(&m, &q);
        for i in 0..N {
            let mut qp = q;
            let mut qm = q;
            qp[i] += h;
            qm[i] -= h;
            let (tp, tm) = (tool_pose(&m, &qp), tool_pose(&m, &qm));
            let v = (tp.translation.vector - tm.translation.vector) / (2.0 * h);
            let w = (tp.rotation * tm.rotation.inverse()).scaled_axis() / (2.0 * h);
            for k in 0..3 {
                assert!((j[(k, i)] - v[k]).abs() < 1e-6, "linear ({k},{i}): {} vs {}", j[(k, i)], v[k]);
                assert!((j[(3 + k, i)] - w[k]).abs() < 1e-6, "angular ({k},{i}): {} vs {}", j[(3 + k, i)], w[k]);
            }
        }
    }
}

#[test]
fn manipulability_is_sqrt_det_jjt_and_zero_at_singularity() {
    let m = Model::paper();
    let q = paper_waypoints()[0];
    let j = jacobian(&m, &q);
    // sqrt(det(J J^T)) = product of the singular values
    let prod: f64 = j.transpose().singular_values().iter().product();
    let w = kinematics::manipulability(&m, &q);
    assert!(w > 1e-3, "waypoint 1 is not singular: {w}");
    assert!((w - prod).abs() < 1e-9 * prod.max(1.0), "{w} vs {prod}");
    let mut qs = q;
    qs[5] = 0.0; // wrist singularity: joint 7 parallel to joints 2..5
    let ws = kinematics::manipulability(&m, &qs);
    assert!(ws < 1e-6 * w, "singular: {ws:e}, regular: {w:e}");
}

#[test]
fn singular_configurations_are_reported() {
    let m = Model::paper();
    let tol = kinematics::SINGULAR_TOL;
    assert!(kinematics::jacobian_checked(&m, &paper_waypoints()[0], tol).is_ok());
    // wrist singularity q6 = 0
    let mut q = paper_waypoints()[0];
    q[5] = 0.0;
    match kinematics::jacobian_checked(&m, &q, tol) {
        Err(ModelError::SingularJacobian { sigma_min }) => assert!(sigma_min < tol),
        other => panic!("expected SingularJacobian, got {other:?}"),
    }
    // stretched elbow q3 = q4 = 0: origins 2..5 collinear
    let mut q = paper_waypoints()[0];
    q[2] = 0.0;
    q[3] = 0.0;
    assert!(matches!(kinematics::jacobian_checked(&m, &q, tol), Err(ModelError::SingularJacobian { .. })));
    let mut nan = q;
    nan[0] = f64::NAN;
    assert!(matches!(kinematics::jacobian_checked(&m, &nan, tol), Err(ModelError::NonFinite { .. })));
}

#[test]
fn unreachable_and_non_finite_targets_are_errors() {
    let m = Model::paper();
    let far = Iso3::from_parts(Translation3::new(10.0, 0.0, 1.0), UnitQuaternion::identity());
    assert!(matches!(ik::solve_all(&m, &far, -1.2), Err(ModelError::Unreachable { .. })));
    assert!(matches!(ik::solve_redundant(&m, &far, &paper_waypoints()[0]), Err(ModelError::Unreachable { .. })));
    let nan = Iso3::from_parts(Translation3::new(f64::NAN, 0.0, 1.0), UnitQuaternion::identity());
    assert!(matches!(ik::solve_all(&m, &nan, -1.2), Err(ModelError::NonFinite { .. })));
    let ok = tool_pose(&m, &paper_waypoints()[0]);
    assert!(matches!(ik::solve_all(&m, &ok, f64::INFINITY), Err(ModelError::NonFinite { .. })));
    // random far-away targets never panic and never give NaN
    let mut rng = StdRng::seed_from_u64(5);
    for _ in 0..2000 {
        let p = Vec3::new(rng.gen_range(-6.0..6.0), rng.gen_range(-6.0..6.0), rng.gen_range(-6.0..6.0));
        let r = UnitQuaternion::from_scaled_axis(Vec3::new(
            rng.gen_range(-3.0..3.0),
            rng.gen_range(-3.0..3.0),
            rng.gen_range(-3.0..3.0),
        ));
        let t = Iso3::from_parts(Translation3::from(p), r);
        match ik::solve_all(&m, &t, rng.gen_range(-1.55..-0.87)) {
            Ok(bs) => {
                for b in bs {
                    assert!(b.iter().all(|x| x.is_finite()));
                    let (dp, dr) = pose_error(&m, &b, &t);
                    assert!(dp < 1e-9 && dr < 1e-9, "{dp:e} {dr:e}");
                }
            }
            Err(ModelError::Unreachable { .. }) => {}
            Err(e) => panic!("unexpected {e:?}"),
        }
    }
}

#[test]
fn solve_redundant_recovers_when_given_q2_is_infeasible() {
    let m = Model::paper();
    let mut rng = StdRng::seed_from_u64(99);
    let mut recovered = 0;
    for _ in 0..400 {
        let q = random_q(&m, &mut rng);
        let target = tool_pose(&m, &q);
        // a q2 far from the true one, at the other end of its range
        let mid = 0.5 * (m.limits.q_min[1] + m.limits.q_max[1]);
        let q2_bad = if q[1] > mid { m.limits.q_min[1] } else { m.limits.q_max[1] };
        let mut q_ref = q;
        q_ref[1] = q2_bad;
        if ik::solve(&m, &target, q2_bad, &q_ref).is_ok() {
            continue; // that q2 happens to be feasible: not the case under test
        }
        let sol = ik::solve_redundant(&m, &target, &q_ref).expect("q itself is a feasible solution");
        let (dp, dr) = pose_error(&m, &sol, &target);
        assert!(dp < 1e-9 && dr < 1e-9, "{dp:e} m {dr:e} rad");
        for i in 0..N {
            assert!(sol[i] >= m.limits.q_min[i] - 1e-12 && sol[i] <= m.limits.q_max[i] + 1e-12);
        }
        // a solution at least as close to q_ref as the true configuration (up to the scan)
        assert!(ik::joint_distance(&sol, &q_ref) <= ik::joint_distance(&q, &q_ref) + 1e-6);
        recovered += 1;
        if recovered >= 20 {
            break;
        }
    }
    assert!(recovered >= 20, "only {recovered} cases with an infeasible q2 found");
}

#[test]
fn solve_redundant_keeps_a_feasible_q2() {
    let m = Model::paper();
    for q in paper_waypoints() {
        let target = tool_pose(&m, &q);
        let sol = ik::solve_redundant(&m, &target, &q).unwrap();
        assert!(max_wrapped_diff(&sol, &q) < 1e-9, "{sol:?} vs {q:?}");
    }
}

#[test]
fn jacobian_checked_agrees_with_svd_threshold() {
    let m = Model::paper();
    let mut rng = StdRng::seed_from_u64(3);
    for _ in 0..300 {
        let q = Vec7::from_fn(|_, _| rng.gen_range(-3.0..3.0));
        let s = kinematics::sigma_min(&jacobian(&m, &q));
        if s < 1e-5 {
            continue;
        }
        assert!(kinematics::jacobian_checked(&m, &q, s * 0.999).is_ok(), "sigma_min {s}");
        match kinematics::jacobian_checked(&m, &q, s * 1.001) {
            Err(ModelError::SingularJacobian { sigma_min }) => {
                assert!((sigma_min - s).abs() < 1e-12 * s.max(1.0))
            }
            other => panic!("sigma_min {s}: expected SingularJacobian, got {other:?}"),
        }
    }
}

fn assert_branches_reproduce(m: &Model, q: &Vec7, what: &str) -> usize {
    let target = tool_pose(m, q);
    let branches = ik::solve_all(m, &target, q[1]).unwrap_or_else(|e| panic!("{what}: {e}"));
    for b in &branches {
        let (dp, dr) = pose_error(m, b, &target);
        assert!(dp < 1e-9 && dr < 1e-9, "{what}: branch {b:?} misses by {dp:e} m {dr:e} rad");
    }
    branches.len()
}

#[test]
fn ik_degenerate_configurations_still_reproduce_the_pose() {
    let m = Model::paper();
    let base = paper_waypoints()[2];
    // wrist singularity s6 = 0 (q7 is set to 0, only th - q7 is defined)
    for q6 in [0.0, core::f64::consts::PI] {
        let mut q = base;
        q[5] = q6;
        q[6] = 0.7;
        assert_branches_reproduce(&m, &q, "wrist singular");
    }
    // stretched and folded elbow s4 = 0: a single elbow branch
    for q4 in [0.0, core::f64::consts::PI] {
        let mut q = base;
        q[3] = q4;
        let n = assert_branches_reproduce(&m, &q, "elbow singular");
        assert!(n >= 1);
    }
    // shoulder singularity: wrist centre (origin of {6}) on the Z0 axis, q1 free
    let mut q = Vec7::from([0.0, -1.2217, 2.6, 1.6, 0.0, 1.7, 0.3]);
    let x6 = |q5: f64, q: &Vec7| {
        let mut qq = *q;
        qq[4] = q5;
        kinematics::frames(&m, &qq)[5].translation.vector.x
    };
    let (mut lo, mut hi) = (-3.1, 3.1);
    let mut found = false;
    for k in 0..62 {
        let (a, b) = (-3.1 + 0.1 * k as f64, -3.0 + 0.1 * k as f64);
        if x6(a, &q).signum() != x6(b, &q).signum() {
            (lo, hi) = (a, b);
            found = true;
            break;
        }
    }
    assert!(found, "no q5 puts the wrist centre on Z0");
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if x6(mid, &q).signum() == x6(lo, &q).signum() {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    q[4] = 0.5 * (lo + hi);
    let w = kinematics::frames(&m, &q)[5].translation.vector;
    assert!(w.x.hypot(w.y) < 1e-12, "wrist centre {w:?}");
    assert_branches_reproduce(&m, &q, "shoulder singular");
}

#[test]
fn ik_of_table3_pose1_gives_table5_column1() {
    // Table 3, waypoint 1: position (mm) and (alpha, beta, delta) (deg), q2 from Table 5.
    let m = Model::paper();
    let d = |x: f64| x.to_radians();
    let target = Iso3::from_parts(
        Translation3::new(3.94213, 0.13197, 0.211427),
        rotation_from_paper_angles(d(-96.933), d(-145.6), d(-167.85)),
    );
    let want = paper_waypoints()[0];
    let q = ik::solve(&m, &target, want[1], &want).unwrap();
    let err = max_wrapped_diff(&q, &want);
    eprintln!("IK of Table 3 pose 1: {q:?}, max deviation from Table 5 {err:e} rad");
    assert!(err < 1e-3, "{q:?} vs {want:?}: {err:e} rad");
}

#[test]
fn dh_transform_is_the_product_of_its_four_factors() {
    // T(i-1,i) = RotX(alpha) TransX(a) RotZ(q) TransZ(d), built factor by factor.
    let mut rng = StdRng::seed_from_u64(1);
    let table = hydroarm_model::params::paper_dh();
    for t in 0..1000 {
        let row = if t < 700 {
            table[t % N] // exact alpha = 0 and +-pi/2 rows (fast path)
        } else {
            hydroarm_model::params::DhRow {
                alpha_prev: rng.gen_range(-3.2..3.2),
                a_prev: rng.gen_range(-2.0..2.0),
                d: rng.gen_range(-2.0..2.0),
            }
        };
        let q = rng.gen_range(-7.0..7.0);
        let f = |t: Translation3<f64>, r: UnitQuaternion<f64>| Iso3::from_parts(t, r);
        let want = f(Translation3::identity(), UnitQuaternion::from_axis_angle(&Vec3::x_axis(), row.alpha_prev))
            * f(Translation3::new(row.a_prev, 0.0, 0.0), UnitQuaternion::identity())
            * f(Translation3::identity(), UnitQuaternion::from_axis_angle(&Vec3::z_axis(), q))
            * f(Translation3::new(0.0, 0.0, row.d), UnitQuaternion::identity());
        let got = kinematics::dh_transform(&row, q);
        assert!((got.translation.vector - want.translation.vector).norm() < 1e-14);
        assert!((got.rotation * want.rotation.inverse()).angle() < 1e-14);
        assert!((got.rotation.norm() - 1.0).abs() < 1e-15);
    }
}
