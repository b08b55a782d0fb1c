//! `hydroarm plan`: joint (or Cartesian) waypoints -> GA-optimised segment times (Sec. 4).
//!
//! Without arguments: the paper's waypoints (Tables 5/6), weights (0.3, 0.2, 0.2, 0.2),
//! 500 generations, seed 7; writes out/plan/{plan.json, convergence.csv, convergence.png}.

use anyhow::{bail, Context, Result};
use hydroarm_model::params::{paper_waypoints, BASELINE_SEGMENT_TIMES, PAPER_SEGMENT_TIMES};
use hydroarm_model::{Model, Vec7, N};
use hydroarm_planning::ik_waypoints::{self, CartesianPose};
use hydroarm_planning::timing::TimingEvaluation;
use hydroarm_planning::{Definitions, GaConfig, PlanFile, TimingProblem, Weights};
use indicatif::{ProgressBar, ProgressStyle};
use std::path::{Path, PathBuf};

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Waypoints file. Joint space: JSON plan file `{"waypoints": [[7 rad] ...]}` (t_seg
    /// optional) or a JSON array of 7-vectors, or CSV with 7 columns (rad) per row.
    /// Cartesian: JSON `{"poses": [{"xyz_m": [x,y,z], "rpy_rad": [roll,pitch,yaw]}, ...]}` or
    /// CSV with 6 columns x,y,z (m), roll,pitch,yaw (rad), solved by IK with a GA over q2.
    /// Lines starting with '#' and a non-numeric header row are ignored. Default: the paper's.
    #[arg(long)]
    pub waypoints: Option<PathBuf>,
    /// GA generations.
    #[arg(long, default_value_t = 500)]
    pub generations: usize,
    /// GA population size.
    #[arg(long, default_value_t = 60)]
    pub population: usize,
    /// Random seed (runs are reproducible for a given seed).
    #[arg(long, default_value_t = 7)]
    pub seed: u64,
    /// Crossover probability per pair.
    #[arg(long, default_value_t = 0.9)]
    pub pc: f64,
    /// Mutation probability per gene.
    #[arg(long, default_value_t = 0.1)]
    pub pm: f64,
    /// Weights w1,w2,w3,w4 of f = w1 S1 + w2 S2 + w3 S3 + w4 S4.
    #[arg(long, value_delimiter = ',', default_value = "0.3,0.2,0.2,0.2")]
    pub weights: Vec<f64>,
    /// Search box of every segment time (s): min.
    #[arg(long, default_value_t = 0.3)]
    pub t_min: f64,
    /// Search box of every segment time (s): max.
    #[arg(long, default_value_t = 6.0)]
    pub t_max: f64,
    /// Output directory.
    #[arg(long, default_value = "out/plan")]
    pub out: PathBuf,
    /// No progress bar (e.g. in CI logs).
    #[arg(long)]
    pub quiet: bool,
}

enum Waypoints {
    Joint(Vec<Vec7>),
    Cartesian(Vec<CartesianPose>),
}

fn parse_json(text: &str) -> Result<Waypoints> {
    let v: serde_json::Value = serde_json::from_str(text).context("waypoints JSON")?;
    if let Some(p) = v.get("poses") {
        let poses: Vec<CartesianPose> =
            serde_json::from_value(p.clone()).context("\"poses\": expected [{xyz_m, rpy_rad}, ...]")?;
        return Ok(Waypoints::Cartesian(poses));
    }
    let rows = v.get("waypoints").cloned().unwrap_or(v);
    let rows: Vec<[f64; N]> = serde_json::from_value(rows).context("\"waypoints\": expected [[7 floats], ...]")?;
    Ok(Waypoints::Joint(rows.into_iter().map(Vec7::from).collect()))
}

fn parse_csv(text: &str) -> Result<Waypoints> {
    let mut rdr = csv::ReaderBuilder::new()
        .has_headers(false)
        .comment(Some(b'#'))
        .trim(csv::Trim::All)
        .flexible(true)
        .from_reader(text.as_bytes());
    let mut rows: Vec<Vec<f64>> = Vec::new();
    for (i, rec) in rdr.records().enumerate() {
        let rec = rec.context("waypoints CSV")?;
        let vals: Result<Vec<f64>, _> = rec.iter().filter(|s| !s.is_empty()).map(str::parse::<f64>).collect();
        match vals {
            Ok(v) if !v.is_empty() => rows.push(v),
            Ok(_) => {}
            Err(_) if i == 0 => {} // header row
            Err(e) => bail!("waypoints CSV row {}: {e}", i + 1),
        }
    }
    match rows.first().map(Vec::len) {
        Some(7) if rows.iter().all(|r| r.len() == 7) => {
            Ok(Waypoints::Joint(rows.iter().map(|r| Vec7::from_column_slice(r)).collect()))
        }
        Some(6) if rows.iter().all(|r| r.len() == 6) => Ok(Waypoints::Cartesian(
            rows.iter().map(|r| CartesianPose { xyz_m: [r[0], r[1], r[2]], rpy_rad: [r[3], r[4], r[5]] }).collect(),
        )),
        _ => {
            bail!("waypoints CSV: every row needs 7 joint angles (rad) or 6 pose values (x,y,z m, roll,pitch,yaw rad)")
        }
    }
}

fn load_waypoints(model: &Model, path: &Path, seed: u64) -> Result<Vec<Vec7>> {
    let text = std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    let is_json = text.trim_start().starts_with(['{', '[']);
    let w = if is_json { parse_json(&text)? } else { parse_csv(&text)? };
    Ok(match w {
        Waypoints::Joint(q) => q,
        Waypoints::Cartesian(poses) => {
            let isos: Vec<_> = poses.iter().map(CartesianPose::to_iso).collect();
            let l = &model.limits;
            let q_start = (l.q_min + l.q_max) * 0.5;
            let cfg = GaConfig { seed, ..ik_waypoints::default_q2_ga() };
            let q = ik_waypoints::solve_waypoints(model, &isos, &q_start, &cfg)?;
            println!("IK ({} poses, GA over q2):", q.len());
            for (k, qk) in q.iter().enumerate() {
                println!("  waypoint {}: {}", k + 1, fmt_vec(qk.as_slice(), 4));
            }
            q
        }
    })
}

fn fmt_vec(v: &[f64], prec: usize) -> String {
    v.iter().map(|x| format!("{x:.prec$}")).collect::<Vec<_>>().join(", ")
}

fn print_row(name: &str, e: &TimingEvaluation) {
    let o = &e.objectives;
    let l = &e.limits;
    println!(
        "{name:<22} t = [{}]\n{:<22} S1 = {:.4} s  S2 = {:.4}  S3 = {:.4}  S4 = {:.4}  f = {:.4}  | max use of limit: v {:.2} a {:.2} j {:.2}{}",
        fmt_vec(&e.times, 3),
        "",
        o.s1,
        o.s2,
        o.s3,
        o.s4,
        o.f,
        l.velocity_ratio,
        l.acceleration_ratio,
        l.jerk_ratio,
        if l.feasible(1e-9) { "" } else { "  INFEASIBLE" }
    );
}

pub fn run(args: Args) -> Result<()> {
    if args.weights.len() != 4 {
        bail!("--weights needs 4 values, got {}", args.weights.len());
    }
    let model = Model::paper();
    let default_waypoints = args.waypoints.is_none();
    let waypoints = match &args.waypoints {
        Some(p) => load_waypoints(&model, p, args.seed)?,
        None => paper_waypoints().to_vec(),
    };
    let weights = Weights([args.weights[0], args.weights[1], args.weights[2], args.weights[3]]);
    let problem =
        TimingProblem::new(model, waypoints.clone(), Definitions::default(), weights, (args.t_min, args.t_max))?;
    let cfg = GaConfig {
        population: args.population,
        generations: args.generations,
        pc: args.pc,
        pm: args.pm,
        seed: args.seed,
        ..GaConfig::default()
    };

    let bar = if args.quiet { ProgressBar::hidden() } else { ProgressBar::new(args.generations as u64) };
    bar.set_style(
        ProgressStyle::with_template(
            "GA {bar:40.cyan/blue} {pos}/{len} generations  best f {msg}  [{elapsed_precise}]",
        )
        .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let t0 = std::time::Instant::now();
    let result = problem.optimise(&cfg, |s| {
        bar.set_position(s.generation as u64);
        bar.set_message(format!("{:.5}", s.best_objective));
    })?;
    bar.finish_and_clear();
    let wall = t0.elapsed().as_secs_f64();

    println!(
        "GA: {} generations x {} individuals = {} evaluations in {:.3} s (seed {})",
        args.generations, cfg.population, result.ga.evaluations, wall, args.seed
    );
    print_row("GA result", &result.best);
    if default_waypoints {
        print_row("paper times", &problem.evaluate_times_direct(&PAPER_SEGMENT_TIMES)?);
        println!("{:<22} paper's own figures: S1 = 13.87  S2 = 3.0977  S3 = 10.4797  S4 = 1.2761  f = 7.1317", "");
    }
    let baseline = vec![BASELINE_SEGMENT_TIMES[0]; waypoints.len() - 1];
    print_row("2.5 s baseline", &problem.evaluate_times_direct(&baseline)?);
    if default_waypoints {
        println!(
            "{:<22} paper's own figures: S1 = 21  S2 = 6.6975  S3 = 23.2836  S4 = 9.3051 (with q2 = -1.2217 at every waypoint)",
            ""
        );
    }
    if !result.best.limits.feasible(1e-9) {
        eprintln!("warning: no feasible plan found inside t in [{}, {}] s; widen --t-max", args.t_min, args.t_max);
    }

    std::fs::create_dir_all(&args.out).with_context(|| format!("creating {}", args.out.display()))?;
    // plan.json holds exactly {"waypoints", "t_seg"} (the format simulate and the controller
    // FMU read); the objective values go beside it.
    let plan = PlanFile::new(&waypoints, &result.best.times, None);
    let plan_path = args.out.join("plan.json");
    std::fs::write(&plan_path, plan.to_json()).with_context(|| format!("writing {}", plan_path.display()))?;
    let obj_path = args.out.join("objectives.json");
    let report = serde_json::json!({
        "definitions": Definitions::default(),
        "weights": weights,
        "ga": { "generations": args.generations, "population": cfg.population, "seed": args.seed, "pc": args.pc, "pm": args.pm,
                "evaluations": result.ga.evaluations, "wall_s": wall },
        "ga_result": result.best,
        "paper_times": if default_waypoints { Some(problem.evaluate_times_direct(&PAPER_SEGMENT_TIMES)?) } else { None },
        "baseline_2_5s": problem.evaluate_times_direct(&baseline)?,
    });
    std::fs::write(&obj_path, serde_json::to_string_pretty(&report)?)
        .with_context(|| format!("writing {}", obj_path.display()))?;

    let csv_path = args.out.join("convergence.csv");
    let mut w = csv::Writer::from_path(&csv_path).with_context(|| format!("writing {}", csv_path.display()))?;
    w.write_record(["generation", "best_f", "best_violation", "mean_feasible_f", "feasible_fraction"])?;
    for s in &result.ga.history {
        w.write_record([
            s.generation.to_string(),
            format!("{:.10}", s.best_objective),
            format!("{:.6e}", s.best_violation),
            format!("{:.10}", s.mean_feasible_objective),
            format!("{:.4}", s.feasible_fraction),
        ])?;
    }
    w.flush()?;
    let png_path = args.out.join("convergence.png");
    hydroarm_planning::plot::convergence_png(&result.ga.history, "GA convergence (segment times, Sec. 4.2)", &png_path)
        .map_err(|e| anyhow::anyhow!("writing {}: {e}", png_path.display()))?;
    println!("wrote {}, {}, {}, {}", plan_path.display(), obj_path.display(), csv_path.display(), png_path.display());
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use hydroarm_model::kinematics::tool_pose;

    #[test]
    fn cartesian_csv_and_json_load_through_the_ik() {
        let m = Model::paper();
        let w = paper_waypoints();
        let poses: Vec<CartesianPose> = w.iter().map(|q| CartesianPose::from_iso(&tool_pose(&m, q))).collect();
        let dir = std::env::temp_dir().join(format!("hydroarm-plan-test-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let csv_path = dir.join("poses.csv");
        let mut text = String::from("# poses\nx,y,z,roll,pitch,yaw\n");
        for p in &poses {
            text += &format!(
                "{:.12},{:.12},{:.12},{:.12},{:.12},{:.12}\n",
                p.xyz_m[0], p.xyz_m[1], p.xyz_m[2], p.rpy_rad[0], p.rpy_rad[1], p.rpy_rad[2]
            );
        }
        std::fs::write(&csv_path, text).unwrap();
        let json_path = dir.join("poses.json");
        std::fs::write(&json_path, serde_json::json!({ "poses": poses }).to_string()).unwrap();
        for path in [&csv_path, &json_path] {
            let q = load_waypoints(&m, path, 7).unwrap();
            assert_eq!(q.len(), 8);
            for (qk, p) in q.iter().zip(&poses) {
                let d = (tool_pose(&m, qk).translation.vector - p.to_iso().translation.vector).norm();
                assert!(d < 1e-6, "{}: {d} m", path.display());
            }
        }
        // Joint-space CSV and a plan file give back the same waypoints.
        let plan_path = dir.join("plan.json");
        std::fs::write(&plan_path, PlanFile::paper().to_json()).unwrap();
        assert_eq!(load_waypoints(&m, &plan_path, 7).unwrap(), w.to_vec());
        let jcsv = dir.join("joints.csv");
        std::fs::write(&jcsv, w.iter().map(|q| fmt_vec(q.as_slice(), 6)).collect::<Vec<_>>().join("\n")).unwrap();
        let back = load_waypoints(&m, &jcsv, 7).unwrap();
        assert!(back.iter().zip(&w).all(|(a, b)| (a - b).norm() < 1e-6));
        std::fs::write(&jcsv, "1,2,3\n").unwrap();
        assert!(load_waypoints(&m, &jcsv, 7).is_err());
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn run_writes_plan_objectives_and_convergence() {
        let dir = std::env::temp_dir().join(format!("hydroarm-plan-run-{}", std::process::id()));
        let args = Args {
            waypoints: None,
            generations: 40,
            population: 30,
            seed: 7,
            pc: 0.9,
            pm: 0.1,
            weights: vec![0.3, 0.2, 0.2, 0.2],
            t_min: 0.3,
            t_max: 6.0,
            out: dir.clone(),
            quiet: true,
        };
        run(args).unwrap();
        let plan = PlanFile::from_json(&std::fs::read_to_string(dir.join("plan.json")).unwrap()).unwrap();
        assert_eq!((plan.waypoints.len(), plan.t_seg.len(), plan.objectives), (8, 7, None));
        let v: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(dir.join("plan.json")).unwrap()).unwrap();
        assert_eq!(v.as_object().unwrap().len(), 2, "plan.json has exactly waypoints and t_seg");
        let csv = std::fs::read_to_string(dir.join("convergence.csv")).unwrap();
        assert_eq!(csv.lines().count(), 1 + 41);
        let png = std::fs::read(dir.join("convergence.png")).unwrap();
        assert_eq!(&png[1..4], b"PNG");
        let o: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(dir.join("objectives.json")).unwrap()).unwrap();
        assert!(
            o["ga_result"]["objectives"]["f"].as_f64().unwrap()
                <= o["paper_times"]["objectives"]["f"].as_f64().unwrap()
        );
        let _ = std::fs::remove_dir_all(&dir);
    }
}
