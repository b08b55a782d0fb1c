//! The controller FMU: the paper's trajectory-tracking controller (Sec. 5) and its comparison
//! methods as an FMI 2.0 Co-Simulation slave.
//!
//! All control maths is [`hydroarm_control::Controller`]: this crate declares the variables
//! ([`variables`]), builds the controller (its own nominal `Model::paper()`, the gains, the
//! reference trajectory through the waypoint parameters) when the parameters are final,
//! evaluates the outputs from the current inputs (direct feedthrough, in `update_outputs`) and
//! advances the internal states over each communication step with the inputs held
//! ([`hydroarm_control::Sampled`], which steps from the evaluation of the outputs). A run
//! against the library plant is bit-identical to `hydroarm_control::closed_loop::simulate`
//! (tested).
//!
//! The reference is sampled at the controller time ([`hydroarm_control::clock`]).
use hydroarm_control::clock::SampleClock;
use hydroarm_control::{ControlOutputs, Controller, ControllerParams, Method, Sampled};
use hydroarm_fmi_export::{
    export_fmi2, ByteReader, ByteWriter, Category, Context, Declarations, FmuError, FmuModel, ModelInfo, StepOutcome,
};
use hydroarm_model::trajectory::Trajectory;
use hydroarm_model::{params, Model, ModelError, Vec7};

mod variables;

/// Number of hydraulic cylinders (joints 2..6).
pub const NCYL: usize = 5;
/// Waypoints in the table (Tables 5/6); `n_seg` of them minus one segments are used.
pub const NWP: usize = 8;
/// Segment times in the table.
pub const NSEG: usize = NWP - 1;

/// One controller instance: parameters, inputs, the library controller and its outputs.
#[derive(Debug, Clone)]
pub struct ControllerFmu {
    /// Gains, limits and method (the controller is rebuilt from them when `stale`).
    params: ControllerParams,
    waypoints: [Vec7; NWP],
    t_seg: [f64; NSEG],
    n_seg: i32,
    payload_mass: f64,
    mass_scale: f64,
    /// Inputs: measured joint angles (rad) and velocities (rad/s).
    q: Vec7,
    dq: Vec7,
    /// The controller with its last evaluation, whose outputs are the FMU's.
    ctrl: Sampled,
    clock: SampleClock,
    /// A parameter changed since `ctrl` was built.
    stale: bool,
}

pub(crate) fn model_err(what: &str, e: ModelError) -> FmuError {
    FmuError::new(format!("{what}: {e}"))
}

impl ControllerFmu {
    /// The outputs of the last evaluation.
    #[inline]
    fn outputs(&self) -> &ControlOutputs {
        self.ctrl.outputs()
    }

    /// The outputs, to write them (an FMU state read back).
    fn outputs_mut(&mut self) -> &mut ControlOutputs {
        self.ctrl.outputs_mut()
    }

    /// A newly built controller, with the last outputs reported until it is evaluated.
    fn replace(&mut self, c: Controller) {
        let out = *self.outputs();
        self.ctrl = Sampled::new(c);
        *self.ctrl.outputs_mut() = out;
    }

    /// Build the controller from the parameters: nominal model, gains, trajectory.
    fn build(&self) -> Result<Controller, FmuError> {
        let model = Model::paper()
            .with_uncertainty(self.payload_mass, self.mass_scale)
            .map_err(|e| model_err("nominal.payload_mass / nominal.mass_scale", e))?;
        let n = self.n_seg.clamp(1, NSEG as i32) as usize;
        let traj = Trajectory::through_waypoints(&self.waypoints[..=n], &self.t_seg[..n])
            .map_err(|e| model_err("reference trajectory (wp, t_seg, n_seg)", e))?;
        Controller::new(model, self.params.clone(), traj).map_err(|e| model_err("controller parameters", e))
    }

    /// Rebuild the controller (fresh internal state) if a parameter changed.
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
        let c = self.build()?;
        self.replace(c);
        self.stale = false;
        Ok(())
    }
}

impl FmuModel for ControllerFmu {
    /// `Sampled::advance` leaves the state unchanged on error; a rebuild before it only
    /// anticipates the one the next call would do.
    const ATOMIC_STEP: bool = true;

    fn info() -> ModelInfo {
        ModelInfo {
            model_identifier: "hydroarm_controller",
            model_name: "hydroarm_controller",
            description: "Trajectory-tracking controller of the 7-DOF hydraulic manipulator (Wang, Su & Li 2026, Sec. 5): adaptive fuzzy sliding mode control with a sliding mode disturbance observer and fast reaching law, and the comparison methods; own nominal model; 7th-order reference through the waypoints",
            author: "hydroarm",
            version: env!("CARGO_PKG_VERSION"),
            stop_time: 13.87,
            enum_types: vec![variables::method_type()],
            ..ModelInfo::default()
        }
    }

    fn declare(v: &mut Declarations<Self>) {
        variables::declare(v)
    }

    fn new() -> Self {
        let params = ControllerParams::paper(Method::Afsmc).expect("the library's default gains are valid");
        let waypoints = params::paper_waypoints();
        let c = Controller::new(Model::paper(), params.clone(), Trajectory::paper())
            .expect("the paper's controller is valid");
        let q = waypoints[0];
        let mut ctrl = Sampled::new(c);
        ctrl.evaluate(0.0, &q, &Vec7::zeros()).expect("outputs at the start are finite");
        ControllerFmu {
            params,
            waypoints,
            t_seg: params::PAPER_SEGMENT_TIMES,
            n_seg: NSEG as i32,
            payload_mass: 0.0,
            mass_scale: 1.0,
            q,
            dq: Vec7::zeros(),
            ctrl,
            clock: SampleClock::start(0.0),
            stale: false,
        }
    }

    fn parameters_changed(&mut self) {
        self.stale = true;
    }

    fn update_outputs(&mut self, _ctx: &Context, time: f64) -> Result<(), FmuError> {
        self.rebuild()?;
        let t = self.clock.at(time);
        // On error the outputs stay the last ones.
        match self.ctrl.evaluate(t, &self.q, &self.dq) {
            Ok(_) => Ok(()),
            Err(e) => Err(model_err(&format!("controller outputs at t = {t} s"), e)),
        }
    }

    fn enter_initialization(&mut self, _ctx: &Context, start_time: f64) -> Result<(), FmuError> {
        self.clock = SampleClock::start(start_time);
        self.stale = true;
        Ok(())
    }

    fn exit_initialization(&mut self, ctx: &Context, time: f64) -> Result<(), FmuError> {
        self.stale = true;
        self.rebuild()?;
        self.clock = SampleClock::start(time);
        let tr = self.ctrl.controller().trajectory();
        ctx.log_args(
            Category::Events,
            format_args!(
                "controller initialised at t = {time} s: method {}, {} segments, reference ends at t = {} s, nominal payload {} kg, mass scale {}",
                self.params.method,
                tr.segments.len(),
                tr.duration(),
                self.payload_mass,
                self.mass_scale
            ),
        );
        Ok(())
    }

    fn do_step(&mut self, _ctx: &Context, time: f64, step: f64) -> Result<StepOutcome, FmuError> {
        self.rebuild()?;
        let t = self.clock.at(time);
        let r = self.ctrl.advance(t, step, &self.q, &self.dq);
        r.map_err(|e| model_err(&format!("controller step from t = {t} s (h = {step} s)"), e))?;
        self.clock.stepped(t, step);
        Ok(StepOutcome::Ok)
    }

    /// Besides the stored variables (the outputs among them): the controller's internal
    /// state, the clock, and whether a parameter changed since the controller was built.
    fn serialize_state(&self, w: &mut ByteWriter) {
        w.f64s(&self.ctrl.state_vector());
        w.f64s(&[self.clock.t0, self.clock.h]);
        w.u64(self.clock.n);
        w.bool(self.stale);
    }

    fn deserialize_state(&mut self, r: &mut ByteReader) -> Result<(), FmuError> {
        let mut state = vec![0.0; hydroarm_control::STATE_LEN];
        r.f64s(&mut state)?;
        let mut th = [0.0; 2];
        r.f64s(&mut th)?;
        self.clock = SampleClock { t0: th[0], h: th[1], n: r.u64()? };
        let stale = r.bool()?;
        // The controller follows from the parameters; its internal state is restored exactly,
        // the outputs read back are reported until the next evaluation.
        let c = self.build()?;
        self.replace(c);
        self.ctrl.set_state_vector(&state).map_err(|e| model_err("controller state", e))?;
        self.stale = stale;
        Ok(())
    }
}

export_fmi2!(ControllerFmu);
