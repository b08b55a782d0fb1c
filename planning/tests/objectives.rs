//! S1..S4 on hand-checkable cases: one segment, one joint moving, against the closed-form
//! integrals of the rest-to-rest septic `s(u) = 35u^4 - 84u^5 + 70u^6 - 20u^7`:
//! `s'' = 420 u^2 (1-u)^2 (1-2u)`, `s''' = 840 v (1 - 5v)` with `v = u(1-u)`, hence
//! `int |s''| = 2 s'(1/2) = 35/8`, `int |s'''| = 4 max s'' = 67.2/sqrt(5)`,
//! `int s''^2 = 420^2 (B(5,5) - 4 B(6,6)) = 280/11`, `int s'''^2 = 840^2/630 = 1120`.
use hydroarm_model::kinematics::jacobian;
use hydroarm_model::params::paper_waypoints;
use hydroarm_model::trajectory::Trajectory;
use hydroarm_model::{Model, Vec7};
use hydroarm_planning::objectives::{evaluate, Definitions, Measure, SingularityMeasure, Weights};
use hydroarm_planning::TimingProblem;

fn one_joint(joint: usize, a: f64, t: f64) -> (Vec<Vec7>, Trajectory) {
    let q0 = paper_waypoints()[0];
    let mut q1 = q0;
    q1[joint] += a;
    let w = vec![q0, q1];
    let tr = Trajectory::through_waypoints(&w, &[t]).unwrap();
    (w, tr)
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(1e-300)
}

#[test]
fn mean_abs_jerk_and_acceleration_match_closed_form() {
    let m = Model::paper();
    for (a, t) in [(0.5, 2.0), (-0.3, 1.3), (0.17, 2.5)] {
        let (_, tr) = one_joint(0, a, t);
        let d = Definitions { jerk: Measure::MeanAbs, accel: Measure::MeanAbs, ..Definitions::default() };
        let o = evaluate(&m, &tr, &d, &Weights::default());
        let s2 = a.abs() * 67.2 / 5f64.sqrt() / t.powi(2) / t;
        let s3 = a.abs() * 35.0 / 8.0 / t / t;
        assert!(rel(o.s1, t) < 1e-15);
        assert!(rel(o.s2, s2) < 1e-10, "S2 {} vs {}", o.s2, s2);
        assert!(rel(o.s3, s3) < 1e-10, "S3 {} vs {}", o.s3, s3);
    }
}

#[test]
fn squared_readings_match_closed_form() {
    let m = Model::paper();
    let (a, t) = (0.4, 1.7);
    let (_, tr) = one_joint(3, a, t);
    let int_j2 = a * a * 1120.0 / t.powi(5);
    let int_a2 = a * a * (280.0 / 11.0) / t.powi(3);
    let cases = [
        (Measure::MeanSquare, int_j2 / t, int_a2 / t),
        (Measure::RmsSum, (int_j2 / t).sqrt(), (int_a2 / t).sqrt()),
        (Measure::RmsNorm, (int_j2 / t).sqrt(), (int_a2 / t).sqrt()),
    ];
    for (meas, s2, s3) in cases {
        let d = Definitions { jerk: meas, accel: meas, ..Definitions::default() };
        let o = evaluate(&m, &tr, &d, &Weights::default());
        assert!(rel(o.s2, s2) < 1e-10, "{meas:?} S2 {} vs {}", o.s2, s2);
        assert!(rel(o.s3, s3) < 1e-10, "{meas:?} S3 {} vs {}", o.s3, s3);
    }
}

#[test]
fn s4_is_constant_when_only_the_base_joint_moves() {
    // A base rotation leaves det(J J^T) unchanged, so the time average is its value at q0.
    let m = Model::paper();
    let (w, tr) = one_joint(0, 0.8, 2.0);
    let j = jacobian(&m, &w[0]);
    let det = (j * j.transpose()).determinant();
    for (sm, val) in [(SingularityMeasure::SqrtDet, det.sqrt()), (SingularityMeasure::Det, det)] {
        let d = Definitions { singularity: sm, ..Definitions::default() };
        let o = evaluate(&m, &tr, &d, &Weights::default());
        assert!(rel(o.s4, 1.0 / val.max(0.01)) < 1e-10, "{sm:?}: {} vs {}", o.s4, 1.0 / val);
    }
    // The threshold u caps S4 at 1/u.
    let d = Definitions { u: 1e6, ..Definitions::default() };
    assert!(rel(evaluate(&m, &tr, &d, &Weights::default()).s4, 1e-6) < 1e-15);
}

#[test]
fn weighted_sum_is_eq_29() {
    let m = Model::paper();
    let (_, tr) = one_joint(2, 0.2, 1.5);
    let w = Weights([0.1, 0.2, 0.3, 0.4]);
    let o = evaluate(&m, &tr, &Definitions::default(), &w);
    assert!(rel(o.f, 0.1 * o.s1 + 0.2 * o.s2 + 0.3 * o.s3 + 0.4 * o.s4) < 1e-14);
}

#[test]
fn fast_evaluation_equals_direct_evaluation() {
    let p = TimingProblem::paper();
    for times in [[1.82, 1.78, 2.20, 2.12, 1.92, 1.69, 2.34], [2.5; 7], [0.7, 3.1, 1.1, 4.0, 2.2, 0.9, 5.5]] {
        let a = p.evaluate_times(&times).unwrap();
        let b = p.evaluate_times_direct(&times).unwrap();
        let (x, y) = (a.objectives, b.objectives);
        for (u, v) in [(x.s1, y.s1), (x.s2, y.s2), (x.s3, y.s3), (x.s4, y.s4), (x.f, y.f)] {
            assert!(rel(u, v) < 1e-9, "{times:?}: {u} vs {v}");
        }
        let (la, lb) = (a.limits, b.limits);
        for (u, v) in [
            (la.velocity_ratio, lb.velocity_ratio),
            (la.acceleration_ratio, lb.acceleration_ratio),
            (la.jerk_ratio, lb.jerk_ratio),
        ] {
            assert!(rel(u, v) < 1e-9, "{times:?}: {u} vs {v}");
        }
        assert_eq!(la.violation > 0.0, lb.violation > 1e-12, "{times:?}");
    }
}

#[test]
fn bad_input_is_an_error_not_a_panic() {
    let p = TimingProblem::paper();
    assert!(p.evaluate_times(&[1.0; 6]).is_err());
    assert!(p.evaluate_times(&[1.0, 1.0, 1.0, 0.0, 1.0, 1.0, 1.0]).is_err());
    assert!(p.evaluate_times(&[1.0, 1.0, f64::NAN, 1.0, 1.0, 1.0, 1.0]).is_err());
}
