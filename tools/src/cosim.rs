//! The co-simulation master: the plant and controller FMUs loaded from their `.fmu` archives
//! through `hydroarm-fmi-host` (unzip, `dlopen`, the real FMI 2.0 C ABI) and coupled at a fixed
//! communication step h.
//!
//! Step sequence (the same as `hydroarm_control::closed_loop::simulate`, which this run must
//! reproduce), k = 0..=n, n = round(t_stop / h), t_k = k h as a product:
//! 1. plant `fmi2GetReal(q, dq, tau_f)` at t_k;
//! 2. controller `fmi2SetReal(q, dq)` (plus the sensor noise of `hydroarm batch`, if any);
//! 3. controller `fmi2GetReal(tau, q_d, dq_d, ddq_d, e, s, F_obs, F_fuzzy)` (direct feedthrough);
//! 4. record sample k and the metrics (CE/EC on the 10 ms instants up to the trajectory end,
//!    RMS/max |e| from 0.2 s, peak |tau|, observer error from 1 s);
//! 5. stop if k = n; plant `fmi2SetReal(tau, tau_ext(t_k))` (cylinder forces stay 0: the
//!    controller's `cylN.F` outputs are not coupled, else the torque would act twice);
//! 6. `fmi2DoStep(t_k, h)` on the plant, then on the controller (its inputs are held).
//!
//! A [`Pair`] of instances serves any number of runs (`fmi2Reset` between them): `hydroarm
//! simulate` loads one per run, `hydroarm batch` one per process.
//!
//! Nothing is allocated inside the loop: value-reference arrays, value buffers and the
//! recorded series are sized before it.

use crate::perturbation::{ExternalTorque, SensorNoise};
use crate::series::{group, Group, Row, Series};
use anyhow::{anyhow, bail, Context as _};
use hydroarm_control::closed_loop::{ClosedLoopConfig, RunMetrics, Scenario};
use hydroarm_control::Method;
use hydroarm_fmi_host::{BaseType, Causality, Fmu, Instance, ModelDescription};
use hydroarm_model::metrics::is_sample_instant;
use hydroarm_model::trajectory::Trajectory;
use hydroarm_model::{Vec7, N};
use hydroarm_planning::plan_file::PlanFile;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// Model identifiers (file stems in dist/) of the two coupled FMUs.
pub const PLANT_ID: &str = "hydroarm_plant";
pub const CONTROLLER_ID: &str = "hydroarm_controller";
/// Plant mass scale of the robustness scenario (as `closed_loop::ClosedLoopConfig::scenario`).
pub const ROBUSTNESS_MASS_SCALE: f64 = 1.1;
/// Start of the RMS/max error statistics (s) and of the observer error statistics (s).
pub const T_STATS_FROM: f64 = 0.2;
pub const T_OBSERVER_FROM: f64 = 1.0;

/// One Co-Simulation instance of a loaded FMU (the instance keeps the library and the
/// unpacked directory alive, and frees itself on drop).
pub struct Slave {
    pub inst: Instance,
    pub label: String,
}

impl Slave {
    /// Unzip and load `fmu`, instantiate it for Co-Simulation under `label`.
    pub fn load(fmu: &Path, label: &str) -> anyhow::Result<Self> {
        let loaded = Fmu::open(fmu).with_context(|| format!("{}: cannot load it", fmu.display()))?;
        let inst = loaded.instantiate(label, false)?;
        Ok(Slave { inst, label: label.to_string() })
    }

    pub fn description(&self) -> &ModelDescription {
        self.inst.fmu().description()
    }

    fn has(&self, name: &str) -> bool {
        self.description().variable(name).is_some()
    }

    /// Value references of the Reals `base[1]..base[7]`.
    pub fn vrs7(&self, base: &str) -> anyhow::Result<[u32; N]> {
        let mut out = [0u32; N];
        for (i, o) in out.iter_mut().enumerate() {
            *o = self.description().value_reference(&format!("{base}[{}]", i + 1), BaseType::Real)?;
        }
        Ok(out)
    }

    pub fn set_real(&mut self, name: &str, value: f64) -> anyhow::Result<()> {
        self.inst.set(name, value).with_context(|| format!("{}: fmi2SetReal({name} = {value})", self.label))
    }

    /// Set `name` from text according to its type: Real and Integer as numbers, Boolean as
    /// true/false/1/0, Enumeration as its integer code or, for `method`, a method name.
    pub fn set_text(&mut self, name: &str, value: &str) -> anyhow::Result<()> {
        let v = self.description().find(name)?.clone();
        if !matches!(v.causality, Causality::Parameter | Causality::Input) {
            bail!("{}: {name} has causality {:?}: only parameters and inputs can be set", self.label, v.causality);
        }
        let bad = |e: &dyn std::fmt::Display| anyhow!("{}: {name} = {value:?}: {e}", self.label);
        let res = match v.base_type {
            BaseType::Real => {
                let x: f64 = value.parse().map_err(|e| bad(&e))?;
                self.inst.set(name, x)
            }
            BaseType::Integer | BaseType::Enumeration => {
                let x: i32 = match value.parse() {
                    Ok(x) => x,
                    Err(_) if name == "method" => Method::from_name(value).map_err(|e| bad(&e))?.code(),
                    Err(e) => return Err(bad(&e)),
                };
                self.inst.set(name, x)
            }
            BaseType::Boolean => {
                let x = match value {
                    "true" | "1" => true,
                    "false" | "0" => false,
                    _ => return Err(bad(&"expected true/false/1/0")),
                };
                self.inst.set(name, x)
            }
            BaseType::String => bail!("{}: String variable {name} cannot be set with --set", self.label),
        };
        res.with_context(|| format!("{}: setting {name} = {value}", self.label))
    }
}

/// Everything one run needs.
#[derive(Debug, Clone)]
pub struct RunConfig {
    pub method: Method,
    pub scenario: Scenario,
    /// Communication step (s).
    pub h: f64,
    /// Stop time (s); None: the trajectory's end.
    pub stop_time: Option<f64>,
    /// Waypoints and segment times for the controller (and the plant's initial state).
    pub plan: Option<PlanFile>,
    /// `NAME=VALUE` overrides, NAME optionally prefixed `plant.` / `controller.`.
    pub overrides: Vec<(String, String)>,
    /// Folder holding hydroarm_plant.fmu and hydroarm_controller.fmu.
    pub dist: PathBuf,
}

impl RunConfig {
    pub fn new(method: Method, scenario: Scenario, dist: &Path) -> Self {
        RunConfig {
            method,
            scenario,
            h: 1e-3,
            stop_time: None,
            plan: None,
            overrides: Vec::new(),
            dist: dist.to_path_buf(),
        }
    }

    /// File-name tag of the run: `<method>_<scenario>`, plus `_h<ms>ms` unless h = 1 ms.
    pub fn tag(&self) -> String {
        tag(self.method, self.scenario, self.h)
    }

    pub fn trajectory(&self) -> anyhow::Result<Trajectory> {
        match &self.plan {
            Some(p) => p.trajectory().map_err(|e| anyhow!("plan: {e}")),
            None => Ok(Trajectory::paper()),
        }
    }
}

/// The split of the loop's wall time between the FMUs is measured on every `SPLIT_EVERY`-th
/// communication step (six clock reads there, none on the others).
pub const SPLIT_EVERY: usize = 8;

/// Sampled wall time of one kind of call: the sum over the timed steps and their count.
#[derive(Debug, Clone, Copy, Default)]
struct Sampled {
    sum: Duration,
    steps: u32,
}

impl Sampled {
    fn add(&mut self, d: Duration) {
        self.sum += d;
        self.steps += 1;
    }
    /// The sum scaled from the timed steps to `all` steps.
    fn scaled(&self, all: usize) -> Duration {
        if self.steps == 0 {
            Duration::ZERO
        } else {
            self.sum.mul_f64(all as f64 / self.steps as f64)
        }
    }
}

/// Result of one run.
#[derive(Debug, Clone)]
pub struct RunResult {
    pub method: Method,
    pub scenario: Scenario,
    pub h: f64,
    pub t_stop: f64,
    pub series: Series,
    pub metrics: RunMetrics,
    /// Wall time of the stepping loop alone (s).
    pub loop_wall: Duration,
    /// Wall time inside the plant's / the controller's FMI calls (get, set, doStep), from
    /// the calls of every [`SPLIT_EVERY`]-th step scaled to all steps (reading the clock
    /// around every call would cost ~1 % of the loop).
    pub plant_wall: Duration,
    pub controller_wall: Duration,
    /// Wall time including unzip, load, instantiate and initialisation (s).
    pub total_wall: Duration,
}

impl RunResult {
    /// Simulated time / loop wall time.
    pub fn real_time_factor(&self) -> f64 {
        self.t_stop / self.loop_wall.as_secs_f64().max(1e-12)
    }
    pub fn tag(&self) -> String {
        tag(self.method, self.scenario, self.h)
    }
}

/// `<method>_<scenario>`, plus `_h<ms>ms` unless h = 1 ms.
pub fn tag(method: Method, scenario: Scenario, h: f64) -> String {
    let base = format!("{}_{}", method.name(), scenario.name());
    if (h - 1e-3).abs() < 1e-15 {
        base
    } else {
        format!("{base}_h{}ms", h * 1e3)
    }
}

fn split_override<'a>(name: &'a str, plant: &Slave, ctrl: &Slave) -> anyhow::Result<(bool, &'a str)> {
    if let Some(n) = name.strip_prefix("plant.") {
        if plant.has(n) {
            return Ok((true, n));
        }
    }
    if let Some(n) = name.strip_prefix("controller.") {
        if ctrl.has(n) {
            return Ok((false, n));
        }
    }
    match (plant.has(name), ctrl.has(name)) {
        (true, false) => Ok((true, name)),
        (false, true) => Ok((false, name)),
        (true, true) => bail!("{name:?} exists in both FMUs: write plant.{name} or controller.{name}"),
        (false, false) => bail!("no variable {name:?} in {PLANT_ID} or {CONTROLLER_ID}"),
    }
}

/// Where the loop writes the row of instant k: the whole series, or one reused row when only
/// the metrics are kept (`hydroarm batch`).
pub trait Recorder {
    fn row_mut(&mut self, k: usize) -> &mut Row;
}

impl Recorder for Series {
    fn row_mut(&mut self, k: usize) -> &mut Row {
        Series::row_mut(self, k)
    }
}

/// A single row, overwritten at every instant.
pub struct LastRow(pub Row);

impl Recorder for LastRow {
    fn row_mut(&mut self, _k: usize) -> &mut Row {
        &mut self.0
    }
}

/// The figures of one run of the loop.
#[derive(Debug, Clone)]
pub struct Outcome {
    /// n h (s).
    pub t_stop: f64,
    pub metrics: RunMetrics,
    pub loop_wall: Duration,
    pub plant_wall: Duration,
    pub controller_wall: Duration,
}

/// The plant and controller instances of one master with the value references of the
/// coupling: loaded once, reused by any number of runs (`fmi2Reset` between two runs).
pub struct Pair {
    plant: Slave,
    ctrl: Slave,
    plant_in_vr: [u32; 2 * N],
    ctrl_in_vr: [u32; 2 * N],
    plant_out_vr: Vec<u32>,
    ctrl_out_vr: Vec<u32>,
    /// A run has used the instances: the next one resets them first.
    used: bool,
}

impl Pair {
    /// Unzip and load the two FMUs of `dist`, instantiate them as `plant_<tag>`, `controller_<tag>`.
    pub fn load(dist: &Path, tag: &str) -> anyhow::Result<Self> {
        let plant_fmu = dist.join(format!("{PLANT_ID}.fmu"));
        let ctrl_fmu = dist.join(format!("{CONTROLLER_ID}.fmu"));
        for f in [&plant_fmu, &ctrl_fmu] {
            if !f.exists() {
                bail!(
                    "{} not found: run `cargo run --release --bin hydroarm -- package --out {}`",
                    f.display(),
                    dist.display()
                );
            }
        }
        let plant = Slave::load(&plant_fmu, &format!("plant_{tag}"))?;
        let ctrl = Slave::load(&ctrl_fmu, &format!("controller_{tag}"))?;
        let mut plant_in_vr = [0u32; 2 * N];
        plant_in_vr[..N].copy_from_slice(&plant.vrs7("tau")?);
        plant_in_vr[N..].copy_from_slice(&plant.vrs7("tau_ext")?);
        let mut ctrl_in_vr = [0u32; 2 * N];
        ctrl_in_vr[..N].copy_from_slice(&ctrl.vrs7("q")?);
        ctrl_in_vr[N..].copy_from_slice(&ctrl.vrs7("dq")?);
        // Each FMU's outputs are read straight into the row of the instant (see crate::series):
        // the value references in the order of the row's groups.
        let out_vr = |fmu: &Slave, groups: &[Group]| -> anyhow::Result<Vec<u32>> {
            let mut vr = Vec::with_capacity(groups.len() * N);
            for g in groups {
                vr.extend_from_slice(&fmu.vrs7(g.name())?);
            }
            Ok(vr)
        };
        let plant_out_vr = out_vr(&plant, &Group::PLANT_OUT)?;
        let ctrl_out_vr = out_vr(&ctrl, &Group::CONTROLLER_OUT)?;
        Ok(Pair { plant, ctrl, plant_in_vr, ctrl_in_vr, plant_out_vr, ctrl_out_vr, used: false })
    }

    /// Set the run's parameters (method, scenario, plan, the overrides), initialise both FMUs.
    fn prepare(&mut self, cfg: &RunConfig, traj: &Trajectory) -> anyhow::Result<()> {
        let (plant, ctrl) = (&mut self.plant, &mut self.ctrl);
        if self.used {
            plant.inst.check(plant.inst.reset(), "fmi2Reset")?;
            ctrl.inst.check(ctrl.inst.reset(), "fmi2Reset")?;
        }
        self.used = true;
        // Parameters: method, scenario, plan, then the user's overrides (last word).
        ctrl.set_text("method", &cfg.method.code().to_string())?;
        if cfg.scenario == Scenario::Robustness {
            plant.set_real("mass_scale", ROBUSTNESS_MASS_SCALE)?;
        }
        if let Some(p) = &cfg.plan {
            if p.waypoints.len() > 8 {
                bail!("plan has {} waypoints; the controller FMU holds at most 8", p.waypoints.len());
            }
            for (j, w) in p.waypoints.iter().enumerate() {
                for (i, x) in w.iter().enumerate() {
                    ctrl.set_real(&format!("wp[{}].q[{}]", j + 1, i + 1), *x)?;
                }
            }
            for (s, t) in p.t_seg.iter().enumerate() {
                ctrl.set_real(&format!("t_seg[{}]", s + 1), *t)?;
            }
            ctrl.set_text("n_seg", &p.t_seg.len().to_string())?;
        }
        // The plant starts at the reference's first point, at rest (as closed_loop does).
        let s0 = traj.sample(0.0);
        for i in 0..N {
            plant.set_real(&format!("q0[{}]", i + 1), s0.q[i])?;
            plant.set_real(&format!("dq0[{}]", i + 1), 0.0)?;
        }
        for (name, value) in &cfg.overrides {
            let (is_plant, n) = split_override(name, plant, ctrl)?;
            if is_plant {
                plant.set_text(n, value)?
            } else {
                ctrl.set_text(n, value)?
            }
        }
        plant.inst.initialize(0.0, None)?;
        ctrl.inst.initialize(0.0, None)?;
        Ok(())
    }

    /// Run one co-simulation (sequence in the module docs) into `rec`, which holds at least
    /// round(t_stop / h) + 1 rows unless it is a [`LastRow`]. `tau_ext` is the external torque
    /// on the plant (default: the scenario's); `noise` perturbs the q, dq the controller is
    /// given (the recorded q, dq and the error metrics stay the true ones).
    pub fn run<R: Recorder>(
        &mut self,
        cfg: &RunConfig,
        tau_ext: Option<&ExternalTorque>,
        mut noise: Option<&mut SensorNoise>,
        rec: &mut R,
    ) -> anyhow::Result<Outcome> {
        if !(cfg.h.is_finite() && cfg.h > 0.0) {
            bail!("bad communication step {}", cfg.h);
        }
        let traj = cfg.trajectory()?;
        let t_traj = traj.duration();
        let t_stop = cfg.stop_time.unwrap_or(t_traj);
        if !(t_stop.is_finite() && t_stop >= 0.0) {
            bail!("bad stop time {t_stop}");
        }
        // The disturbance of the scenario, exactly as the in-process closed loop builds it.
        let scenario_torque = ExternalTorque::Scenario(
            ClosedLoopConfig::scenario(cfg.scenario, &traj).map_err(|e| anyhow!("scenario: {e}"))?.disturbance,
        );
        let disturbance = tau_ext.unwrap_or(&scenario_torque);
        self.prepare(cfg, &traj)?;
        let Pair { plant, ctrl, plant_in_vr, ctrl_in_vr, plant_out_vr, ctrl_out_vr, .. } = self;

        let plant_out = Group::span(Group::PLANT_OUT[0], Group::PLANT_OUT[2]);
        let ctrl_in = Group::span(Group::Q, Group::Dq);
        let ctrl_out = Group::span(Group::CONTROLLER_OUT[0], Group::CONTROLLER_OUT[7]);
        let mut up = [0.0f64; 2 * N];
        let mut measured = [0.0f64; 2 * N];

        let h = cfg.h;
        let n = (t_stop / h).round() as usize;
        let mut m = RunMetrics::default();
        let mut obs_sq = Vec7::zeros();
        let loop_start = Instant::now();
        // [plant get, controller set + get] at n + 1 instants, [plant set + doStep, controller
        // doStep] at n: sampled on every SPLIT_EVERY-th step.
        let [mut plant_get, mut ctrl_get, mut plant_step, mut ctrl_step] = [Sampled::default(); 4];
        for k in 0..=n {
            let t = k as f64 * h;
            let timed = k % SPLIT_EVERY == 0;
            let row = rec.row_mut(k);
            row[0] = t;
            let c0 = timed.then(Instant::now);
            let st = plant.inst.get_real(plant_out_vr, &mut row[plant_out.clone()]);
            plant.inst.check(st, "fmi2GetReal").with_context(|| format!("at t = {t}"))?;
            let c1 = timed.then(Instant::now);
            let sensed = match noise.as_deref_mut() {
                Some(nz) => {
                    measured.copy_from_slice(&row[ctrl_in.clone()]);
                    nz.perturb(&mut measured);
                    &measured[..]
                }
                None => &row[ctrl_in.clone()],
            };
            let st = ctrl.inst.set_real(ctrl_in_vr, sensed);
            ctrl.inst.check(st, "fmi2SetReal").with_context(|| format!("at t = {t}"))?;
            let st = ctrl.inst.get_real(ctrl_out_vr, &mut row[ctrl_out.clone()]);
            ctrl.inst.check(st, "fmi2GetReal").with_context(|| format!("at t = {t}"))?;
            if let (Some(c0), Some(c1)) = (c0, c1) {
                plant_get.add(c1 - c0);
                ctrl_get.add(c1.elapsed());
            }
            let tau_ext = disturbance.at(t);
            row[Group::TauExt.cols()].copy_from_slice(tau_ext.as_slice());
            let v = |g| Vec7::from(*group(row, g));
            let (tau, f_obs) = (v(Group::Tau), v(Group::FObs));
            // With sensor noise the controller's e is the measured error: the true one is q - q_d.
            let e = if noise.is_some() { v(Group::Q) - v(Group::QD) } else { v(Group::E) };
            let f_true = v(Group::TauF) - tau_ext;
            // Metrics, as closed_loop::simulate computes them.
            if is_sample_instant(k, h) && t <= t_traj + 1e-9 {
                m.paper.add(&e, &tau);
            }
            if t >= T_STATS_FROM - 1e-12 {
                m.error.add(&e);
            }
            if t >= T_OBSERVER_FROM - 1e-12 {
                let d = f_obs - f_true;
                obs_sq += d.component_mul(&d);
                m.observer_count += 1;
            }
            for i in 0..N {
                m.peak_tau[i] = m.peak_tau[i].max(tau[i].abs());
            }
            if k == n {
                break;
            }
            up[..N].copy_from_slice(tau.as_slice());
            up[N..].copy_from_slice(tau_ext.as_slice());
            let c2 = timed.then(Instant::now);
            let st = plant.inst.set_real(plant_in_vr, &up);
            plant.inst.check(st, "fmi2SetReal").with_context(|| format!("at t = {t}"))?;
            let st = plant.inst.do_step(t, h, true);
            plant.inst.check(st, "fmi2DoStep").with_context(|| format!("from t = {t} over h = {h}"))?;
            let c3 = timed.then(Instant::now);
            let st = ctrl.inst.do_step(t, h, true);
            ctrl.inst.check(st, "fmi2DoStep").with_context(|| format!("from t = {t} over h = {h}"))?;
            if let (Some(c2), Some(c3)) = (c2, c3) {
                plant_step.add(c3 - c2);
                ctrl_step.add(c3.elapsed());
            }
        }
        let loop_wall = loop_start.elapsed();
        if m.observer_count > 0 {
            m.observer_rms_error = (obs_sq / m.observer_count as f64).map(f64::sqrt);
        }
        plant.inst.check(plant.inst.terminate(), "fmi2Terminate")?;
        ctrl.inst.check(ctrl.inst.terminate(), "fmi2Terminate")?;
        Ok(Outcome {
            t_stop: n as f64 * h,
            metrics: m,
            loop_wall,
            plant_wall: plant_get.scaled(n + 1) + plant_step.scaled(n),
            controller_wall: ctrl_get.scaled(n + 1) + ctrl_step.scaled(n),
        })
    }
}

/// Run one co-simulation (sequence in the module docs) on freshly loaded FMUs, recording
/// every instant.
pub fn run(cfg: &RunConfig) -> anyhow::Result<RunResult> {
    let t0_wall = Instant::now();
    let tag = cfg.tag();
    let res = (|| {
        let traj = cfg.trajectory()?;
        let n = (cfg.stop_time.unwrap_or(traj.duration()) / cfg.h).round();
        if !(n.is_finite() && n >= 0.0) {
            bail!("bad stop time or communication step (h = {})", cfg.h);
        }
        let mut pair = Pair::load(&cfg.dist, &tag)?;
        let mut rec = Series::zeroed(n as usize + 1);
        let o = pair.run(cfg, None, None, &mut rec)?;
        drop(pair);
        Ok(RunResult {
            method: cfg.method,
            scenario: cfg.scenario,
            h: cfg.h,
            t_stop: o.t_stop,
            series: rec,
            metrics: o.metrics,
            loop_wall: o.loop_wall,
            plant_wall: o.plant_wall,
            controller_wall: o.controller_wall,
            total_wall: t0_wall.elapsed(),
        })
    })();
    res.with_context(|| format!("run {tag}"))
}

/// The figures of merit of `m` as JSON fields (full precision).
pub fn metrics_fields(m: &RunMetrics) -> serde_json::Map<String, serde_json::Value> {
    let v = |x: &Vec7| serde_json::Value::from(x.iter().copied().collect::<Vec<f64>>());
    let mut o = serde_json::Map::new();
    o.insert("ce".into(), m.paper.ce.into());
    o.insert("ec".into(), m.paper.ec.into());
    o.insert("samples".into(), m.paper.samples.into());
    o.insert("rms_e".into(), v(&m.error.rms()));
    o.insert("max_e".into(), v(&m.error.max_abs));
    o.insert("peak_tau".into(), v(&m.peak_tau));
    o.insert("observer_rms_error".into(), v(&m.observer_rms_error));
    o
}

/// The run's figures of merit as JSON (full precision; read back by the tests).
pub fn metrics_json(r: &RunResult) -> serde_json::Value {
    let mut o = serde_json::Map::new();
    o.insert("method".into(), r.method.name().into());
    o.insert("scenario".into(), r.scenario.name().into());
    o.insert("h".into(), r.h.into());
    o.insert("t_stop".into(), r.t_stop.into());
    o.extend(metrics_fields(&r.metrics));
    o.insert("loop_wall_s".into(), r.loop_wall.as_secs_f64().into());
    o.insert("plant_calls_wall_s".into(), r.plant_wall.as_secs_f64().into());
    o.insert("controller_calls_wall_s".into(), r.controller_wall.as_secs_f64().into());
    o.insert("total_wall_s".into(), r.total_wall.as_secs_f64().into());
    o.insert("real_time_factor".into(), r.real_time_factor().into());
    serde_json::Value::Object(o)
}
