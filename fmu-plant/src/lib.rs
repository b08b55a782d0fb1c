//! The plant FMU: the 7-DOF hydraulic manipulator as an FMI 2.0 Co-Simulation slave.
//!
//! All physics is [`hydroarm_model::plant`]: this crate declares the variables ([`variables`])
//! and steps the library's plant with the inputs held over each communication step, one
//! `Plant::advance(h)` per doStep (slots of at most `h_max`, one RKN4 step each away from the
//! end stops, `h_contact` sub-steps where a stop acts). A joint entering an end stop is logged
//! once per entry (logStatusWarning) and that doStep returns fmi2Warning. The result is bit
//! for bit an in-process simulation that calls the library with the same steps.
use hydroarm_fmi_export::{export_fmi2, ByteReader, ByteWriter, Context, FmuError, FmuModel, ModelInfo, StepOutcome};
use hydroarm_model::plant::{self, PlantConfig, PlantInputs, PlantOutputs, PlantState, StopContacts};
use hydroarm_model::{params, Model, ModelError, Vec7, N};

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
    state: PlantState,
    /// Friction torque Ff(dq) (N m) at `state`: what a master reads every step, computed by
    /// `update_outputs` (and remembered by `plant` for the next step's first stage).
    tau_f: Vec7,
    /// The other outputs at `state` and `inputs`, computed when first read (`None` until then).
    out: Option<PlantOutputs>,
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

    /// Note the joints that entered a stop at `q` (time `t`, s), one warning each.
    #[inline(always)]
    fn note_stops(
        p: &plant::Plant,
        contacts: &mut StopContacts,
        ctx: &Context,
        q: &Vec7,
        t: f64,
        stopped: bool,
    ) -> bool {
        contacts.update(p.model(), p.config(), q, stopped, |e| {
            let side = if e.upper { "upper" } else { "lower" };
            let (j, q, lim) = (e.joint, e.q, e.limit);
            ctx.warning(&format!(
                "joint {j} hit its {side} end stop at t = {t:.6} s (q = {q:.6} rad, stop at {lim} rad)"
            ));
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
            state: PlantState::at_rest(q0),
            tau_f: Vec7::zeros(),
            out: None,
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
        Self::note_stops(&self.plant, &mut self.contacts, ctx, &q, time, stopped);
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
        let (p, contacts) = (&self.plant, &mut self.contacts);
        // In place: on error `advance` leaves the state unchanged.
        let r = p.advance(&mut self.ws, &mut self.state, &self.inputs, step, |t, s, stopped| {
            warned |= Self::note_stops(p, contacts, ctx, &s.q, time + t, stopped);
            (done, t_done) = (done + 1, t);
        });
        if let Err(e) = r {
            self.contacts = before;
            let (k, t0) = (done + 1, time + t_done);
            return Err(model_err(
                &format!("plant step from t = {time} s (h = {step} s), RKN4 sub-step {k} (from t = {t0} s)"),
                e,
            ));
        }
        Ok(if warned { StepOutcome::Warning } else { StepOutcome::Ok })
    }

    /// Besides the stored variables: which joints are in a stop, and whether initialised.
    fn serialize_state(&self, w: &mut ByteWriter) {
        self.contacts.inside.iter().for_each(|&b| w.bool(b));
        w.bool(self.initialized);
    }

    fn deserialize_state(&mut self, r: &mut ByteReader) -> Result<(), FmuError> {
        for b in self.contacts.inside.iter_mut() {
            *b = r.bool()?;
        }
        self.initialized = r.bool()?;
        self.out = None;
        self.rebuild()
    }
}

export_fmi2!(Plant);
