//! `hydroarm batch`: the reused instances (fmi2Reset between runs) give bit for bit the
//! metrics of `hydroarm simulate` on fresh ones, whatever ran before; seeded noise and the
//! per-joint disturbance are reproducible; a bad line gets an error answer, and the worker
//! carries on.
mod common;
use std::io::Write;
use std::process::Stdio;

/// Feed `lines` (each put on one line) to one `hydroarm batch` process, return its answers.
fn batch(lines: &[&str]) -> Vec<serde_json::Value> {
    let mut child = common::bin()
        .args(["batch", "--dist"])
        .arg(common::dist())
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .spawn()
        .expect("spawn hydroarm batch");
    let mut stdin = child.stdin.take().expect("stdin");
    for l in lines {
        writeln!(stdin, "{}", l.replace('\n', " ")).expect("write a run line");
    }
    drop(stdin);
    let out = child.wait_with_output().expect("hydroarm batch output");
    assert!(out.status.success(), "hydroarm batch failed");
    String::from_utf8(out.stdout).expect("utf-8").lines().map(|l| serde_json::from_str(l).expect("json line")).collect()
}

const METRICS: [&str; 7] = ["ce", "ec", "samples", "rms_e", "max_e", "peak_tau", "observer_rms_error"];

#[test]
fn reused_instances_give_the_fresh_metrics_bit_for_bit() {
    let out = common::tmp("batch_fresh");
    let st = common::bin()
        .args(["simulate", "--method", "smc_exp", "--scenario", "robustness", "--no-csv", "--dist"])
        .arg(common::dist())
        .arg("--out")
        .arg(&out)
        .status()
        .expect("run hydroarm simulate");
    assert!(st.success());
    let fresh: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("smc_exp_robustness.json")).expect("json"))
            .expect("json");
    let perturbed = r#"{"id": "p", "method": "afsmc", "h": 0.002, "stop_time": 3.0, "set": {"plant.payload_mass": 4.0,
        "plant.friction.a1[2]": 0.8}, "tau_ext": {"amplitude": [50, 80, 60, 20, 5, 3, 0.1],
        "frequency_hz": [0.4, 1.1, 0.7, 2.0, 1.5, 0.9, 0.3]}, "noise": {"q_std": 2e-5, "dq_std": 2e-4, "seed": 11}}"#;
    let robust = r#"{"id": 7, "method": "smc_exp", "scenario": "robustness"}"#;
    let answers = batch(&[
        perturbed,
        robust,
        r#"{"id": "bad", "method": "afsmc", "set": {"plant.no_such": 1}}"#,
        "not json",
        robust,
        perturbed,
    ]);
    assert_eq!(answers.len(), 6);
    for i in [1, 4] {
        assert_eq!(answers[i]["ok"], true, "{}", answers[i]);
        assert_eq!(answers[i]["id"], 7);
        for k in METRICS {
            assert_eq!(answers[i][k], fresh[k], "{k}: batch answer {i} differs from hydroarm simulate");
        }
    }
    // the same perturbed run (noise seeded) after other runs and after a failed one
    assert_eq!(answers[0]["ok"], true, "{}", answers[0]);
    for k in METRICS {
        assert_eq!(answers[0][k], answers[5][k], "{k}: the perturbed run is not reproduced");
    }
    // perturbations act: the nominal afsmc CE at 1 ms is ~0.024 rad over 13.87 s
    assert_eq!(answers[0]["t_stop"], 3.0);
    assert!(answers[0]["ce"].as_f64().expect("ce") > 0.0);
    assert_eq!(answers[2]["ok"], false);
    assert_eq!(answers[2]["id"], "bad");
    assert!(answers[2]["error"].as_str().expect("error text").contains("plant.no_such"), "{}", answers[2]);
    assert_eq!(answers[3]["ok"], false);
    assert!(answers[3]["error"].as_str().expect("error text").contains("bad run line"));
}

#[test]
fn noise_seed_and_disturbance_change_the_run() {
    let run = |seed: u64, amp: f64| {
        format!(
            r#"{{"method": "afsmc", "stop_time": 2.0, "tau_ext": {{"amplitude": [{amp}, 0, 0, 0, 0, 0, 0],
            "frequency_hz": [1, 1, 1, 1, 1, 1, 1]}}, "noise": {{"q_std": 1e-4, "dq_std": 1e-3, "seed": {seed}}}}}"#
        )
    };
    let (a, b, c) = (run(1, 0.0), run(2, 0.0), run(1, 200.0));
    let ans = batch(&[&a, &b, &c, &a]);
    let ce = |i: usize| ans[i]["ce"].as_f64().expect("ce");
    assert!(ans.iter().all(|x| x["ok"] == true), "{ans:?}");
    assert_ne!(ce(0), ce(1), "another noise seed gives another run");
    assert_ne!(ce(0), ce(2), "the disturbance acts");
    assert_eq!(ce(0), ce(3));
}
