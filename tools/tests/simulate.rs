//! `hydroarm simulate` through the packaged FMUs (real C ABI) against the in-process
//! closed loop of hydroarm-control: same step sequence, so CE and EC agree to 1e-9 relative
//! and the recorded series to 1e-12; and the tracking bounds of the controller issue.
mod common;
use hydroarm_control::closed_loop::{run_paper, Record, Scenario};
use hydroarm_control::Method;
use hydroarm_model::N;
use std::path::Path;

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(1e-300)
}

fn simulate(method: &str, scenario: &str, out: &Path, extra: &[&str]) -> serde_json::Value {
    let dist = common::dist();
    let st = common::bin()
        .args(["simulate", "--method", method, "--scenario", scenario, "--dist"])
        .arg(&dist)
        .arg("--out")
        .arg(out)
        .args(extra)
        .status()
        .expect("run hydroarm simulate");
    assert!(st.success(), "hydroarm simulate --method {method} --scenario {scenario} failed");
    let p = out.join(format!("{method}_{scenario}.json"));
    serde_json::from_str(&std::fs::read_to_string(&p).expect("metrics json")).expect("valid json")
}

fn vec7(v: &serde_json::Value) -> [f64; N] {
    core::array::from_fn(|i| v[i].as_f64().expect("number"))
}

/// CSV column `name` (e.g. "q[6]") as numbers.
fn column(csv_path: &Path, name: &str) -> Vec<f64> {
    let mut r = csv::Reader::from_path(csv_path).expect("open csv");
    let idx = r.headers().expect("header").iter().position(|h| h == name).unwrap_or_else(|| panic!("no column {name}"));
    r.records().map(|rec| rec.expect("row")[idx].parse::<f64>().expect("f64")).collect()
}

fn compare(js: &serde_json::Value, rec: &Record, csv_path: &Path) {
    let m = &rec.metrics;
    let (ce, ec) = (js["ce"].as_f64().unwrap(), js["ec"].as_f64().unwrap());
    assert_eq!(js["samples"].as_u64().unwrap() as usize, m.paper.samples);
    assert!(rel(ce, m.paper.ce) < 1e-9, "CE through the FMUs {ce} vs in-process {}", m.paper.ce);
    assert!(rel(ec, m.paper.ec) < 1e-9, "EC through the FMUs {ec} vs in-process {}", m.paper.ec);
    let t = column(csv_path, "t");
    assert_eq!(t.len(), rec.t.len());
    for (k, (a, b)) in t.iter().zip(&rec.t).enumerate() {
        assert!((a - b).abs() <= 1e-12, "t at row {k}: {a} vs {b}");
    }
    for (group, series) in [("q", &rec.q), ("tau", &rec.tau), ("e", &rec.e), ("F_obs", &rec.f_obs)] {
        for i in 0..N {
            let col = column(csv_path, &format!("{group}[{}]", i + 1));
            for (k, (a, b)) in col.iter().zip(series.iter()).enumerate() {
                let b = b[i];
                assert!(
                    (a - b).abs() <= 1e-12 * b.abs().max(1.0),
                    "{group}[{}] at row {k}: FMUs {a} vs in-process {b}",
                    i + 1
                );
            }
        }
    }
}

#[test]
fn afsmc_through_the_fmus_tracks_and_matches_the_in_process_loop() {
    let out = common::tmp("sim_afsmc");
    let js = simulate("afsmc", "nominal", &out, &[]);
    let (rms, max) = (vec7(&js["rms_e"]), vec7(&js["max_e"]));
    for i in 0..N {
        assert!(rms[i] < 2e-3, "joint {}: RMS e after 0.2 s = {} rad (bar 2e-3)", i + 1, rms[i]);
        assert!(max[i] < 1e-2, "joint {}: max e after 0.2 s = {} rad (bar 1e-2)", i + 1, max[i]);
    }
    assert!((js["t_stop"].as_f64().unwrap() - 13.87).abs() < 1e-9);
    let rec = run_paper(Method::Afsmc, Scenario::Nominal).expect("in-process closed loop");
    compare(&js, &rec, &out.join("afsmc_nominal.csv"));
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn robustness_scenario_sets_mass_scale_and_tau_ext_like_the_in_process_loop() {
    let out = common::tmp("sim_robust");
    let js = simulate("afsmc", "robustness", &out, &[]);
    let rec = run_paper(Method::Afsmc, Scenario::Robustness).expect("in-process closed loop");
    compare(&js, &rec, &out.join("afsmc_robustness.csv"));
    // the disturbance is the one the plant was given
    let col = column(&out.join("afsmc_robustness.csv"), "tau_ext[1]");
    assert!((col[500] - 0.05 * 9000.0 * (std::f64::consts::PI * 0.5).sin()).abs() < 1e-9);
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn overrides_reach_the_fmu_and_bad_names_are_rejected() {
    let out = common::tmp("sim_set");
    // C[6] on the controller only: a stiffer surface on joint 6 changes CE
    let base = simulate("afsmc", "nominal", &out, &["--stop-time", "1", "--no-csv"]);
    let set = simulate(
        "afsmc",
        "nominal",
        &out,
        &["--stop-time", "1", "--no-csv", "--set", "C[6]=40", "--set", "plant.friction_on=false"],
    );
    assert!(base["ce"].as_f64().unwrap() != set["ce"].as_f64().unwrap());
    assert_eq!(base["samples"].as_u64(), Some(101));
    let st = common::bin()
        .args(["simulate", "--stop-time", "0.01", "--no-csv", "--set", "no_such_variable=1", "--dist"])
        .arg(common::dist())
        .arg("--out")
        .arg(&out)
        .output()
        .expect("run");
    assert!(!st.status.success());
    assert!(String::from_utf8_lossy(&st.stderr).contains("no_such_variable"));
    // a name both FMUs have must be qualified
    let st = common::bin()
        .args(["simulate", "--stop-time", "0.01", "--no-csv", "--set", "q[1]=0", "--dist"])
        .arg(common::dist())
        .arg("--out")
        .arg(&out)
        .output()
        .expect("run");
    assert!(!st.status.success());
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn plan_file_sets_the_controller_reference_and_the_plant_start() {
    use hydroarm_control::closed_loop::{simulate as closed_loop, ClosedLoopConfig};
    use hydroarm_control::{Controller, ControllerParams};
    use hydroarm_model::params::{paper_waypoints, PAPER_SEGMENT_TIMES};
    use hydroarm_model::trajectory::Trajectory;
    use hydroarm_model::Model;
    let out = common::tmp("sim_plan");
    // the paper's waypoints 2..8 only (6 segments, slower), as `hydroarm plan` writes them
    let wps: Vec<[f64; N]> = paper_waypoints()[1..].iter().map(|w| core::array::from_fn(|i| w[i])).collect();
    let t_seg: Vec<f64> = PAPER_SEGMENT_TIMES[1..].iter().map(|t| t * 1.2).collect();
    let plan = serde_json::json!({"waypoints": wps, "t_seg": t_seg});
    let path = out.join("plan.json");
    std::fs::write(&path, plan.to_string()).unwrap();
    let js = simulate("afsmc", "nominal", &out, &["--plan", path.to_str().unwrap()]);
    let wv: Vec<hydroarm_model::Vec7> = wps.iter().map(|w| hydroarm_model::Vec7::from(*w)).collect();
    let traj = Trajectory::through_waypoints(&wv, &t_seg).unwrap();
    assert!((js["t_stop"].as_f64().unwrap() - traj.duration()).abs() < 1e-9);
    let params = ControllerParams::paper(Method::Afsmc).unwrap();
    let mut c = Controller::new(Model::paper(), params, traj.clone()).unwrap();
    let cfg = ClosedLoopConfig::scenario(Scenario::Nominal, &traj).unwrap();
    let rec = closed_loop(&mut c, &cfg).unwrap();
    compare(&js, &rec, &out.join("afsmc_nominal.csv"));
    let _ = std::fs::remove_dir_all(&out);
}
