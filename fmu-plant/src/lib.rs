//! The plant FMU: the 7-DOF hydraulic manipulator as an FMI 2.0 Co-Simulation and Model
//! Exchange FMU (one binary, one modelDescription).
//!
//! All physics is [`hydroarm_model::plant`]: this crate declares the variables ([`variables`])
//! and, in Co-Simulation, steps the library's plant with the inputs held over each
//! communication step, one `Plant::advance(h)` per doStep (slots of at most `h_max`, one RKN4
//! step each away from the end stops, `h_contact` sub-steps where a stop acts). The result is
//! bit for bit an in-process simulation that calls the library with the same steps. In Model
//! Exchange the continuous states are q and dq (14): der(q) = dq, der(dq) = ddq, the same
//! right-hand side (`plant::acceleration`, which the RKN4 stages equal bit for bit), the host
//! integrates. Directional derivatives are exact ([`derivatives`]) in both interfaces, with
//! output derivatives of order 1 and ramped inputs in Co-Simulation. A joint entering an end
//! stop is logged once per entry (at the sub-step of a doStep, at fmi2CompletedIntegratorStep
//! in ME): as logEvents and the step stays fmi2OK, or with `stop_warning` as logStatusWarning
//! and that doStep returns fmi2Warning.
use hydroarm_fmi_export::{
    export_fmi2, ByteReader, ByteWriter, Capabilities, Category, Context, DerivativeMode, FmuError, FmuModel,
    ModelInfo, StepOutcome,
};
use hydroarm_model::plant::{self, PlantConfig, PlantInputs, PlantOutputs, PlantState, StopContacts};
use hydroarm_model::{params, Model, ModelError, Vec7, N};

mod derivatives;
mod variables;

/// Number of hydraulic cylinders (joints 2..6).
pub const NCYL: usize = 5;

/// One plant instance: parameters, inputs, state and outputs.
#[derive(Debug, Clone, PartialEq)]
pub struct Plant {
    /// Gravity, friction, cylinder pins and stop positions are parameters here; the links
    /// follow from the paper's, `payload_mass` and `mass_scale`.
    model: Model,
    payload_mass: f64,
    mass_scale: f64,
    /// `cfg.max_substeps` as the Integer parameter holds it (copied in when the plant is built).
    max_substeps: i32,
    cfg: PlantConfig,
    /// The plant built from the parameters (rebuilt when `stale`) and its work space.
    plant: plant::Plant,
    ws: plant::Workspace,
    q0: Vec7,
    dq0: Vec7,
    inputs: PlantInputs,
    /// The inputs' first time derivatives (N m/s, N/s) set by fmi2SetRealInputDerivatives:
    /// the steps ramp the inputs while any is nonzero (`None`: all zero) ([`derivatives`]).
    ramp: Option<PlantInputs>,
    state: PlantState,
    /// Friction torque Ff(dq) (N m) at `state`: what a master reads every step, computed by
    /// `update_outputs` (and remembered by `plant` for the next step's first stage).
    tau_f: Vec7,
    /// The other outputs at `state` and `inputs`, computed when first read (`None` until then).
    out: Option<PlantOutputs>,
    /// ddq (rad/s^2) alone at `state` and `inputs`, when read without the other outputs (the
    /// derivative a Model Exchange host asks for at every right-hand side evaluation).
    ddq: Option<Vec7>,
    /// An entry into an end stop makes doStep return fmi2Warning (else fmi2OK, logged as an event).
    stop_warning: bool,
    /// Joints beyond a stop at the last sub-step.
    contacts: StopContacts,
    initialized: bool,
    /// A parameter changed since `plant` was built.
    stale: bool,
}

fn model_err(what: &str, e: ModelError) -> FmuError {
    FmuError::new(format!("{what}: {e}"))
}

impl Plant {
    /// The outputs at the current state and inputs (computed now if not yet).
    fn outputs(&mut self) -> Result<&PlantOutputs, FmuError> {
        if self.out.is_none() {
            let o = plant::outputs(&self.model, &self.cfg, &self.state, &self.inputs);
            self.out = Some(o.map_err(|e| model_err("plant outputs", e))?);
        }
        Ok(self.out.as_ref().expect("just computed"))
    }

    /// ddq (rad/s^2) at the current state and inputs: from the outputs if computed, else
    /// alone (`plant::acceleration`, the right-hand side of the RKN4 stages bit for bit).
    fn acceleration(&mut self) -> Result<Vec7, FmuError> {
        if let Some(o) = &self.out {
            return Ok(o.ddq);
        }
        if self.ddq.is_none() {
            let a = plant::acceleration(&self.model, &self.cfg, &self.state, &self.inputs);
            self.ddq = Some(a.map_err(|e| model_err("plant acceleration", e))?);
        }
        Ok(self.ddq.expect("just computed"))
    }

    /// Rebuild `plant` from the parameters if one changed.
    #[inline]
    fn rebuild(&mut self) -> Result<(), FmuError> {
        if self.stale {
            self.rebuild_now()?;
        }
        Ok(())
    }

    #[cold]
    #[inline(never)]
    fn rebuild_now(&mut self) -> Result<(), FmuError> {
        let lim = &self.model.limits;
        if let Some(i) = (0..N).find(|&i| lim.q_min[i].partial_cmp(&lim.q_max[i]) != Some(std::cmp::Ordering::Less)) {
            let (j, lo, hi) = (i + 1, lim.q_min[i], lim.q_max[i]);
            return Err(FmuError::new(format!("stop.q_min[{j}] = {lo} rad must be below stop.q_max[{j}] = {hi} rad")));
        }
        let m = self.model.clone().with_uncertainty(self.payload_mass, self.mass_scale);
        self.model = m.map_err(|e| model_err("payload_mass / mass_scale", e))?;
        // (Declared with min 1, so positive.)
        self.cfg.max_substeps = self.max_substeps.max(1) as usize;
        self.plant = plant::Plant::new(&self.model, &self.cfg);
        self.stale = false;
        Ok(())
    }

    /// Note the joints that entered a stop at `q` (time `t`, s), one message each: an event,
    /// or with `warning` a warning.
    #[inline(always)]
    fn note_stops(
        p: &plant::Plant,
        contacts: &mut StopContacts,
        ctx: &Context,
        (q, t, stopped): (&Vec7, f64, bool),
        warning: bool,
    ) -> bool {
        contacts.update(p.model(), p.config(), q, stopped, |e| {
            let side = if e.upper { "upper" } else { "lower" };
            let (j, q, lim) = (e.joint, e.q, e.limit);
            let category = if warning { Category::StatusWarning } else { Category::Events };
            ctx.log_args(
                category,
                format_args!("joint {j} hit its {side} end stop at t = {t:.6} s (q = {q:.6} rad, stop at {lim} rad)"),
            );
        })
    }
}

impl FmuModel for Plant {
    /// `do_step` leaves the state unchanged on error (`Plant::advance` does) and restores the
    /// stop contacts.
    const ATOMIC_STEP: bool = true;

    fn info() -> ModelInfo {
        ModelInfo {
            model_identifier: "hydroarm_plant",
            model_name: "hydroarm_plant",
            description: "7-DOF redundant hydraulic manipulator (Wang, Su & Li 2026): rigid-body dynamics with joint friction (Eq. 47), cylinder forces on joints 2..6, end stops; Runge-Kutta-Nystrom (RKN4) sub-steps <= h_max, <= h_contact where an end stop acts",
            author: "hydroarm",
            version: env!("CARGO_PKG_VERSION"),
            stop_time: 5.0,
            model_exchange: true,
            capabilities: Capabilities {
                provides_directional_derivative: true,
                can_interpolate_inputs: true,
                max_output_derivative_order: 1,
            },
            ..ModelInfo::default()
        }
    }

    fn declare(v: &mut hydroarm_fmi_export::Declarations<Self>) {
        variables::declare(v)
    }

    /// The library's defaults, which are the variables' starts: the paper's model, the
    /// default configuration, at rest at waypoint 1.
    fn new() -> Self {
        let q0 = params::paper_waypoints()[0];
        let (model, cfg) = (Model::paper(), PlantConfig::default());
        Plant {
            plant: plant::Plant::new(&model, &cfg),
            ws: plant::Workspace::default(),
            model,
            payload_mass: 0.0,
            mass_scale: 1.0,
            max_substeps: cfg.max_substeps.try_into().unwrap_or(i32::MAX),
            cfg,
            q0,
            dq0: Vec7::zeros(),
            inputs: PlantInputs::default(),
            ramp: None,
            state: PlantState::at_rest(q0),
            tau_f: Vec7::zeros(),
            out: None,
            ddq: None,
            stop_warning: false,
            contacts: StopContacts::default(),
            initialized: false,
            stale: true,
        }
    }

    fn parameters_changed(&mut self) {
        self.stale = true;
    }

    fn update_outputs(&mut self, _ctx: &Context, _time: f64) -> Result<(), FmuError> {
        self.rebuild()?;
        if !self.initialized {
            self.state = PlantState { q: self.q0, dq: self.dq0 };
        }
        self.tau_f = self.plant.remember_friction_torque(&self.state.dq);
        self.out = None;
        self.ddq = None;
        Ok(())
    }

    fn enter_initialization(&mut self, _ctx: &Context, _start_time: f64) -> Result<(), FmuError> {
        self.initialized = false;
        Ok(())
    }

    fn exit_initialization(&mut self, ctx: &Context, time: f64) -> Result<(), FmuError> {
        self.stale = true;
        self.rebuild()?;
        self.state = PlantState { q: self.q0, dq: self.dq0 };
        self.contacts = StopContacts::default();
        let q = self.state.q;
        let stopped = self.cfg.end_stops_on && plant::beyond_any_stop(&self.model, &q);
        Self::note_stops(&self.plant, &mut self.contacts, ctx, (&q, time, stopped), self.stop_warning);
        self.initialized = true;
        let (payload, scale, friction, stops) =
            (self.payload_mass, self.mass_scale, self.cfg.friction_on, self.cfg.end_stops_on);
        ctx.event(&format!(
            "plant initialised at t = {time} s: q0 = {:?} rad, payload {payload} kg, mass scale {scale}, friction {friction}, end stops {stops}",
            q.as_slice()
        ));
        Ok(())
    }

    fn do_step(&mut self, ctx: &Context, time: f64, step: f64) -> Result<StepOutcome, FmuError> {
        self.rebuild()?;
        let (mut warned, mut done, mut t_done) = (false, 0usize, 0.0);
        let before = self.contacts;
        let (p, contacts, warning) = (&self.plant, &mut self.contacts, self.stop_warning);
        // In place: on error `advance` leaves the state unchanged.
        let observe = |t: f64, s: &PlantState, stopped: bool| {
            warned |= Self::note_stops(p, contacts, ctx, (&s.q, time + t, stopped), warning);
            (done, t_done) = (done + 1, t);
        };
        let r = match &self.ramp {
            None => p.advance(&mut self.ws, &mut self.state, &self.inputs, step, observe),
            Some(rates) => p.advance_ramped(&mut self.ws, &mut self.state, &self.inputs, rates, step, observe),
        };
        if let Err(e) = r {
            self.contacts = before;
            let (k, t0) = (done + 1, time + t_done);
            return Err(model_err(
                &format!("plant step from t = {time} s (h = {step} s), RKN4 sub-step {k} (from t = {t0} s)"),
                e,
            ));
        }
        Ok(if warned && warning { StepOutcome::Warning } else { StepOutcome::Ok })
    }

    /// Model Exchange: the stop contacts at the accepted state, as doStep notes them at its
    /// sub-steps (one message per entry).
    fn completed_integrator_step(&mut self, ctx: &Context, time: f64) -> Result<(), FmuError> {
        self.rebuild()?;
        let q = self.state.q;
        let stopped = self.cfg.end_stops_on && plant::beyond_any_stop(&self.model, &q);
        Self::note_stops(&self.plant, &mut self.contacts, ctx, (&q, time, stopped), self.stop_warning);
        Ok(())
    }

    /// Besides the stored variables: which joints are in a stop, whether initialised, and the
    /// input derivatives.
    fn serialize_state(&self, w: &mut ByteWriter) {
        self.contacts.inside.iter().for_each(|&b| w.bool(b));
        w.bool(self.initialized);
        let r = self.ramp.unwrap_or_default();
        r.tau.iter().chain(&r.cylinder_force).chain(r.tau_ext.iter()).for_each(|&x| w.f64(x));
    }

    fn deserialize_state(&mut self, r: &mut ByteReader) -> Result<(), FmuError> {
        for b in self.contacts.inside.iter_mut() {
            *b = r.bool()?;
        }
        self.initialized = r.bool()?;
        let mut ramp = PlantInputs::default();
        for x in ramp.tau.iter_mut().chain(&mut ramp.cylinder_force).chain(ramp.tau_ext.iter_mut()) {
            *x = r.f64()?;
        }
        self.ramp = (ramp != PlantInputs::default()).then_some(ramp);
        self.out = None;
        self.ddq = None;
        self.rebuild()
    }

    fn directional_derivative(
        &mut self,
        _ctx: &Context,
        mode: DerivativeMode,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
        out: &mut [f64],
    ) -> Result<(), FmuError> {
        self.partial_derivatives(mode, unknowns, knowns, seed, out)
    }

    fn output_derivatives(&mut self, ctx: &Context, vrs: &[u32], _: &[i32], out: &mut [f64]) -> Result<(), FmuError> {
        self.first_output_derivatives(ctx, vrs, out)
    }

    fn set_input_derivatives(&mut self, vrs: &[u32], values: &[f64]) -> Result<(), FmuError> {
        self.set_input_rates(vrs, values)
    }
}

export_fmi2!(Plant, model_exchange);
