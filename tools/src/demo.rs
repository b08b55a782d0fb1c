//! `hydroarm demo`: the README's main job. Packages both FMUs (and the SSP), co-simulates them
//! through the FMI C ABI for the four methods in the nominal and the robustness scenario (plus
//! the observer check and a communication-step study), prints the results table beside the
//! paper's figures and writes the figures to the output folder.

use crate::cosim::{RunConfig, RunResult};
use crate::{package, plots, simulate, table};
use anyhow::Context as _;
use hydroarm_control::closed_loop::Scenario;
use hydroarm_control::Method;
use hydroarm_model::metrics::{is_sample_instant, PaperMetrics};
use hydroarm_model::trajectory::Trajectory;
use hydroarm_model::{dynamics, friction, Model, Vec7};
use std::path::{Path, PathBuf};
use std::time::Instant;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Folder for the packaged FMUs and the SSP.
    #[arg(long, default_value = "dist")]
    pub dist: PathBuf,
    /// Output folder (CSV and metrics JSON per run, PNG figures).
    #[arg(long, default_value = "out")]
    pub out: PathBuf,
    /// Use the FMUs already in --dist instead of building and packaging them.
    #[arg(long)]
    pub no_package: bool,
    /// Parallel runs (the machine's cores by default).
    #[arg(long)]
    pub jobs: Option<usize>,
    /// Do not write the per-run CSV files (about 23 MB each).
    #[arg(long)]
    pub no_csv: bool,
}

/// CSV of the hydraulic run (afsmc, nominal) under the output folder, written by
/// `tests/python/hydraulic_study.py --out <out>/hydraulic`.
const HYDRAULIC_CSV: &str = "hydraulic/hydraulic_afsmc.csv";

/// EC of the planned trajectory itself: inverse dynamics + friction, 10 ms samples.
fn planned_ec(m: &Model, traj: &Trajectory) -> PaperMetrics {
    let h = 1e-3;
    let steps = (traj.duration() / h).round() as usize;
    let mut metrics = PaperMetrics::default();
    for k in (0..=steps).filter(|&k| is_sample_instant(k, h)) {
        let s = traj.sample(k as f64 * h);
        let tau = dynamics::inverse_dynamics(m, &s.q, &s.dq, &s.ddq) + friction::friction_torque(&m.friction, &s.dq);
        metrics.add(&Vec7::zeros(), &tau);
    }
    metrics
}

fn find(rs: &[RunResult], m: Method, s: Scenario) -> anyhow::Result<&RunResult> {
    rs.iter()
        .find(|r| r.method == m && r.scenario == s && (r.h - 1e-3).abs() < 1e-15)
        .with_context(|| format!("no run {} / {}", m.name(), s.name()))
}

fn figures(results: &[RunResult], traj: &Trajectory, out: &Path) -> anyhow::Result<Vec<PathBuf>> {
    let model = Model::paper();
    let p = |n: &str| out.join(n);
    let mut written = Vec::new();
    let mut put = |path: PathBuf, r: anyhow::Result<()>| -> anyhow::Result<()> {
        r.with_context(|| format!("writing {}", path.display()))?;
        written.push(path);
        Ok(())
    };
    let nominal = find(results, Method::Afsmc, Scenario::Nominal)?;
    let robust = find(results, Method::Afsmc, Scenario::Robustness)?;
    put(p("fig09_trajectory.png"), plots::trajectory(traj, &p("fig09_trajectory.png")))?;
    for r in [nominal, robust] {
        let f = p(&format!("fig11_tracking_{}.png", r.tag()));
        put(f.clone(), plots::tracking(r, &f))?;
        let f = p(&format!("fig12_torque_{}.png", r.tag()));
        put(f.clone(), plots::torque(r, &model.limits.tau_max, &f))?;
    }
    for s in [Scenario::Nominal, Scenario::Robustness] {
        let f = p(&format!("fig13_fuzzy_{}.png", s.name()));
        put(f.clone(), plots::fuzzy(find(results, Method::Afsmc, s)?, find(results, Method::AfsmcNoFuzzy, s)?, &f))?;
        let all: Vec<&RunResult> = Method::ALL.iter().filter_map(|&m| find(results, m, s).ok()).collect();
        let f = p(&format!("methods_{}.png", s.name()));
        put(f.clone(), plots::methods(&all, &f))?;
    }
    let obs = find(results, Method::Afsmc, Scenario::ObserverCheck)?;
    let f = p("observer_check_afsmc.png");
    put(f.clone(), plots::observer(obs, &f))?;
    // The hydraulic page plots the three-FMU run of tests/python/hydraulic_study.py (the
    // circuit FMU is pythonfmu's and needs the Python venv, which the demo does not).
    let csv = out.join(HYDRAULIC_CSV);
    if csv.exists() {
        let f = p("hydraulic_afsmc.png");
        put(f.clone(), plots::hydraulic(&csv, &f))?;
    } else {
        println!(
            "  (no {}: the hydraulic page needs dist/hydraulic_circuit.fmu and tests/python/hydraulic_study.py --out {})",
            csv.display(),
            out.join("hydraulic").display()
        );
    }
    Ok(written)
}

pub fn run(args: Args) -> anyhow::Result<()> {
    let t0 = Instant::now();
    if !args.no_package {
        println!("== packaging the FMUs (cargo build --release of the FMU crates)");
        package::run(package::Args::all_into(args.dist.clone()))?;
    }
    let model = Model::paper();
    let traj = Trajectory::paper();
    let ec = planned_ec(&model, &traj);
    println!(
        "planned trajectory ({:.2} s, {} samples every 10 ms): inverse dynamics + friction EC = {:.4e} N m (SPEC.md: about 2.31e6; paper's closed loop 2.2522e6)",
        traj.duration(),
        ec.samples,
        ec.ec
    );

    // The runs: 4 methods x {nominal, robustness}, the observer check, and afsmc at other steps.
    let mut cfgs = Vec::new();
    for s in [Scenario::Nominal, Scenario::Robustness] {
        for m in Method::ALL {
            cfgs.push(RunConfig::new(m, s, &args.dist));
        }
    }
    cfgs.push(RunConfig::new(Method::Afsmc, Scenario::ObserverCheck, &args.dist));
    let step_study = [5e-4, 2e-3, 5e-3];
    let jobs = args.jobs.unwrap_or_else(|| std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1));
    println!(
        "== co-simulating {} runs through the FMI C ABI ({} in parallel), 1 ms communication step",
        cfgs.len(),
        jobs
    );
    let results = simulate::run_all(&cfgs, jobs, &args.out, !args.no_csv)?;
    println!();
    print!("{}", table::results_table(&results));
    print!("{}", table::joint_table(&results));
    println!("\nwall time split (runs {jobs} in parallel on a shared machine: per-run figures are upper bounds)");
    print!("{}", table::timing_table(&results));

    println!("\n== communication step study (afsmc, nominal; CSV/JSON in {}/steps/)", args.out.display());
    let steps_out = args.out.join("steps");
    let step_cfgs: Vec<RunConfig> = step_study
        .iter()
        .map(|&h| {
            let mut c = RunConfig::new(Method::Afsmc, Scenario::Nominal, &args.dist);
            c.h = h;
            c
        })
        .collect();
    let mut step_results = simulate::run_all(&step_cfgs, jobs, &steps_out, false)?;
    step_results.push(find(&results, Method::Afsmc, Scenario::Nominal)?.clone());
    step_results.sort_by(|a, b| a.h.total_cmp(&b.h));
    print!("{}", table::step_table(&step_results));

    println!("\n== figures");
    let figs = figures(&results, &traj, &args.out)?;
    for f in &figs {
        println!("  {}", f.display());
    }
    if !args.no_csv {
        println!(
            "CSV (every communication step, full precision) and metrics JSON per run: {}/<method>_<scenario>.csv/.json",
            args.out.display()
        );
    }
    println!("SSP of the coupled system: {}", args.dist.join(crate::ssp::SSP_FILE).display());
    println!("demo wall time {:.1} s", t0.elapsed().as_secs_f64());
    Ok(())
}
