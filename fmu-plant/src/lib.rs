//! The plant FMU: the 7-DOF hydraulic manipulator as an FMI 2.0 Co-Simulation slave.
//!
//! All physics is [`hydroarm_model::plant`]: this file only maps value references to fields,
//! builds the `Model` and `PlantConfig` from the parameters, calls [`plant::Plant::advance`] with the
//! inputs held over each communication step, and recomputes the outputs from the library
//! (acceleration, friction, cylinder states, tool pose, energy). The result is bit-identical
//! to an in-process simulation that calls `plant::advance` with the same steps.
//!
//! Each doStep of size h is one `plant::Plant::advance(h)` call (the library's step-size rule:
//! slots of at most `h_max`, one RKN4 step each away from the end stops, `h_contact` sub-steps
//! where a stop acts); the state after every accepted RKN4 step is checked for entry into an
//! end stop: it is logged once per entry (category logStatusWarning) and that doStep returns
//! fmi2Warning.
use hydroarm_fmi_export::{
    export_fmi2, ByteReader, ByteWriter, Context, FmuError, FmuModel, ModelInfo, StepOutcome, Variable,
};
use hydroarm_model::cylinders::CylinderState;
use hydroarm_model::plant::{self, PlantConfig, PlantInputs, PlantState};
use hydroarm_model::{kinematics, params, Model, ModelError, Vec7, N};
use std::cell::Cell;

pub mod variables;
pub use variables::{vr, NCYL};

/// The outputs other than q and dq, computed by [`Plant::update_outputs`].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
struct Outputs {
    ddq: Vec7,
    tau_f: Vec7,
    cyl: [CylinderState; NCYL],
    /// x, y, z (m), roll, pitch, yaw (rad), qw, qx, qy, qz.
    ee: [f64; 10],
    energy: f64,
    stop_active: [bool; N],
}

/// One plant instance: parameters (held in `model` and `cfg`), inputs, state and outputs.
#[derive(Debug, Clone, PartialEq)]
pub struct Plant {
    /// Gravity, friction, cylinder pins and stop positions are the parameters; `model.links`
    /// follows from the paper's links, `payload_mass` and `mass_scale` (rebuilt when `stale`).
    model: Model,
    /// Payload point mass at the origin of frame {7} (kg) and the factor on every link's mass
    /// and inertia.
    payload_mass: f64,
    mass_scale: f64,
    cfg: PlantConfig,
    /// `plant::Plant::new(&model, &cfg)`, rebuilt with `model.links` (every parameter change
    /// sets `stale`), and the work space of its steps.
    plant: plant::Plant,
    ws: plant::Workspace,
    q0: Vec7,
    dq0: Vec7,
    inputs: PlantInputs,
    state: PlantState,
    /// The outputs at `state` and `inputs`, computed only when first read after
    /// `update_outputs` (`complete` false until then), because a master typically reads q, dq
    /// and tau_f after each step and nothing else. While `complete` is false `out` holds the
    /// last outputs computed (or deserialized), for `serialize` only.
    out: Cell<Outputs>,
    complete: Cell<bool>,
    /// Friction torque Ff(dq) (N m) at `state`, computed by `update_outputs` (what the master
    /// reads every step, so not left to `outputs`); equal to `outputs().tau_f` at that state.
    tau_f: Vec7,
    /// Joints beyond a stop at the last sub-step (a warning is logged on entry).
    in_stop: [bool; N],
    initialized: bool,
    /// A parameter changed since `model.links` was built.
    stale: bool,
}

/// Index of `r` in the block `base .. base + n`.
fn at(r: u32, base: u32, n: usize) -> Option<usize> {
    (r >= base && r < base + n as u32).then(|| (r - base) as usize)
}

/// The stored Real behind value reference `$r` (inputs and parameters) as `Option<&f64>`, or
/// `Option<&mut f64>` with a trailing `mut`. One table for get, set and serialization.
macro_rules! stored_real {
    ($s:expr, $r:expr $(, $m:ident)?) => {{
        let r: u32 = $r;
        let i = (r % 10) as usize;
        let base = r - r % 10;
        use $crate::vr::*;
        match base {
            TAU if i < N => Some(& $($m)? $s.inputs.tau[i]),
            CYL_F if i < NCYL => Some(& $($m)? $s.inputs.cylinder_force[i]),
            TAU_EXT if i < N => Some(& $($m)? $s.inputs.tau_ext[i]),
            Q0 if i < N => Some(& $($m)? $s.q0[i]),
            DQ0 if i < N => Some(& $($m)? $s.dq0[i]),
            SCALARS => match r {
                G => Some(& $($m)? $s.model.gravity),
                PAYLOAD_MASS => Some(& $($m)? $s.payload_mass),
                MASS_SCALE => Some(& $($m)? $s.mass_scale),
                H_MAX => Some(& $($m)? $s.cfg.h_max),
                H_CONTACT => Some(& $($m)? $s.cfg.h_contact),
                _ => None,
            },
            b if i < N && at(b, FRICTION_A, 21).is_some() => Some(& $($m)? $s.model.friction.a[i][((b - FRICTION_A) / 10) as usize]),
            b if i < N && at(b, FRICTION_B, 21).is_some() => Some(& $($m)? $s.model.friction.b[i][((b - FRICTION_B) / 10) as usize]),
            STOP_K if i < N => Some(& $($m)? $s.cfg.stop_stiffness[i]),
            STOP_C if i < N => Some(& $($m)? $s.cfg.stop_damping[i]),
            STOP_Q_MIN if i < N => Some(& $($m)? $s.model.limits.q_min[i]),
            STOP_Q_MAX if i < N => Some(& $($m)? $s.model.limits.q_max[i]),
            b if i < 6 && at(b, PIN, 10 * NCYL - 9).is_some() => {
                let p = & $($m)? $s.model.cylinders[((b - PIN) / 10) as usize];
                Some(if i < 3 { & $($m)? p.base[i] } else { & $($m)? p.rod[i - 3] })
            }
            _ => None,
        }
    }};
}

fn model_err(what: &str, e: ModelError) -> FmuError {
    FmuError::new(format!("{what}: {e}"))
}

impl Plant {
    /// q, dq or tau_f from value reference `r` to the end of its block (element j is the value
    /// of `r + j`), if `r` is one of them: the values a master reads every step, handed out as
    /// runs ([`FmuModel::real_run`]). Their blocks are disjoint from the stored variables'.
    #[inline(always)]
    fn state_run(&self, r: u32) -> Option<&[f64]> {
        let block: &[f64] = match r - r % 10 {
            vr::Q => self.state.q.as_slice(),
            vr::DQ => self.state.dq.as_slice(),
            vr::TAU_F => self.tau_f.as_slice(),
            _ => return None,
        };
        block.get((r % 10) as usize..).filter(|run| !run.is_empty())
    }

    /// fmi2GetReal of anything but q, dq, tau_f: a stored variable (inputs and parameters, a
    /// chain of guarded arms) or a lazily computed output.
    #[inline(never)]
    fn get_other_real(&self, r: u32) -> Result<f64, FmuError> {
        if let Some(x) = stored_real!(self, r) {
            return Ok(*x);
        }
        let o = &self.outputs()?;
        let k = (r % 10) as usize;
        Ok(match r - r % 10 {
            vr::DDQ if k < N => o.ddq[k],
            vr::CYL_L if k < NCYL => o.cyl[k].length,
            vr::CYL_V if k < NCYL => o.cyl[k].velocity,
            vr::CYL_ARM if k < NCYL => o.cyl[k].arm,
            vr::EE => o.ee[k],
            _ if r == vr::ENERGY => o.energy,
            _ => return Err(FmuError::new(format!("no Real vr {r}"))),
        })
    }

    /// fmi2SetReal of anything but tau, tau_ext: the cylinder forces (inputs) or a parameter
    /// (the model is rebuilt before its next use).
    #[inline(never)]
    fn set_other_real(&mut self, r: u32, value: f64) -> Result<(), FmuError> {
        let input = at(r, vr::TAU, 40).is_some();
        let slot = stored_real!(self, r, mut).ok_or_else(|| FmuError::new(format!("Real vr {r} is not settable")))?;
        *slot = value;
        self.stale |= !input;
        Ok(())
    }

    /// All outputs at the current state and inputs (computed now if not yet).
    #[inline(never)]
    fn outputs(&self) -> Result<Outputs, FmuError> {
        if self.complete.get() {
            return Ok(self.out.get());
        }
        let (m, c, s) = (&self.model, &self.cfg, &self.state);
        let o = plant::outputs(m, c, s, &self.inputs).map_err(|e| model_err("plant outputs", e))?;
        let pose = kinematics::tool_pose(m, &s.q);
        let [roll, pitch, yaw] = kinematics::rpy(&pose);
        let t = pose.translation.vector;
        let qr = pose.rotation.quaternion();
        let out = Outputs {
            ddq: o.ddq,
            tau_f: o.torques.friction,
            cyl: o.cylinders,
            ee: [t.x, t.y, t.z, roll, pitch, yaw, qr.w, qr.i, qr.j, qr.k],
            energy: plant::energy(m, c, s),
            stop_active: o.beyond_stops.map(|b| b && c.end_stops_on),
        };
        self.out.set(out);
        self.complete.set(true);
        Ok(out)
    }

    /// The rigid-body model as the FMU uses it (links include payload and mass scale).
    pub fn model(&self) -> &Model {
        &self.model
    }
    pub fn config(&self) -> &PlantConfig {
        &self.cfg
    }
    pub fn state(&self) -> &PlantState {
        &self.state
    }
    pub fn inputs(&self) -> &PlantInputs {
        &self.inputs
    }

    /// Rebuild `model.links` from the payload and mass scale after a parameter changed.
    #[inline]
    fn rebuild(&mut self) -> Result<(), FmuError> {
        if !self.stale {
            return Ok(());
        }
        self.rebuild_now()
    }

    #[cold]
    #[inline(never)]
    fn rebuild_now(&mut self) -> Result<(), FmuError> {
        if let Some(i) = (0..N).find(|&i| !(self.model.limits.q_min[i] < self.model.limits.q_max[i])) {
            return Err(FmuError::new(format!(
                "stop.q_min[{0}] = {1} rad must be below stop.q_max[{0}] = {2} rad",
                i + 1,
                self.model.limits.q_min[i],
                self.model.limits.q_max[i]
            )));
        }
        let (payload, scale) = (self.payload_mass, self.mass_scale);
        self.model = self
            .model
            .clone()
            .with_uncertainty(payload, scale)
            .map_err(|e| model_err("payload_mass / mass_scale", e))?;
        self.plant = plant::Plant::new(&self.model, &self.cfg);
        self.stale = false;
        Ok(())
    }
}

/// Log a warning for each joint that is beyond a stop at `q` (time `t`, s) and was not in
/// `in_stop`; update `in_stop`. True if a joint entered. Called after every accepted RKN4 step
/// with `stopped` = `cfg.end_stops_on && plant::beyond_any_stop(model, q)` (which
/// `plant::Plant::advance` knows without a test after a free step): the messages are out of
/// line.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn note_stops(
    model: &Model,
    cfg: &PlantConfig,
    in_stop: &mut [bool; N],
    ctx: &Context,
    q: &Vec7,
    t: f64,
    stopped: bool,
) -> bool {
    // The usual case first: no joint beyond a stop, so none entered.
    if !stopped {
        *in_stop = [false; N];
        return false;
    }
    note_stops_beyond(model, cfg, in_stop, ctx, q, t)
}

/// [`note_stops`] with a joint beyond a stop.
#[inline(never)]
fn note_stops_beyond(
    model: &Model,
    cfg: &PlantConfig,
    in_stop: &mut [bool; N],
    ctx: &Context,
    q: &Vec7,
    t: f64,
) -> bool {
    let now = if cfg.end_stops_on {
        plant::joints_beyond_stops(model, q)
    } else {
        [false; N]
    };
    let entered = (0..N).fold(false, |e, i| e | (now[i] & !in_stop[i]));
    if entered {
        log_stop_entries(model, in_stop, &now, ctx, q, t);
    }
    *in_stop = now;
    entered
}

/// The warnings of [`note_stops`]: one per joint in `now` and not in `before`, in joint order.
#[cold]
#[inline(never)]
fn log_stop_entries(model: &Model, before: &[bool; N], now: &[bool; N], ctx: &Context, q: &Vec7, t: f64) {
    for i in 0..N {
        if now[i] && !before[i] {
            let (lo, hi) = (model.limits.q_min[i], model.limits.q_max[i]);
            let (side, lim) = if q[i] > hi { ("upper", hi) } else { ("lower", lo) };
            ctx.warning(&format!(
                "joint {} hit its {side} end stop at t = {t:.6} s (q = {:.6} rad, stop at {lim} rad)",
                i + 1,
                q[i]
            ));
        }
    }
}

impl FmuModel for Plant {
    /// `do_step` leaves the state unchanged on error (`Plant::advance` does) and restores
    /// `in_stop`.
    const ATOMIC_STEP: bool = true;

    fn info() -> ModelInfo {
        ModelInfo {
            model_identifier: "hydroarm_plant",
            model_name: "hydroarm_plant",
            description: "7-DOF redundant hydraulic manipulator (Wang, Su & Li 2026): rigid-body dynamics with joint friction (Eq. 47), cylinder forces on joints 2..6, end stops; Runge-Kutta-Nystrom (RKN4) sub-steps <= h_max, <= h_contact where an end stop acts",
            author: "hydroarm",
            version: env!("CARGO_PKG_VERSION"),
            start_time: 0.0,
            stop_time: 5.0,
            tolerance: 1e-6,
            step_size: 1e-3,
            can_handle_variable_step: true,
            enum_types: vec![],
        }
    }

    fn variables() -> Vec<Variable> {
        variables::variables()
    }

    fn new() -> Self {
        let q0 = params::paper_waypoints()[0];
        let (model, cfg) = (Model::paper(), PlantConfig::default());
        Plant {
            plant: plant::Plant::new(&model, &cfg),
            ws: plant::Workspace::default(),
            model,
            payload_mass: 0.0,
            mass_scale: 1.0,
            cfg,
            q0,
            dq0: Vec7::zeros(),
            inputs: PlantInputs::default(),
            state: PlantState::at_rest(q0),
            out: Cell::new(Outputs::default()),
            complete: Cell::new(false),
            tau_f: Vec7::zeros(),
            in_stop: [false; N],
            initialized: false,
            stale: true,
        }
    }

    /// q, dq, tau_f first (inlined into the machinery's loop), then everything else.
    #[inline]
    fn get_real(&self, r: u32) -> Result<f64, FmuError> {
        match self.state_run(r) {
            Some(run) => Ok(run[0]),
            None => self.get_other_real(r),
        }
    }

    /// The blocks q, dq, tau_f: a master reads them in runs of 7 after every step.
    #[inline(always)]
    fn real_run(&self, r: u32) -> Option<&[f64]> {
        self.state_run(r)
    }

    /// The inputs tau, the cylinder forces and tau_ext as runs: a master writes tau and
    /// tau_ext in blocks of 7 every step. Writing an input changes nothing else (as
    /// `set_real`: no rebuild, `stale` untouched).
    #[inline]
    fn real_input_run_mut(&mut self, r: u32) -> Option<&mut [f64]> {
        let block: &mut [f64] = match r - r % 10 {
            vr::TAU => self.inputs.tau.as_mut_slice(),
            vr::CYL_F => &mut self.inputs.cylinder_force,
            vr::TAU_EXT => self.inputs.tau_ext.as_mut_slice(),
            _ => return None,
        };
        block.get_mut((r % 10) as usize..).filter(|run| !run.is_empty())
    }

    /// The inputs tau, tau_ext first (what a master writes every step, inlined into the
    /// machinery's loop), then everything else.
    #[inline]
    fn set_real(&mut self, r: u32, value: f64) -> Result<(), FmuError> {
        if let Some(i) = at(r, vr::TAU, N) {
            self.inputs.tau[i] = value;
        } else if let Some(i) = at(r, vr::TAU_EXT, N) {
            self.inputs.tau_ext[i] = value;
        } else {
            return self.set_other_real(r, value);
        }
        Ok(())
    }

    fn get_boolean(&self, r: u32) -> Result<bool, FmuError> {
        match r {
            vr::FRICTION_ON => Ok(self.cfg.friction_on),
            vr::END_STOPS_ON => Ok(self.cfg.end_stops_on),
            _ => match at(r, vr::STOP_ACTIVE, N) {
                Some(i) => Ok(self.outputs()?.stop_active[i]),
                None => Err(FmuError::new(format!("no Boolean vr {r}"))),
            },
        }
    }

    fn set_boolean(&mut self, r: u32, value: bool) -> Result<(), FmuError> {
        match r {
            vr::FRICTION_ON => self.cfg.friction_on = value,
            vr::END_STOPS_ON => self.cfg.end_stops_on = value,
            _ => return Err(FmuError::new(format!("Boolean vr {r} is not settable"))),
        }
        // Every parameter goes through `stale`.
        self.stale = true;
        Ok(())
    }

    fn update_outputs(&mut self, _ctx: &Context, _time: f64) -> Result<(), FmuError> {
        self.rebuild()?;
        if !self.initialized {
            self.state = PlantState {
                q: self.q0,
                dq: self.dq0,
            };
        }
        // The other outputs (`outputs`, friction included) follow when first read.
        // Remembered in `ws`: the next step from this state takes it.
        self.tau_f = self.plant.friction_torque_in(&mut self.ws, &self.state.dq);
        self.complete.set(false);
        Ok(())
    }

    fn enter_initialization(&mut self, _ctx: &Context, _start_time: f64) -> Result<(), FmuError> {
        self.initialized = false;
        Ok(())
    }

    fn exit_initialization(&mut self, ctx: &Context, time: f64) -> Result<(), FmuError> {
        self.stale = true;
        self.rebuild()?;
        self.state = PlantState {
            q: self.q0,
            dq: self.dq0,
        };
        self.in_stop = [false; N];
        let q = self.state.q;
        let stopped = self.cfg.end_stops_on && plant::beyond_any_stop(&self.model, &q);
        note_stops(&self.model, &self.cfg, &mut self.in_stop, ctx, &q, time, stopped);
        self.initialized = true;
        ctx.event(&format!(
            "plant initialised at t = {time} s: q0 = {:?} rad, payload {} kg, mass scale {}, friction {}, end stops {}",
            q.as_slice(),
            self.payload_mass,
            self.mass_scale,
            self.cfg.friction_on,
            self.cfg.end_stops_on
        ));
        Ok(())
    }

    fn do_step(&mut self, ctx: &Context, time: f64, step: f64) -> Result<StepOutcome, FmuError> {
        self.rebuild()?;
        let (mut warned, mut done, mut t_done) = (false, 0usize, 0.0);
        let in_stop = self.in_stop;
        let (model, cfg, now) = (&self.model, &self.cfg, &mut self.in_stop);
        // In place: on error `advance` leaves the state unchanged.
        let r = self
            .plant
            .advance(&mut self.ws, &mut self.state, &self.inputs, step, |t, s, stopped| {
                warned |= note_stops(model, cfg, now, ctx, &s.q, time + t, stopped);
                (done, t_done) = (done + 1, t);
            });
        if let Err(e) = r {
            self.in_stop = in_stop;
            return Err(model_err(
                &format!(
                    "plant step from t = {time} s (h = {step} s), RKN4 sub-step {} (from t = {} s)",
                    done + 1,
                    time + t_done
                ),
                e,
            ));
        }
        Ok(if warned { StepOutcome::Warning } else { StepOutcome::Ok })
    }

    fn serialize(&self, w: &mut ByteWriter) {
        for r in variables::stored_real_vrs() {
            w.f64(*stored_real!(self, r).expect("stored vr"));
        }
        w.bool(self.cfg.friction_on);
        w.bool(self.cfg.end_stops_on);
        w.f64s(self.state.q.as_slice());
        w.f64s(self.state.dq.as_slice());
        // A state whose outputs cannot be computed keeps the last ones (the get would fail),
        // with the friction at this state (what fmi2GetReal returns for tau_f).
        let o = &self.outputs().unwrap_or_else(|_| Outputs {
            tau_f: self.tau_f,
            ..self.out.get()
        });
        w.f64s(o.ddq.as_slice());
        w.f64s(o.tau_f.as_slice());
        for c in &o.cyl {
            w.f64s(&[c.length, c.velocity, c.arm]);
        }
        w.f64s(&o.ee);
        w.f64(o.energy);
        for i in 0..N {
            w.bool(o.stop_active[i]);
            w.bool(self.in_stop[i]);
        }
        w.bool(self.initialized);
    }

    fn deserialize(&mut self, r: &mut ByteReader) -> Result<(), FmuError> {
        for v in variables::stored_real_vrs() {
            let x = r.f64()?;
            *stored_real!(self, v, mut).expect("stored vr") = x;
        }
        self.cfg.friction_on = r.bool()?;
        self.cfg.end_stops_on = r.bool()?;
        let read7 = |r: &mut ByteReader| -> Result<Vec7, FmuError> {
            let mut a = [0.0; N];
            r.f64s(&mut a)?;
            Ok(Vec7::from(a))
        };
        self.state = PlantState {
            q: read7(r)?,
            dq: read7(r)?,
        };
        let mut out = Outputs::default();
        out.ddq = read7(r)?;
        out.tau_f = read7(r)?;
        for c in out.cyl.iter_mut() {
            let mut a = [0.0; 3];
            r.f64s(&mut a)?;
            *c = CylinderState {
                length: a[0],
                velocity: a[1],
                arm: a[2],
            };
        }
        r.f64s(&mut out.ee)?;
        out.energy = r.f64()?;
        for i in 0..N {
            out.stop_active[i] = r.bool()?;
            self.in_stop[i] = r.bool()?;
        }
        self.tau_f = out.tau_f;
        self.out.set(out);
        self.complete.set(true);
        self.initialized = r.bool()?;
        self.stale = true;
        self.rebuild()
    }
}

export_fmi2!(Plant);
