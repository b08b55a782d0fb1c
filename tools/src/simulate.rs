//! `hydroarm simulate`: co-simulate dist/hydroarm_plant.fmu and dist/hydroarm_controller.fmu
//! through the FMI C ABI (the master is [`crate::cosim`]), write a CSV and a metrics JSON per
//! run to the output folder and print the results table beside the paper's figures.

use crate::cosim::{self, RunConfig, RunResult};
use crate::series;
use crate::table;
use anyhow::{anyhow, bail, Context as _};
use hydroarm_control::closed_loop::Scenario;
use hydroarm_control::Method;
use hydroarm_planning::plan_file::PlanFile;
use rayon::prelude::*;
use std::path::{Path, PathBuf};

#[derive(clap::Args, Debug, Clone)]
pub struct Args {
    /// Control method(s): afsmc, afsmc_nofuzzy, smc_exp, tsmc_leso, or all (repeat or comma-separate).
    #[arg(long, value_delimiter = ',', default_value = "afsmc")]
    pub method: Vec<String>,
    /// Communication step (s).
    #[arg(long, default_value_t = 1e-3)]
    pub step: f64,
    /// Stop time (s); default the end of the trajectory (13.87 s for the paper's plan).
    #[arg(long)]
    pub stop_time: Option<f64>,
    /// Scenario(s): nominal, robustness (plant mass_scale 1.1, tau_ext = 0.05 tau_max sin(pi t)),
    /// observer_check (constant tau_ext = +-0.1 tau_max), or all.
    #[arg(long, value_delimiter = ',', default_value = "nominal")]
    pub scenario: Vec<String>,
    /// Parameter override NAME=VALUE on the FMU that has NAME (prefix plant. / controller. if
    /// both have it), e.g. --set C[6]=25 --set plant.friction_on=false. Repeatable.
    #[arg(long = "set", value_name = "NAME=VALUE")]
    pub set: Vec<String>,
    /// Plan file of `hydroarm plan` (waypoints + t_seg): the controller's reference.
    #[arg(long)]
    pub plan: Option<PathBuf>,
    /// Folder with the packaged FMUs.
    #[arg(long, default_value = "dist")]
    pub dist: PathBuf,
    /// Output folder (CSV + metrics JSON per run).
    #[arg(long, default_value = "out")]
    pub out: PathBuf,
    /// Runs in parallel (default 1: the wall times are then per run on one core).
    #[arg(long, default_value_t = 1)]
    pub jobs: usize,
    /// Do not write the CSV files.
    #[arg(long)]
    pub no_csv: bool,
}

/// Methods named on the command line (`all` expands to the four).
pub fn parse_methods(names: &[String]) -> anyhow::Result<Vec<Method>> {
    let mut out = Vec::new();
    for n in names {
        if n == "all" {
            out.extend(Method::ALL);
        } else {
            out.push(Method::from_name(n).map_err(|e| anyhow!("--method {n}: {e}"))?);
        }
    }
    out.dedup();
    Ok(out)
}

pub fn parse_scenario(name: &str) -> anyhow::Result<Vec<Scenario>> {
    if name == "all" {
        return Ok(Scenario::ALL.to_vec());
    }
    Scenario::ALL
        .iter()
        .copied()
        .find(|s| s.name() == name)
        .map(|s| vec![s])
        .ok_or_else(|| anyhow!("--scenario {name}: expected nominal, robustness, observer_check or all"))
}

fn parse_overrides(set: &[String]) -> anyhow::Result<Vec<(String, String)>> {
    set.iter()
        .map(|s| {
            s.split_once('=')
                .map(|(a, b)| (a.trim().to_string(), b.trim().to_string()))
                .ok_or_else(|| anyhow!("--set {s:?}: expected NAME=VALUE"))
        })
        .collect()
}

/// The run configurations of `args`, method-major.
pub fn configs(args: &Args) -> anyhow::Result<Vec<RunConfig>> {
    let methods = parse_methods(&args.method)?;
    let mut scenarios = Vec::new();
    for s in &args.scenario {
        scenarios.extend(parse_scenario(s)?);
    }
    scenarios.dedup();
    let plan = match &args.plan {
        Some(p) => {
            let s = std::fs::read_to_string(p).with_context(|| format!("reading {}", p.display()))?;
            Some(PlanFile::from_json(&s).map_err(|e| anyhow!("{}: {e}", p.display()))?)
        }
        None => None,
    };
    let overrides = parse_overrides(&args.set)?;
    let mut out = Vec::new();
    for &scenario in &scenarios {
        for &method in &methods {
            let mut c = RunConfig::new(method, scenario, &args.dist);
            c.h = args.step;
            c.stop_time = args.stop_time;
            c.plan = plan.clone();
            c.overrides = overrides.clone();
            out.push(c);
        }
    }
    if out.is_empty() {
        bail!("no run selected");
    }
    Ok(out)
}

/// Run `configs` (on `jobs` threads), write `<out>/<method>_<scenario>.csv` and `.json`.
pub fn run_all(configs: &[RunConfig], jobs: usize, out: &Path, csv: bool) -> anyhow::Result<Vec<RunResult>> {
    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    let pool =
        rayon::ThreadPoolBuilder::new().num_threads(jobs.max(1)).build().map_err(|e| anyhow!("thread pool: {e}"))?;
    let results: Vec<anyhow::Result<RunResult>> = pool.install(|| {
        configs
            .par_iter()
            .map(|c| {
                let r = cosim::run(c)?;
                if csv {
                    series::write_csv(&r.series, &out.join(format!("{}.csv", r.tag())))?;
                }
                let js = serde_json::to_string_pretty(&cosim::metrics_json(&r))?;
                std::fs::write(out.join(format!("{}.json", r.tag())), js)?;
                Ok(r)
            })
            .collect()
    });
    results.into_iter().collect()
}

pub fn run(args: Args) -> anyhow::Result<()> {
    let cfgs = configs(&args)?;
    let results = run_all(&cfgs, args.jobs, &args.out, !args.no_csv)?;
    print!("{}", table::results_table(&results));
    print!("{}", table::joint_table(&results));
    println!();
    print!("{}", table::timing_table(&results));
    println!("CSV and metrics JSON per run in {}/ (<method>_<scenario>.csv/.json)", args.out.display());
    Ok(())
}
