//! The GA on problems with known optima, its determinism, and on the paper's waypoints.
use hydroarm_planning::ga::{self, Evaluation, GaConfig, Problem};
use hydroarm_planning::TimingProblem;

/// Shifted sphere: minimum 0 at `centre`.
struct Sphere {
    centre: Vec<f64>,
}

impl Problem for Sphere {
    fn dimension(&self) -> usize {
        self.centre.len()
    }
    fn bounds(&self) -> (Vec<f64>, Vec<f64>) {
        (vec![-5.0; self.centre.len()], vec![5.0; self.centre.len()])
    }
    fn evaluate(&self, x: &[f64]) -> Evaluation {
        Evaluation { objective: x.iter().zip(&self.centre).map(|(a, b)| (a - b).powi(2)).sum(), violation: 0.0 }
    }
}

/// Sphere centred at (1.3, -0.7, 2.1) with one constraint. `Axis`: x0 >= 1.5 (one gene per
/// constraint, the structure of the segment-time problem, where each limit bounds one t_k):
/// optimum (1.5, -0.7, 2.1), f* = 0.04. `Diagonal`: x0 + x2 >= 4: optimum at the projection
/// (1.6, -0.7, 2.4), f* = 0.18.
enum ConstrainedSphere {
    Axis,
    Diagonal,
}

impl Problem for ConstrainedSphere {
    fn dimension(&self) -> usize {
        3
    }
    fn bounds(&self) -> (Vec<f64>, Vec<f64>) {
        (vec![-5.0; 3], vec![5.0; 3])
    }
    fn evaluate(&self, x: &[f64]) -> Evaluation {
        let c = [1.3, -0.7, 2.1];
        let violation = match self {
            ConstrainedSphere::Axis => (1.5 - x[0]).max(0.0),
            ConstrainedSphere::Diagonal => (4.0 - x[0] - x[2]).max(0.0),
        };
        Evaluation { objective: x.iter().zip(&c).map(|(a, b)| (a - b).powi(2)).sum(), violation }
    }
}

#[test]
fn finds_the_minimum_of_a_shifted_sphere() {
    let p = Sphere { centre: vec![1.3, -0.7, 2.1, 4.2, -3.3] };
    let cfg = GaConfig { generations: 300, ..GaConfig::default() };
    let r = ga::run(&p, &cfg, |_| {}).unwrap();
    for (x, c) in r.best.iter().zip(&p.centre) {
        assert!((x - c).abs() < 1e-3, "{:?} vs {:?}", r.best, p.centre);
    }
    // History is monotone (elitism) and has one entry per generation plus the initial one.
    assert_eq!(r.history.len(), 301);
    assert!(r.history.windows(2).all(|w| w[1].best_objective <= w[0].best_objective));
}

#[test]
fn finds_a_constrained_optimum_on_the_boundary() {
    let r = ga::run(&ConstrainedSphere::Axis, &GaConfig::default(), |_| {}).unwrap();
    assert!(r.best_eval.feasible());
    let want = [1.5, -0.7, 2.1];
    for (x, c) in r.best.iter().zip(&want) {
        assert!((x - c).abs() < 1e-3, "{:?} vs {want:?}", r.best);
    }
    assert!(r.best_eval.objective - 0.04 < 1e-5, "f {}", r.best_eval.objective);
}

#[test]
fn approaches_an_oblique_constrained_optimum() {
    // Coordinate-wise operators cannot slide along an oblique active constraint: the GA gets
    // close (a few 1e-2), not exact. Documented limitation (planning/README.md).
    let r = ga::run(&ConstrainedSphere::Diagonal, &GaConfig::default(), |_| {}).unwrap();
    assert!(r.best_eval.feasible());
    let want = [1.6, -0.7, 2.4];
    for (x, c) in r.best.iter().zip(&want) {
        assert!((x - c).abs() < 5e-2, "{:?} vs {want:?}", r.best);
    }
    assert!(r.best_eval.objective - 0.18 < 1e-2, "f {}", r.best_eval.objective);
}

#[test]
fn same_seed_same_result_on_any_thread_count() {
    let p = TimingProblem::paper();
    let cfg = GaConfig { generations: 60, ..GaConfig::default() };
    let run_on = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| p.optimise(&cfg, |_| {}).unwrap())
    };
    let (a, b) = (run_on(1), run_on(2));
    assert_eq!(a.ga.best, b.ga.best);
    assert_eq!(a.ga.history, b.ga.history);
    let c = p.optimise(&GaConfig { seed: 99, ..cfg.clone() }, |_| {}).unwrap();
    assert_ne!(a.ga.best, c.ga.best, "a different seed should explore differently");
}

#[test]
fn paper_waypoints_plan_is_feasible_and_beats_the_published_times() {
    let p = TimingProblem::paper();
    let paper = p.evaluate_times_direct(&hydroarm_model::params::PAPER_SEGMENT_TIMES).unwrap();
    let r = p.optimise(&GaConfig { generations: 200, ..GaConfig::default() }, |_| {}).unwrap();
    assert!(r.best.limits.feasible(1e-9), "{:?}", r.best.limits);
    assert!(
        r.best.objectives.f <= paper.objectives.f,
        "GA f {} vs paper times f {}",
        r.best.objectives.f,
        paper.objectives.f
    );
    // No segment is faster than its limit-imposed minimum.
    for (t, tmin) in r.best.times.iter().zip(p.min_feasible_times()) {
        assert!(*t >= tmin * (1.0 - 1e-6), "{t} < {tmin}");
    }
}

struct BadBounds;
impl Problem for BadBounds {
    fn dimension(&self) -> usize {
        2
    }
    fn bounds(&self) -> (Vec<f64>, Vec<f64>) {
        (vec![0.0, 1.0], vec![1.0, 0.0])
    }
    fn evaluate(&self, _: &[f64]) -> Evaluation {
        Evaluation { objective: 0.0, violation: 0.0 }
    }
}

#[test]
fn bad_settings_are_errors() {
    assert!(ga::run(&BadBounds, &GaConfig::default(), |_| {}).is_err());
    let p = Sphere { centre: vec![0.0] };
    assert!(ga::run(&p, &GaConfig { pc: 1.5, ..GaConfig::default() }, |_| {}).is_err());
    // Tiny settings still run (population raised to 4, 0 generations).
    let r = ga::run(&p, &GaConfig { population: 1, generations: 0, ..GaConfig::default() }, |_| {}).unwrap();
    assert_eq!(r.history.len(), 1);
}
