//! In-process closed loop (library plant + controller) metrics as one JSON line, full precision
//! (`{:?}` of f64 is the shortest round-trip representation), for the fmpy harness to compare
//! against (`tests/python/test_cosim.py`):
//!
//! `cargo run --release -p hydroarm-control --example closed_loop_json -- --method afsmc
//!  --scenario nominal --step 0.001 [--t-end 13.87]`
//!
//! prints `{"method":..,"scenario":..,"step":..,"n":..,"samples":..,"ce":..,"ec":..,
//! "rms":[7],"max":[7],"peak_tau":[7]}`. Errors go to stderr with exit code 2.
use hydroarm_control::closed_loop::{simulate, ClosedLoopConfig, Scenario};
use hydroarm_control::{Controller, ControllerParams, Method};
use hydroarm_model::{trajectory::Trajectory, Model, Vec7};

fn scenario_from_name(name: &str) -> Option<Scenario> {
    Scenario::ALL.iter().copied().find(|s| s.name() == name)
}

fn json_vec(v: &Vec7) -> String {
    let items: Vec<String> = v.iter().map(|x| format!("{x:?}")).collect();
    format!("[{}]", items.join(","))
}

fn run(args: &[String]) -> Result<String, String> {
    let mut method = Method::Afsmc;
    let mut scenario = Scenario::Nominal;
    let mut step = 1e-3;
    let mut t_end: Option<f64> = None;
    let mut it = args.iter();
    while let Some(key) = it.next() {
        let val = it.next().ok_or_else(|| format!("{key} needs a value"))?;
        match key.as_str() {
            "--method" => method = Method::from_name(val).map_err(|e| e.to_string())?,
            "--scenario" => scenario = scenario_from_name(val).ok_or_else(|| format!("unknown scenario {val}"))?,
            "--step" => step = val.parse().map_err(|e| format!("--step {val}: {e}"))?,
            "--t-end" => t_end = Some(val.parse().map_err(|e| format!("--t-end {val}: {e}"))?),
            _ => return Err(format!("unknown option {key} (--method, --scenario, --step, --t-end)")),
        }
    }
    let traj = Trajectory::paper();
    let params = ControllerParams::paper(method).map_err(|e| e.to_string())?;
    let mut c = Controller::new(Model::paper(), params, traj.clone()).map_err(|e| e.to_string())?;
    let mut cfg = ClosedLoopConfig::scenario(scenario, &traj).map_err(|e| e.to_string())?;
    cfg.h = step;
    if let Some(t) = t_end {
        cfg.t_end = t;
    }
    let r = simulate(&mut c, &cfg).map_err(|e| e.to_string())?;
    let m = &r.metrics;
    Ok(format!(
        "{{\"method\":\"{}\",\"scenario\":\"{}\",\"step\":{:?},\"n\":{},\"samples\":{},\"ce\":{:?},\"ec\":{:?},\
         \"rms\":{},\"max\":{},\"peak_tau\":{}}}",
        method.name(),
        scenario.name(),
        step,
        r.t.len(),
        m.paper.samples,
        m.paper.ce,
        m.paper.ec,
        json_vec(&m.error.rms()),
        json_vec(&m.error.max_abs),
        json_vec(&m.peak_tau)
    ))
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match run(&args) {
        Ok(line) => println!("{line}"),
        Err(e) => {
            eprintln!("closed_loop_json: {e}");
            std::process::exit(2);
        }
    }
}
