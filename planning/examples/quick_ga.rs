//! Times one full GA run on the paper's waypoints and prints the result (a timed alternative
//! to the criterion bench). `cargo run --release -p hydroarm-planning --example quick_ga`
use hydroarm_planning::{GaConfig, TimingProblem};
fn main() {
    let p = TimingProblem::paper();
    let cfg = GaConfig::default();
    let t0 = std::time::Instant::now();
    let r = p.optimise(&cfg, |_| {}).unwrap();
    let dt = t0.elapsed();
    println!("{} evaluations in {:.3} s", r.ga.evaluations, dt.as_secs_f64());
    println!("times {:?}", r.best.times.iter().map(|t| (t * 1000.0).round() / 1000.0).collect::<Vec<_>>());
    println!("{:?}", r.best.objectives);
    println!("{:?}", r.best.limits);
    println!("min feasible {:?}", p.min_feasible_times());
    println!("paper {:?}", p.evaluate_times(&hydroarm_model::params::PAPER_SEGMENT_TIMES).unwrap().objectives);
}
