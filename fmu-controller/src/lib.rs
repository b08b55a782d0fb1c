//! The controller FMU: the paper's trajectory-tracking controller (Sec. 5) and its comparison
//! methods as an FMI 2.0 Co-Simulation slave.
//!
//! All control maths is [`hydroarm_control::Controller`]: this file only maps value references
//! to fields, builds the controller (its own nominal `Model::paper()`, the gains, the reference
//! trajectory through the waypoint parameters) when the parameters are final, computes the
//! outputs with `Controller::evaluate_into` from the current inputs (direct feedthrough, in
//! `update_outputs`) and advances the internal states with `Controller::advance_from` over each
//! communication step with the inputs held. A run against the library plant is bit-identical
//! to `hydroarm_control::closed_loop::simulate` (tested).
//!
//! # Controller time
//!
//! The reference is sampled at the controller time. While the master steps with one constant
//! step h from t0, the controller time after n steps is `t0 + n h` (a product, as the
//! in-process closed loop and fmpy compute it), not the rounded sum the instance time
//! accumulates; the two differ by rounding only (the value is used only when it agrees with
//! the instance time to 1e-9 relative, the machinery's own tolerance). Any other step
//! re-anchors the grid at the instance time.
use hydroarm_control::{ControlOutputs, Controller, ControllerParams, Evaluation, Method};
use hydroarm_fmi_export::{
    export_fmi2, ByteReader, ByteWriter, Category, Context, FmuError, FmuModel, ModelInfo, StepOutcome, Variable,
};
use hydroarm_model::trajectory::Trajectory;
use hydroarm_model::{params, Model, ModelError, Vec7, N};

pub mod variables;
use variables::{at, fuzzy_c_of, gain_of, t_seg_of, wp_of};
pub use variables::{vr, NCYL, NSEG, NWP};

/// The grid of controller times, see the module docs.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
struct Clock {
    t0: f64,
    h: f64,
    /// Steps of size h taken since t0 (0: no grid yet).
    n: u64,
}

impl Clock {
    fn start(t0: f64) -> Self {
        Clock { t0, h: 0.0, n: 0 }
    }
    fn grid(&self) -> f64 {
        self.t0 + self.n as f64 * self.h
    }
    /// Controller time for the instance time `t` (s).
    fn at(&self, t: f64) -> f64 {
        let g = self.grid();
        if self.n > 0 && (g - t).abs() <= 1e-9 * t.abs().max(1.0) {
            g
        } else {
            t
        }
    }
    /// A step of `h` from the controller time `t` was taken.
    fn stepped(&mut self, t: f64, h: f64) {
        if self.n > 0 && h == self.h && t == self.grid() {
            self.n += 1;
        } else {
            *self = Clock { t0: t, h, n: 1 };
        }
    }
}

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
    ctrl: Controller,
    /// The evaluation of the last `update_outputs`: its outputs are the outputs. Kept in place
    /// (the outputs are read from it, not copied out of it); the step from the same
    /// (t, q, dq) and state takes it instead of evaluating again (`Controller::advance_from`).
    ev: Option<Evaluation>,
    /// The outputs while there is no `ev` (restored by `deserialize`).
    out: ControlOutputs,
    clock: Clock,
    /// A parameter changed since `ctrl` was built.
    stale: bool,
}

/// The stored Real behind value reference `$r` (inputs and parameters) as `Option<&f64>`, or
/// `Option<&mut f64>` with a trailing `mut`: one table for get, set and serialization.
macro_rules! stored_real {
    ($s:expr, $r:expr $(, $m:ident)?) => {{
        let r: u32 = $r;
        if let Some(i) = at(r, vr::Q, N) {
            Some(& $($m)? $s.q[i])
        } else if let Some(i) = at(r, vr::DQ, N) {
            Some(& $($m)? $s.dq[i])
        } else if r == vr::PAYLOAD_MASS {
            Some(& $($m)? $s.payload_mass)
        } else if r == vr::MASS_SCALE {
            Some(& $($m)? $s.mass_scale)
        } else if let Some((g, i)) = gain_of(r) {
            stored_real!(@gain g, $s, i $(, $m)?)
        } else if let Some((i, l)) = fuzzy_c_of(r) {
            Some(& $($m)? $s.params.fuzzy_centres[i][l])
        } else if let Some((j, i)) = wp_of(r) {
            Some(& $($m)? $s.waypoints[j][i])
        } else if let Some(k) = t_seg_of(r) {
            Some(& $($m)? $s.t_seg[k])
        } else {
            None
        }
    }};
    (@gain $g:ident, $s:expr, $i:ident) => { Some(&($g.get)(&$s.params)[$i]) };
    (@gain $g:ident, $s:expr, $i:ident, mut) => { Some(&mut ($g.get_mut)(&mut $s.params)[$i]) };
}

fn model_err(what: &str, e: ModelError) -> FmuError {
    FmuError::new(format!("{what}: {e}"))
}

impl ControllerFmu {
    /// The library controller as currently built.
    pub fn controller(&self) -> &Controller {
        &self.ctrl
    }
    pub fn params(&self) -> &ControllerParams {
        &self.params
    }
    /// The outputs of the last evaluation.
    #[inline]
    pub fn outputs(&self) -> &ControlOutputs {
        match &self.ev {
            Some(ev) => ev.outputs(),
            None => &self.out,
        }
    }

    /// Where output `r` is in the flat outputs ([`ControlOutputs::as_slice`]) and how many
    /// outputs follow it in its block (itself included), if `r` is an output (the blocks
    /// 100 ..= 206, disjoint from the stored variables'): element j of the outputs from there
    /// is the output at `r + j`. A function of the value reference alone (the layout of
    /// `ControlOutputs` is fixed).
    #[inline(always)]
    fn output_offset(r: u32) -> Option<(usize, usize)> {
        use hydroarm_control::outputs::range;
        let block = match r.wrapping_sub(r % 10) {
            vr::TAU => range::TAU,
            vr::CYL_F => range::CYLINDER_FORCE,
            vr::Q_D => range::Q_D,
            vr::DQ_D => range::DQ_D,
            vr::DDQ_D => range::DDQ_D,
            vr::E => range::E,
            vr::S => range::S,
            vr::F_OBS => range::F_OBS,
            vr::F_FUZZY => range::F_FUZZY,
            vr::TAU_UNSAT => range::TAU_UNSAT,
            vr::F_RL => range::F_RL,
            _ => return None,
        };
        let k = (r % 10) as usize;
        (k < block.len()).then(|| (block.start + k, block.len() - k))
    }

    /// The outputs from value reference `r` to the end of its block, if `r` is an output:
    /// element j is the output at `r + j` ([`FmuModel::real_run`]).
    #[inline(always)]
    fn output_run(&self, r: u32) -> Option<&[f64]> {
        let (off, len) = Self::output_offset(r)?;
        self.outputs().as_slice().get(off..off + len)
    }

    /// fmi2GetReal of a stored variable (parameter or input); the gain table is a linear search.
    #[inline(never)]
    fn get_stored_real(&self, r: u32) -> Result<f64, FmuError> {
        match stored_real!(self, r) {
            Some(x) => Ok(*x),
            None => Err(FmuError::new(format!("no Real vr {r}"))),
        }
    }

    /// fmi2SetReal of a parameter (the controller is rebuilt before its next use).
    #[inline(never)]
    fn set_parameter_real(&mut self, r: u32, value: f64) -> Result<(), FmuError> {
        let slot = stored_real!(self, r, mut).ok_or_else(|| FmuError::new(format!("Real vr {r} is not settable")))?;
        *slot = value;
        self.stale = true;
        Ok(())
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
        self.ctrl = self.build()?;
        self.stale = false;
        Ok(())
    }

    /// The joint outputs in the serialized order (cylinder forces after them).
    const SERIAL: [(fn(&ControlOutputs) -> Vec7, fn(&mut ControlOutputs, &Vec7)); 10] = [
        (ControlOutputs::tau, ControlOutputs::set_tau),
        (ControlOutputs::tau_unsat, ControlOutputs::set_tau_unsat),
        (ControlOutputs::q_d, ControlOutputs::set_q_d),
        (ControlOutputs::dq_d, ControlOutputs::set_dq_d),
        (ControlOutputs::ddq_d, ControlOutputs::set_ddq_d),
        (ControlOutputs::e, ControlOutputs::set_e),
        (ControlOutputs::s, ControlOutputs::set_s),
        (ControlOutputs::f_obs, ControlOutputs::set_f_obs),
        (ControlOutputs::f_fuzzy, ControlOutputs::set_f_fuzzy),
        (ControlOutputs::f_rl, ControlOutputs::set_f_rl),
    ];

    fn write_outputs(o: &ControlOutputs, w: &mut ByteWriter) {
        for (get, _) in Self::SERIAL {
            w.f64s(get(o).as_slice());
        }
        w.f64s(&o.cylinder_force());
    }

    fn read_outputs(r: &mut ByteReader) -> Result<ControlOutputs, FmuError> {
        let mut o = ControlOutputs::default();
        for (_, set) in Self::SERIAL {
            let mut v = Vec7::zeros();
            r.f64s(v.as_mut_slice())?;
            set(&mut o, &v);
        }
        let mut f = [0.0; NCYL];
        r.f64s(&mut f)?;
        o.set_cylinder_force(&f);
        Ok(o)
    }
}

impl FmuModel for ControllerFmu {
    /// `Controller::advance` leaves the state unchanged on error; a rebuild before it only
    /// anticipates the one the next call would do, and the kept evaluation is only read.
    const ATOMIC_STEP: bool = true;

    fn info() -> ModelInfo {
        ModelInfo {
            model_identifier: "hydroarm_controller",
            model_name: "hydroarm_controller",
            description: "Trajectory-tracking controller of the 7-DOF hydraulic manipulator (Wang, Su & Li 2026, Sec. 5): adaptive fuzzy sliding mode control with a sliding mode disturbance observer and fast reaching law, and the comparison methods; own nominal model; 7th-order reference through the waypoints",
            author: "hydroarm",
            version: env!("CARGO_PKG_VERSION"),
            start_time: 0.0,
            stop_time: 13.87,
            tolerance: 1e-6,
            step_size: 1e-3,
            can_handle_variable_step: true,
            enum_types: vec![variables::method_type()],
        }
    }

    fn variables() -> Vec<Variable> {
        variables::variables()
    }

    fn new() -> Self {
        let params = variables::default_params();
        let waypoints = params::paper_waypoints();
        let ctrl = Controller::new(Model::paper(), params.clone(), Trajectory::paper())
            .expect("the paper's controller is valid");
        let q = waypoints[0];
        let out = ctrl
            .outputs(0.0, &q, &Vec7::zeros())
            .expect("outputs at the start are finite");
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
            ev: None,
            out,
            clock: Clock::start(0.0),
            stale: false,
        }
    }

    /// Outputs first (inlined into the machinery's loop), then the stored variables.
    #[inline]
    fn get_real(&self, r: u32) -> Result<f64, FmuError> {
        match self.output_run(r) {
            Some(run) => Ok(run[0]),
            None => self.get_stored_real(r),
        }
    }

    /// The output blocks (tau, cylinder forces, references, errors, ...): a master reads them
    /// in runs of 7.
    #[inline(always)]
    fn real_run(&self, r: u32) -> Option<&[f64]> {
        self.output_run(r)
    }

    /// All outputs as one array: a master's kept list of output runs is copied from it
    /// without a lookup per call.
    #[inline(always)]
    fn real_block(&self) -> &[f64] {
        self.outputs().as_slice()
    }

    fn real_block_offset(r: u32) -> Option<(usize, usize)> {
        Self::output_offset(r)
    }

    /// The inputs q, dq as runs: a master writes them in blocks of 7 every step.
    #[inline]
    fn real_input_run_mut(&mut self, r: u32) -> Option<&mut [f64]> {
        let block: &mut [f64] = match r - r % 10 {
            vr::Q => self.q.as_mut_slice(),
            vr::DQ => self.dq.as_mut_slice(),
            _ => return None,
        };
        block.get_mut((r % 10) as usize..).filter(|run| !run.is_empty())
    }

    /// The inputs q, dq first (inlined into the machinery's loop), then the parameters.
    #[inline]
    fn set_real(&mut self, r: u32, value: f64) -> Result<(), FmuError> {
        if let Some(i) = at(r, vr::Q, N) {
            self.q[i] = value;
        } else if let Some(i) = at(r, vr::DQ, N) {
            self.dq[i] = value;
        } else {
            return self.set_parameter_real(r, value);
        }
        Ok(())
    }

    fn get_integer(&self, r: u32) -> Result<i32, FmuError> {
        match r {
            vr::METHOD => Ok(self.params.method.code()),
            vr::LESO_SUBSTEPS => Ok(self.params.leso_substeps as i32),
            vr::N_SEG => Ok(self.n_seg),
            _ => Err(FmuError::new(format!("no Integer vr {r}"))),
        }
    }

    fn set_integer(&mut self, r: u32, value: i32) -> Result<(), FmuError> {
        match r {
            vr::METHOD => self.params.method = Method::from_code(value).map_err(|e| model_err("method", e))?,
            vr::LESO_SUBSTEPS => {
                self.params.leso_substeps = usize::try_from(value)
                    .map_err(|_| FmuError::new(format!("leso.substeps = {value} must be >= 1")))?
            }
            vr::N_SEG => self.n_seg = value,
            _ => return Err(FmuError::new(format!("Integer vr {r} is not settable"))),
        }
        self.stale = true;
        Ok(())
    }

    fn update_outputs(&mut self, _ctx: &Context, time: f64) -> Result<(), FmuError> {
        self.rebuild()?;
        let t = self.clock.at(time);
        // In place: no move of the evaluation per step; on error its outputs stay (the last
        // ones).
        let ev = self.ev.get_or_insert_with(Evaluation::default);
        if let Err(e) = self.ctrl.evaluate_into(t, &self.q, &self.dq, ev) {
            return Err(model_err(&format!("controller outputs at t = {t} s"), e));
        }
        Ok(())
    }

    fn enter_initialization(&mut self, _ctx: &Context, start_time: f64) -> Result<(), FmuError> {
        self.clock = Clock::start(start_time);
        self.stale = true;
        Ok(())
    }

    fn exit_initialization(&mut self, ctx: &Context, time: f64) -> Result<(), FmuError> {
        self.stale = true;
        self.rebuild()?;
        self.clock = Clock::start(time);
        let tr = self.ctrl.trajectory();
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
        let r = match &self.ev {
            Some(ev) => self.ctrl.advance_from(ev, t, step, &self.q, &self.dq),
            None => self.ctrl.advance(t, step, &self.q, &self.dq),
        };
        r.map_err(|e| model_err(&format!("controller step from t = {t} s (h = {step} s)"), e))?;
        self.clock.stepped(t, step);
        Ok(StepOutcome::Ok)
    }

    fn serialize(&self, w: &mut ByteWriter) {
        for r in variables::stored_real_vrs() {
            w.f64(*stored_real!(self, r).expect("stored vr"));
        }
        w.i32(self.params.method.code());
        w.u64(self.params.leso_substeps as u64);
        w.i32(self.n_seg);
        w.f64s(&self.ctrl.state_vector());
        Self::write_outputs(self.outputs(), w);
        w.f64s(&[self.clock.t0, self.clock.h]);
        w.u64(self.clock.n);
        w.bool(self.stale);
    }

    fn deserialize(&mut self, r: &mut ByteReader) -> Result<(), FmuError> {
        for v in variables::stored_real_vrs() {
            let x = r.f64()?;
            *stored_real!(self, v, mut).expect("stored vr") = x;
        }
        self.params.method = Method::from_code(r.i32()?).map_err(|e| model_err("method", e))?;
        self.params.leso_substeps = r.u64()? as usize;
        self.n_seg = r.i32()?;
        let mut state = vec![0.0; hydroarm_control::STATE_LEN];
        r.f64s(&mut state)?;
        self.out = Self::read_outputs(r)?;
        self.ev = None;
        let mut th = [0.0; 2];
        r.f64s(&mut th)?;
        self.clock = Clock {
            t0: th[0],
            h: th[1],
            n: r.u64()?,
        };
        let stale = r.bool()?;
        // The controller follows from the parameters; its internal state is restored exactly.
        self.ctrl = self.build()?;
        self.ctrl
            .set_state_vector(&state)
            .map_err(|e| model_err("controller state", e))?;
        self.stale = stale;
        Ok(())
    }
}

export_fmi2!(ControllerFmu);
