//! Real-coded genetic algorithm (Fig. 8 of the paper: initialise, evaluate, select, cross,
//! mutate, repeat for a fixed number of generations).
//!
//! Operators (the paper names none; these are documented choices):
//! - **Constraint handling**: Deb's feasibility rule. A feasible individual beats an
//!   infeasible one; two feasible ones compare by objective; two infeasible ones by total
//!   constraint violation. No penalty weight to tune.
//! - **Selection**: binary tournament under that rule.
//! - **Crossover**: simulated binary crossover (SBX, distribution index `eta_c`), applied to a
//!   pair with probability `pc` (paper: 0.9), per gene with probability 1/2, bounded.
//! - **Mutation**: non-uniform mutation (Michalewicz), per gene with probability `pm`
//!   (paper: 0.1); the step shrinks as `1 - r^((1 - g/G)^b)` so the late search is local.
//! - **Elitism**: the `elite` best individuals pass unchanged.
//!
//! Determinism: every random draw happens on the calling thread from one `ChaCha8Rng` seeded
//! with `seed`; only the (pure) fitness evaluations run in parallel (rayon), and their results
//! are collected in population order. The same seed gives the same run on any thread count.

use hydroarm_model::ModelError;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// Fitness of one candidate: objective to minimise and constraint violation (0 = feasible).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Evaluation {
    pub objective: f64,
    pub violation: f64,
}

impl Evaluation {
    pub fn feasible(&self) -> bool {
        self.violation <= 0.0
    }

    /// Deb's rule: is `self` strictly better than `other`?
    pub fn better_than(&self, other: &Evaluation) -> bool {
        match (self.feasible(), other.feasible()) {
            (true, false) => true,
            (false, true) => false,
            (true, true) => self.objective < other.objective,
            (false, false) => self.violation < other.violation,
        }
    }

    /// A non-finite evaluation is treated as maximally infeasible.
    fn sanitised(self) -> Self {
        if self.objective.is_finite() && self.violation.is_finite() {
            self
        } else {
            Evaluation { objective: f64::INFINITY, violation: f64::MAX }
        }
    }
}

/// An optimisation problem over a box: genes `x[i]` in `[lower[i], upper[i]]`.
pub trait Problem: Sync {
    fn dimension(&self) -> usize;
    fn bounds(&self) -> (Vec<f64>, Vec<f64>);
    fn evaluate(&self, x: &[f64]) -> Evaluation;
}

/// GA settings; `Default` gives the paper's 500 generations, Pc 0.9, Pm 0.1.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GaConfig {
    pub population: usize,
    pub generations: usize,
    /// Crossover probability per pair.
    pub pc: f64,
    /// Mutation probability per gene.
    pub pm: f64,
    /// SBX distribution index.
    pub eta_c: f64,
    /// Non-uniform mutation shape exponent b.
    pub mutation_b: f64,
    /// Number of elite individuals copied unchanged.
    pub elite: usize,
    pub seed: u64,
    /// Optional individuals placed in the initial population (clamped to the bounds).
    pub initial: Vec<Vec<f64>>,
}

impl Default for GaConfig {
    fn default() -> Self {
        GaConfig {
            population: 60,
            generations: 500,
            pc: 0.9,
            pm: 0.1,
            eta_c: 15.0,
            mutation_b: 3.0,
            elite: 2,
            seed: 7,
            initial: Vec::new(),
        }
    }
}

/// Statistics of one generation (after evaluation).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct GenerationStats {
    pub generation: usize,
    /// Best individual so far (Deb's rule).
    pub best_objective: f64,
    pub best_violation: f64,
    /// Mean objective of the feasible individuals of this generation (NaN if none).
    pub mean_feasible_objective: f64,
    /// Fraction of this generation that is feasible.
    pub feasible_fraction: f64,
}

/// Result of a run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GaResult {
    pub best: Vec<f64>,
    pub best_eval: Evaluation,
    /// One entry per generation, generation 0 = initial population.
    pub history: Vec<GenerationStats>,
    pub evaluations: usize,
}

fn evaluate_all<P: Problem>(p: &P, pop: &[Vec<f64>]) -> Vec<Evaluation> {
    pop.par_iter().map(|x| p.evaluate(x).sanitised()).collect()
}

fn best_index(evals: &[Evaluation]) -> usize {
    let mut b = 0;
    for i in 1..evals.len() {
        if evals[i].better_than(&evals[b]) {
            b = i;
        }
    }
    b
}

fn tournament(rng: &mut ChaCha8Rng, evals: &[Evaluation]) -> usize {
    let a = rng.gen_range(0..evals.len());
    let b = rng.gen_range(0..evals.len());
    if evals[b].better_than(&evals[a]) {
        b
    } else {
        a
    }
}

/// Simulated binary crossover of one gene pair, bounded to [lo, hi] (Deb & Agrawal 1995).
fn sbx(rng: &mut ChaCha8Rng, x1: f64, x2: f64, lo: f64, hi: f64, eta: f64) -> (f64, f64) {
    if (x1 - x2).abs() < 1e-14 || hi <= lo {
        return (x1, x2);
    }
    let (y1, y2) = if x1 < x2 { (x1, x2) } else { (x2, x1) };
    let r: f64 = rng.gen();
    let child = |beta: f64| {
        let alpha = 2.0 - beta.powf(-(eta + 1.0));
        if r <= 1.0 / alpha {
            (r * alpha).powf(1.0 / (eta + 1.0))
        } else {
            (1.0 / (2.0 - r * alpha)).powf(1.0 / (eta + 1.0))
        }
    };
    let bq1 = child(1.0 + 2.0 * (y1 - lo) / (y2 - y1));
    let c1 = 0.5 * ((y1 + y2) - bq1 * (y2 - y1));
    let bq2 = child(1.0 + 2.0 * (hi - y2) / (y2 - y1));
    let c2 = 0.5 * ((y1 + y2) + bq2 * (y2 - y1));
    let (c1, c2) = (c1.clamp(lo, hi), c2.clamp(lo, hi));
    if rng.gen::<bool>() {
        (c2, c1)
    } else {
        (c1, c2)
    }
}

/// Non-uniform mutation (Michalewicz): step toward a random bound shrinking with generation.
fn non_uniform(rng: &mut ChaCha8Rng, x: f64, lo: f64, hi: f64, g: usize, gmax: usize, b: f64) -> f64 {
    let frac = 1.0 - g as f64 / gmax.max(1) as f64;
    let r: f64 = rng.gen();
    let delta = |y: f64| y * (1.0 - r.powf(frac.powf(b)));
    if rng.gen::<bool>() {
        (x + delta(hi - x)).clamp(lo, hi)
    } else {
        (x - delta(x - lo)).clamp(lo, hi)
    }
}

/// Run the GA. `on_generation` is called after each generation (progress reporting).
/// Errors: bounds of the wrong length, non-finite, or with lower > upper; probabilities
/// outside [0, 1].
pub fn run<P: Problem>(
    problem: &P,
    cfg: &GaConfig,
    mut on_generation: impl FnMut(&GenerationStats),
) -> Result<GaResult, ModelError> {
    let n = problem.dimension();
    let (lo, hi) = problem.bounds();
    if lo.len() != n || hi.len() != n || n == 0 {
        return Err(ModelError::InvalidParameter(format!(
            "GA: {n} genes need {n} bounds, got {} / {}",
            lo.len(),
            hi.len()
        )));
    }
    if (0..n).any(|i| !(lo[i].is_finite() && hi[i].is_finite() && lo[i] <= hi[i])) {
        return Err(ModelError::InvalidParameter("GA: bounds must be finite with lower <= upper".into()));
    }
    if !((0.0..=1.0).contains(&cfg.pc) && (0.0..=1.0).contains(&cfg.pm)) {
        return Err(ModelError::InvalidParameter(format!("GA: pc {} and pm {} must lie in [0, 1]", cfg.pc, cfg.pm)));
    }
    let np = cfg.population.max(4) & !1; // even, >= 4
    let elite = cfg.elite.min(np / 2);
    let mut rng = ChaCha8Rng::seed_from_u64(cfg.seed);

    let mut pop: Vec<Vec<f64>> = Vec::with_capacity(np);
    for x in cfg.initial.iter().take(np) {
        pop.push((0..n).map(|i| x.get(i).copied().unwrap_or(lo[i]).clamp(lo[i], hi[i])).collect());
    }
    while pop.len() < np {
        pop.push((0..n).map(|i| rng.gen_range(lo[i]..=hi[i])).collect());
    }
    let mut evals = evaluate_all(problem, &pop);
    let mut evaluations = np;
    let mut history = Vec::with_capacity(cfg.generations + 1);
    let mut bi = best_index(&evals);
    let mut best = (pop[bi].clone(), evals[bi]);

    let stats = |g: usize, evals: &[Evaluation], best: &Evaluation| {
        let feas: Vec<f64> = evals.iter().filter(|e| e.feasible()).map(|e| e.objective).collect();
        GenerationStats {
            generation: g,
            best_objective: best.objective,
            best_violation: best.violation,
            mean_feasible_objective: if feas.is_empty() {
                f64::NAN
            } else {
                feas.iter().sum::<f64>() / feas.len() as f64
            },
            feasible_fraction: feas.len() as f64 / evals.len() as f64,
        }
    };
    let s0 = stats(0, &evals, &best.1);
    on_generation(&s0);
    history.push(s0);

    for g in 1..=cfg.generations {
        // Elites: indices sorted by Deb's rule.
        let mut order: Vec<usize> = (0..np).collect();
        order.sort_by(|&a, &b| {
            if evals[a].better_than(&evals[b]) {
                core::cmp::Ordering::Less
            } else if evals[b].better_than(&evals[a]) {
                core::cmp::Ordering::Greater
            } else {
                core::cmp::Ordering::Equal
            }
        });
        let mut next: Vec<Vec<f64>> = order[..elite].iter().map(|&i| pop[i].clone()).collect();
        while next.len() < np {
            let p1 = &pop[tournament(&mut rng, &evals)];
            let p2 = &pop[tournament(&mut rng, &evals)];
            let (mut c1, mut c2) = (p1.clone(), p2.clone());
            if rng.gen::<f64>() < cfg.pc {
                for i in 0..n {
                    if rng.gen::<bool>() {
                        let (a, b) = sbx(&mut rng, p1[i], p2[i], lo[i], hi[i], cfg.eta_c);
                        c1[i] = a;
                        c2[i] = b;
                    }
                }
            }
            for c in [&mut c1, &mut c2] {
                for i in 0..n {
                    if rng.gen::<f64>() < cfg.pm {
                        c[i] = non_uniform(&mut rng, c[i], lo[i], hi[i], g, cfg.generations, cfg.mutation_b);
                    }
                }
            }
            next.push(c1);
            if next.len() < np {
                next.push(c2);
            }
        }
        pop = next;
        evals = evaluate_all(problem, &pop);
        evaluations += np;
        bi = best_index(&evals);
        if evals[bi].better_than(&best.1) {
            best = (pop[bi].clone(), evals[bi]);
        }
        let s = stats(g, &evals, &best.1);
        on_generation(&s);
        history.push(s);
    }
    Ok(GaResult { best: best.0, best_eval: best.1, history, evaluations })
}
