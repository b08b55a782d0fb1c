//! In-process co-simulation of the library plant and the sampled controller: the reference
//! every FMU-based run (fmpy harness, Rust master) is compared against.
//!
//! Exact step sequence, communication step h, k = 0, 1, ..., n with n = round(t_end / h),
//! t_k = k h (computed as a product, never accumulated):
//! 1. read the plant state (q, dq) at t_k;
//! 2. `out = controller.outputs(t_k, q, dq)`;
//! 3. record the sample k (q, dq, out, tau_ext(t_k), true lumped disturbance
//!    `F_true = Ff(dq) - tau_ext(t_k)` with Ff the plant's friction (0 if friction is off));
//!    metrics: CE/EC on 10 ms instants (`is_sample_instant(k, h)`) with t_k <= t_metrics_end,
//!    RMS/max |e| on every step with t_k >= t_stats_from, peak |tau| on every step;
//! 4. if k == n stop; else plant inputs `tau = out.tau()` (joint torques; cylinder force inputs
//!    0, the cylinder force outputs are not fed back), `tau_ext = tau_ext(t_k)` held over the
//!    step;
//! 5. `plant::advance(plant_model, plant_cfg, state, inputs, h)`;
//! 6. `controller.advance(t_k, h, q, dq)` with the (q, dq) read in step 1.
//!
//! Nothing is random; the result is bit-reproducible on one machine.

use crate::controller::{ControlOutputs, Controller};
use crate::method::Method;
use crate::params::ControllerParams;
use hydroarm_model::metrics::{is_sample_instant, ErrorStats, PaperMetrics};
use hydroarm_model::plant::{self, PlantConfig, PlantInputs, PlantState};
use hydroarm_model::trajectory::Trajectory;
use hydroarm_model::{Model, ModelError, Vec7, N};

/// External disturbance torque applied to the plant (N m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Disturbance {
    None,
    /// `amplitude_i sin(omega t)`.
    Sinusoid {
        amplitude: Vec7,
        omega: f64,
    },
    /// Constant torque.
    Constant(Vec7),
}

impl Disturbance {
    /// Torque at time t (s).
    pub fn at(&self, t: f64) -> Vec7 {
        match self {
            Disturbance::None => Vec7::zeros(),
            Disturbance::Sinusoid { amplitude, omega } => amplitude * (omega * t).sin(),
            Disturbance::Constant(v) => *v,
        }
    }
}

/// The scenarios of the paper's evaluation: nominal, robustness, observer check.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Scenario {
    /// Paper scenario: nominal plant, friction on.
    Nominal,
    /// Plant with mass scale 1.1 on every link and `0.05 tau_max_i sin(pi t)` on every joint.
    Robustness,
    /// Nominal plant with a constant external torque `+-0.1 tau_max_i` (signs +, -, +, ...).
    ObserverCheck,
}

impl Scenario {
    pub const ALL: [Scenario; 3] = [Scenario::Nominal, Scenario::Robustness, Scenario::ObserverCheck];
    pub fn name(self) -> &'static str {
        match self {
            Scenario::Nominal => "nominal",
            Scenario::Robustness => "robustness",
            Scenario::ObserverCheck => "observer_check",
        }
    }
}

/// Everything the closed loop needs besides the controller.
#[derive(Debug, Clone)]
pub struct ClosedLoopConfig {
    /// Communication step (s), default 1 ms.
    pub h: f64,
    /// End time (s), default the trajectory duration (13.87 s).
    pub t_end: f64,
    /// The plant's model (may differ from the controller's nominal one).
    pub plant_model: Model,
    pub plant_cfg: PlantConfig,
    /// Initial plant state; default waypoint 1 at rest.
    pub initial: PlantState,
    pub disturbance: Disturbance,
    /// Last instant included in CE/EC (s), default 13.87 s.
    pub t_metrics_end: f64,
    /// First instant of the RMS/max error statistics (s), default 0.2 s.
    pub t_stats_from: f64,
    /// First instant of the observer error statistics (s), default 1 s.
    pub t_observer_from: f64,
}

/// Plant switches used by every scenario: the plant's defaults for its model
/// (`PlantConfig::for_model`: friction on, end stops on and tuned to the model's inertia,
/// internal RKN4 steps of at most 1 ms, 0.5 ms where a stop acts). The reference stays inside the joint ranges, so the stops
/// exert exactly zero torque.
pub fn default_plant_config(plant_model: &Model) -> PlantConfig {
    PlantConfig::for_model(plant_model)
}

impl ClosedLoopConfig {
    /// Configuration of `scenario` for `trajectory` (starts at its first point at rest).
    pub fn scenario(scenario: Scenario, trajectory: &Trajectory) -> Result<Self, ModelError> {
        let nominal = Model::paper();
        let tau_max = nominal.limits.tau_max;
        let (plant_model, disturbance) = match scenario {
            Scenario::Nominal => (nominal, Disturbance::None),
            Scenario::Robustness => (
                nominal.with_uncertainty(0.0, 1.1)?,
                Disturbance::Sinusoid { amplitude: tau_max * 0.05, omega: std::f64::consts::PI },
            ),
            Scenario::ObserverCheck => {
                (nominal, Disturbance::Constant(Vec7::from_fn(|i, _| if i % 2 == 0 { 0.1 } else { -0.1 } * tau_max[i])))
            }
        };
        let s0 = trajectory.sample(0.0);
        let t_end = trajectory.duration();
        let plant_cfg = default_plant_config(&plant_model);
        Ok(ClosedLoopConfig {
            h: 1e-3,
            t_end,
            plant_model,
            plant_cfg,
            initial: PlantState { q: s0.q, dq: Vec7::zeros() },
            disturbance,
            t_metrics_end: t_end,
            t_stats_from: 0.2,
            t_observer_from: 1.0,
        })
    }
}

/// Figures of merit of one run.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RunMetrics {
    /// Paper-style CE (rad) and EC (N m), 10 ms sampling over [0, t_metrics_end].
    pub paper: PaperMetrics,
    /// RMS and max |e| per joint over t >= t_stats_from (every step).
    pub error: ErrorStats,
    /// Peak |tau| per joint (N m), every step.
    pub peak_tau: Vec7,
    /// RMS of F_obs - F_true per joint over t >= t_observer_from (N m).
    pub observer_rms_error: Vec7,
    /// Samples counted in observer_rms_error.
    pub observer_count: usize,
}

/// Time series of one run, one entry per communication instant t_k, k = 0..=n.
#[derive(Debug, Clone, Default)]
pub struct Record {
    pub t: Vec<f64>,
    pub q: Vec<Vec7>,
    pub dq: Vec<Vec7>,
    pub q_d: Vec<Vec7>,
    pub dq_d: Vec<Vec7>,
    pub tau: Vec<Vec7>,
    pub e: Vec<Vec7>,
    pub s: Vec<Vec7>,
    pub f_obs: Vec<Vec7>,
    pub f_fuzzy: Vec<Vec7>,
    pub tau_ext: Vec<Vec7>,
    /// True lumped disturbance Ff(dq) - tau_ext (N m), same convention as f_obs.
    pub f_true: Vec<Vec7>,
    pub metrics: RunMetrics,
}

impl Record {
    fn push(&mut self, t: f64, st: &PlantState, out: &ControlOutputs, tau_ext: Vec7, f_true: Vec7) {
        self.t.push(t);
        self.q.push(st.q);
        self.dq.push(st.dq);
        self.q_d.push(out.q_d());
        self.dq_d.push(out.dq_d());
        self.tau.push(out.tau());
        self.e.push(out.e());
        self.s.push(out.s());
        self.f_obs.push(out.f_obs());
        self.f_fuzzy.push(out.f_fuzzy());
        self.tau_ext.push(tau_ext);
        self.f_true.push(f_true);
    }

    /// Write the series as CSV (header: t, q1..q7, q_d1.., tau.., e.., s.., f_obs.., f_fuzzy..,
    /// f_true..).
    pub fn write_csv(&self, path: &std::path::Path) -> std::io::Result<()> {
        use std::io::Write;
        let mut w = std::io::BufWriter::new(std::fs::File::create(path)?);
        let groups = ["q", "q_d", "tau", "e", "s", "f_obs", "f_fuzzy", "f_true"];
        let mut header = vec!["t".to_string()];
        for g in groups {
            for i in 1..=N {
                header.push(format!("{g}{i}"));
            }
        }
        writeln!(w, "{}", header.join(","))?;
        for k in 0..self.t.len() {
            let mut row = vec![format!("{:.6}", self.t[k])];
            for v in [
                &self.q[k],
                &self.q_d[k],
                &self.tau[k],
                &self.e[k],
                &self.s[k],
                &self.f_obs[k],
                &self.f_fuzzy[k],
                &self.f_true[k],
            ] {
                row.extend(v.iter().map(|x| format!("{x:.9e}")));
            }
            writeln!(w, "{}", row.join(","))?;
        }
        Ok(())
    }
}

/// Run the closed loop (sequence in the module docs). The controller is used as given (call
/// `reset` first for a fresh run).
pub fn simulate(controller: &mut Controller, cfg: &ClosedLoopConfig) -> Result<Record, ModelError> {
    if !(cfg.h.is_finite() && cfg.h > 0.0 && cfg.t_end.is_finite() && cfg.t_end >= 0.0) {
        return Err(ModelError::InvalidParameter(format!("bad step {} or end time {}", cfg.h, cfg.t_end)));
    }
    let n = (cfg.t_end / cfg.h).round() as usize;
    let mut rec = Record::default();
    let mut m = RunMetrics::default();
    let mut obs_sq = Vec7::zeros();
    let mut state = cfg.initial;
    for k in 0..=n {
        let t = k as f64 * cfg.h;
        let (q, dq) = (state.q, state.dq);
        let out = controller.outputs(t, &q, &dq)?;
        let tau_ext = cfg.disturbance.at(t);
        let ff = plant::friction_torque(&cfg.plant_model, &cfg.plant_cfg, &dq);
        let f_true = ff - tau_ext;
        if is_sample_instant(k, cfg.h) && t <= cfg.t_metrics_end + 1e-9 {
            m.paper.add(&out.e(), &out.tau());
        }
        if t >= cfg.t_stats_from - 1e-12 {
            m.error.add(&out.e());
        }
        if t >= cfg.t_observer_from - 1e-12 {
            let d = out.f_obs() - f_true;
            obs_sq += d.component_mul(&d);
            m.observer_count += 1;
        }
        for i in 0..N {
            m.peak_tau[i] = m.peak_tau[i].max(out.tau()[i].abs());
        }
        rec.push(t, &state, &out, tau_ext, f_true);
        if k == n {
            break;
        }
        let inputs = PlantInputs { tau: out.tau(), cylinder_force: [0.0; 5], tau_ext };
        plant::advance(&cfg.plant_model, &cfg.plant_cfg, &mut state, &inputs, cfg.h)?;
        controller.advance(t, cfg.h, &q, &dq)?;
    }
    if m.observer_count > 0 {
        m.observer_rms_error = (obs_sq / m.observer_count as f64).map(f64::sqrt);
    }
    rec.metrics = m;
    Ok(rec)
}

/// Run `method` with its default gains on the paper's trajectory in `scenario`.
pub fn run_paper(method: Method, scenario: Scenario) -> Result<Record, ModelError> {
    let traj = Trajectory::paper();
    let params = ControllerParams::paper(method)?;
    let mut c = Controller::new(Model::paper(), params, traj.clone())?;
    let cfg = ClosedLoopConfig::scenario(scenario, &traj)?;
    simulate(&mut c, &cfg)
}
