//! Table 2 limits: the exact checker agrees with dense sampling, and a returned plan never
//! violates them.
use hydroarm_model::params::{paper_waypoints, JointLimits};
use hydroarm_model::trajectory::Trajectory;
use hydroarm_model::{Model, N};
use hydroarm_planning::constraints::{self, min_rest_to_rest_time};
use hydroarm_planning::{GaConfig, TimingProblem};

/// Largest ratio |x| / limit over a 0.5 ms grid (and the segment ends), per quantity, and the
/// largest range excess (rad).
fn sampled(tr: &Trajectory, lim: &JointLimits) -> (f64, [f64; 3]) {
    let (mut range, mut r) = (0.0f64, [0.0f64; 3]);
    let n = (tr.duration() / 5e-4).ceil() as usize;
    let times = (0..=n).map(|i| tr.duration() * i as f64 / n as f64).chain(tr.breaks.iter().copied());
    for t in times {
        let s = tr.sample(t);
        for j in 0..N {
            range = range.max(lim.q_min[j] - s.q[j]).max(s.q[j] - lim.q_max[j]);
            r[0] = r[0].max(s.dq[j].abs() / lim.dq_max[j]);
            r[1] = r[1].max(s.ddq[j].abs() / lim.ddq_max[j]);
            r[2] = r[2].max(s.dddq[j].abs() / lim.dddq_max[j]);
        }
    }
    (range, r)
}

#[test]
fn returned_plan_never_violates_table_2_by_dense_sampling() {
    let p = TimingProblem::paper();
    let r = p.optimise(&GaConfig { generations: 150, ..GaConfig::default() }, |_| {}).unwrap();
    let tr = Trajectory::through_waypoints(&p.waypoints, &r.best.times).unwrap();
    let (range, ratio) = sampled(&tr, &p.model.limits);
    assert!(range <= 0.0, "range excess {range} rad");
    for (k, x) in ratio.iter().enumerate() {
        assert!(*x <= 1.0 + 1e-9, "quantity {k}: {x} of the limit (times {:?})", r.best.times);
    }
    // The optimum presses against the jerk limit (the binding constraint on this path).
    assert!(ratio[2] > 0.99, "jerk use {}", ratio[2]);
}

#[test]
fn exact_checker_agrees_with_sampling_and_flags_too_fast_plans() {
    let m = Model::paper();
    let w = paper_waypoints();
    for times in [[1.82, 1.78, 2.20, 2.12, 1.92, 1.69, 2.34], [0.6; 7], [1.0, 3.0, 0.8, 2.0, 1.5, 0.4, 2.2]] {
        let tr = Trajectory::through_waypoints(&w, &times).unwrap();
        let exact = constraints::usage(tr.segments.iter(), &m.limits);
        let (_, s) = sampled(&tr, &m.limits);
        // Exact peaks are >= sampled peaks and within the grid's resolution of them.
        for (e, x) in [exact.velocity_ratio, exact.acceleration_ratio, exact.jerk_ratio].iter().zip(s) {
            assert!(*e >= x - 1e-12 && *e - x < 1e-4 * e.max(1.0), "{times:?}: exact {e} sampled {x}");
        }
        assert_eq!(exact.feasible(0.0), s.iter().all(|x| *x <= 1.0), "{times:?}");
    }
    let tr = Trajectory::through_waypoints(&w, &[0.6; 7]).unwrap();
    assert!(!constraints::usage(tr.segments.iter(), &m.limits).feasible(0.0));
}

#[test]
fn joint_range_excursion_is_detected() {
    let m = Model::paper();
    let mut w = paper_waypoints().to_vec();
    w[3][1] = -0.5; // joint 2 range is (-1.55, -0.87)
    let tr = Trajectory::through_waypoints(&w, &[2.5; 7]).unwrap();
    let u = constraints::usage(tr.segments.iter(), &m.limits);
    assert!((u.range_excess_rad - 0.37).abs() < 1e-9, "{u:?}");
    let p = TimingProblem::new(m, w, Default::default(), Default::default(), (0.3, 6.0)).unwrap();
    assert!(!p.evaluate_times(&[2.5; 7]).unwrap().limits.feasible(0.0));
}

#[test]
fn minimum_rest_to_rest_time_is_tight() {
    let m = Model::paper();
    let w = paper_waypoints();
    for (a, j) in [(0.1745, 0), (0.35, 3), (1.5, 4)] {
        let t = min_rest_to_rest_time(a, j, &m.limits);
        let mut w2 = [w[0], w[0]];
        w2[1][j] += a;
        let at = |t: f64| {
            let tr = Trajectory::through_waypoints(&w2, &[t]).unwrap();
            constraints::usage(tr.segments.iter(), &m.limits)
        };
        let u = at(t);
        let worst = u.velocity_ratio.max(u.acceleration_ratio).max(u.jerk_ratio);
        assert!((worst - 1.0).abs() < 1e-9, "joint {j}: {u:?}");
        assert!(!at(t * 0.999).feasible(0.0));
    }
}
