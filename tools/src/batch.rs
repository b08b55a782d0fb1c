//! `hydroarm batch`: a long-lived co-simulation worker. It loads the plant and controller FMUs
//! once, then reads one run description per line (JSON) on stdin and writes one line of
//! metrics (JSON) per run on stdout, in order, reusing the two instances (`fmi2Reset` between
//! runs). Only the metrics are kept, so a run costs its stepping loop plus a reset and the
//! parameter settings. This is the engine of `hydroarm-sweep` (tools/sweep).
//!
//! Input line (all but `method` optional; `set` as `hydroarm simulate --set`):
//! `{"id": 3, "method": "afsmc", "h": 0.001, "stop_time": 13.87, "scenario": "nominal",
//!   "set": {"plant.mass_scale": 1.1, "plant.friction_on": true},
//!   "tau_ext": {"amplitude": [7 x N m], "frequency_hz": [7 x Hz]},
//!   "noise": {"q_std": 1e-5, "dq_std": 1e-4, "seed": 42}}`
//! Output line: `{"id": 3, "ok": true, "method": ..., "ce": ..., "ec": ..., "rms_e": [7],
//! "max_e": [7], "peak_tau": [7], ..., "loop_wall_s": ..., "run_wall_s": ...}` or
//! `{"id": 3, "ok": false, "error": "..."}`; after a failed run the FMUs are loaded afresh.
//! Numbers are printed shortest-round-trip, so a reader gets the exact f64.

use crate::cosim::{self, LastRow, Pair, RunConfig};
use crate::perturbation::{ExternalTorque, SensorNoise};
use crate::series::ROW_LEN;
use crate::simulate::parse_scenario;
use anyhow::{anyhow, bail, Context as _};
use hydroarm_control::closed_loop::Scenario;
use hydroarm_control::Method;
use hydroarm_model::{Vec7, N};
use serde::Deserialize;
use std::collections::BTreeMap;
use std::io::{BufRead, Write};
use std::path::{Path, PathBuf};
use std::time::Instant;

#[derive(clap::Args, Debug, Clone)]
pub struct Args {
    /// Folder with the packaged FMUs.
    #[arg(long, default_value = "dist")]
    pub dist: PathBuf,
}

/// One run, as read from a line of stdin.
#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
struct Spec {
    /// Echoed in the answer.
    #[serde(default)]
    id: serde_json::Value,
    method: String,
    /// Communication step (s).
    #[serde(default = "default_h")]
    h: f64,
    stop_time: Option<f64>,
    scenario: Option<String>,
    /// Parameter overrides, applied in name order.
    #[serde(default)]
    set: BTreeMap<String, serde_json::Value>,
    tau_ext: Option<TauExtSpec>,
    noise: Option<NoiseSpec>,
}

fn default_h() -> f64 {
    1e-3
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
struct TauExtSpec {
    /// Per joint (N m).
    amplitude: [f64; N],
    /// Per joint (Hz).
    frequency_hz: [f64; N],
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
struct NoiseSpec {
    /// Standard deviation on q (rad) and on dq (rad/s).
    q_std: f64,
    dq_std: f64,
    seed: u64,
}

/// A JSON scalar as the text `Slave::set_text` parses.
fn value_text(name: &str, v: &serde_json::Value) -> anyhow::Result<String> {
    match v {
        serde_json::Value::Number(x) => Ok(x.to_string()),
        serde_json::Value::Bool(b) => Ok(b.to_string()),
        serde_json::Value::String(s) => Ok(s.clone()),
        _ => bail!("set.{name}: expected a number, a boolean or a string, got {v}"),
    }
}

/// The run of `spec`: its configuration, external torque and noise.
fn decode(spec: &Spec, dist: &Path) -> anyhow::Result<(RunConfig, Option<ExternalTorque>, Option<SensorNoise>)> {
    let method = Method::from_name(&spec.method).map_err(|e| anyhow!("method {:?}: {e}", spec.method))?;
    let scenario = match spec.scenario.as_deref() {
        None => Scenario::Nominal,
        Some("all") => bail!("scenario: one scenario per run, not all"),
        Some(s) => parse_scenario(s)?[0],
    };
    let mut cfg = RunConfig::new(method, scenario, dist);
    cfg.h = spec.h;
    cfg.stop_time = spec.stop_time;
    for (name, v) in &spec.set {
        cfg.overrides.push((name.clone(), value_text(name, v)?));
    }
    let tau_ext = match &spec.tau_ext {
        Some(t) => {
            if t.amplitude.iter().chain(&t.frequency_hz).any(|x| !x.is_finite()) {
                bail!("tau_ext: amplitudes and frequencies must be finite");
            }
            Some(ExternalTorque::sinusoids(Vec7::from(t.amplitude), Vec7::from(t.frequency_hz)))
        }
        None => None,
    };
    let noise = match &spec.noise {
        Some(n) => {
            if !(n.q_std >= 0.0 && n.dq_std >= 0.0 && n.q_std.is_finite() && n.dq_std.is_finite()) {
                bail!("noise: q_std and dq_std must be finite and >= 0");
            }
            Some(SensorNoise::new(n.q_std, n.dq_std, n.seed))
        }
        None => None,
    };
    Ok((cfg, tau_ext, noise))
}

/// The answer line to one input line.
fn answer(line: &str, pair: &mut Option<Pair>, dist: &Path, row: &mut LastRow) -> serde_json::Value {
    let t0 = Instant::now();
    let spec: Spec = match serde_json::from_str(line) {
        Ok(s) => s,
        Err(e) => return serde_json::json!({"id": null, "ok": false, "error": format!("bad run line: {e}")}),
    };
    let id = spec.id.clone();
    let res = (|| {
        let (cfg, tau_ext, mut noise) = decode(&spec, dist)?;
        if pair.is_none() {
            *pair = Some(Pair::load(dist, "batch")?);
        }
        let p = pair.as_mut().expect("loaded above");
        let o = p.run(&cfg, tau_ext.as_ref(), noise.as_mut(), row);
        if o.is_err() {
            // The instances may be in the Error state: the next run loads them afresh.
            *pair = None;
        }
        let o = o?;
        let mut js = serde_json::Map::new();
        js.insert("id".into(), id.clone());
        js.insert("ok".into(), true.into());
        js.insert("method".into(), cfg.method.name().into());
        js.insert("h".into(), cfg.h.into());
        js.insert("t_stop".into(), o.t_stop.into());
        js.extend(cosim::metrics_fields(&o.metrics));
        js.insert("loop_wall_s".into(), o.loop_wall.as_secs_f64().into());
        js.insert("run_wall_s".into(), t0.elapsed().as_secs_f64().into());
        Ok::<_, anyhow::Error>(serde_json::Value::Object(js))
    })();
    res.unwrap_or_else(|e| serde_json::json!({"id": id, "ok": false, "error": format!("{e:#}")}))
}

pub fn run(args: Args) -> anyhow::Result<()> {
    let mut pair = Some(Pair::load(&args.dist, "batch")?);
    let mut row = LastRow([0.0; ROW_LEN]);
    let stdin = std::io::stdin().lock();
    let mut out = std::io::stdout().lock();
    for line in stdin.lines() {
        let line = line.context("reading stdin")?;
        if line.trim().is_empty() {
            continue;
        }
        let js = answer(&line, &mut pair, &args.dist, &mut row);
        writeln!(out, "{js}").context("writing stdout")?;
        out.flush().context("writing stdout")?;
    }
    Ok(())
}
