//! The library's own in-process simulation of the plant (no FMU involved), as CSV on stdout,
//! for comparing the packaged FMU against it (tests/python/test_plant.py):
//!
//! `cargo run --release -p hydroarm-fmu-plant --example plant_reference -- STOP STEP [key=value ...]`
//!
//! Model::paper() with PlantConfig::default(), from waypoint 1 at rest, zero inputs held,
//! `plant::advance` once per communication step STEP (s) up to STOP (s). Options:
//! `friction_on=0|1`, `end_stops_on=0|1`, `h_max=S`, `h_contact=S`, `a3=X` (viscous friction on every joint,
//! N m s/rad). Columns: time, q[1..7], dq[1..7], energy; every number printed so that it
//! parses back to the same f64.
use hydroarm_model::plant::{self, PlantConfig, PlantInputs, PlantState};
use hydroarm_model::{params, Model, N};

fn main() -> Result<(), String> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let num = |s: &str| s.parse::<f64>().map_err(|e| format!("{s}: {e}"));
    let (stop, step) =
        match args.as_slice() {
            [a, b, ..] => (num(a)?, num(b)?),
            _ => return Err(
                "usage: plant_reference STOP STEP [friction_on=0|1] [end_stops_on=0|1] [h_max=S] [h_contact=S] [a3=X]"
                    .into(),
            ),
        };
    let mut model = Model::paper().with_uncertainty(0.0, 1.0).map_err(|e| e.to_string())?;
    let mut cfg = PlantConfig::default();
    for kv in &args[2..] {
        let (k, v) = kv.split_once('=').ok_or_else(|| format!("{kv}: expected key=value"))?;
        match k {
            "friction_on" => cfg.friction_on = v != "0",
            "end_stops_on" => cfg.end_stops_on = v != "0",
            "h_max" => cfg.h_max = num(v)?,
            "h_contact" => cfg.h_contact = num(v)?,
            "a3" => (0..N).for_each(|i| model.friction.a[i][2] = v.parse().unwrap_or(model.friction.a[i][2])),
            _ => return Err(format!("unknown option {k}")),
        }
    }
    let mut s = PlantState::at_rest(params::paper_waypoints()[0]);
    let inputs = PlantInputs::default();
    let n = (stop / step).round() as usize;
    let row = |t: f64, s: &PlantState| {
        let mut line = format!("{t}");
        for x in s.q.iter().chain(s.dq.iter()) {
            line.push_str(&format!(",{x:e}"));
        }
        line.push_str(&format!(",{:e}", plant::energy(&model, &cfg, s)));
        println!("{line}");
    };
    let head: Vec<String> = (1..=N).map(|i| format!("q[{i}]")).chain((1..=N).map(|i| format!("dq[{i}]"))).collect();
    println!("time,{},energy", head.join(","));
    row(0.0, &s);
    for k in 0..n {
        plant::advance(&model, &cfg, &mut s, &inputs, step).map_err(|e| format!("step {k}: {e}"))?;
        row((k + 1) as f64 * step, &s);
    }
    Ok(())
}
