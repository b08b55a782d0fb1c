//! Example FMU of the FMI machinery: a damped mass-spring oscillator `m a = F - k x - d v`
//! (SI units) with one variable of every FMI type. Test hooks: `x_max` (a step that ends
//! with |x| > x_max fails with fmi2Error and keeps the previous state), input `stop` (the model
//! ends the simulation: fmi2Discard), `label = "panic"` (do_step panics: the machinery must
//! catch it).
use hydroarm_fmi_export::{
    export_fmi2, field, Category, Context, Declarations, EnumType, FmuError, FmuModel, ModelInfo, StepOutcome,
};

/// Integration method (the enumeration type `Integrator`).
pub const EULER: i32 = 1;
pub const RK4: i32 = 2;

#[derive(Debug, PartialEq, Default)]
pub struct Oscillator {
    m: f64,
    k: f64,
    d: f64,
    x0: f64,
    v0: f64,
    f: f64,
    x: f64,
    v: f64,
    a: f64,
    x_max: f64,
    substeps: i32,
    steps: i32,
    damping_on: bool,
    stop: bool,
    label: String,
    method: i32,
    initialized: bool,
}

impl FmuModel for Oscillator {
    fn info() -> ModelInfo {
        ModelInfo {
            model_identifier: "hydroarm_oscillator",
            model_name: "hydroarm_oscillator",
            description: "Damped mass-spring oscillator m a = F - k x - d v (example FMU of hydroarm-fmi-export)",
            author: "hydroarm",
            version: env!("CARGO_PKG_VERSION"),
            stop_time: 10.0,
            step_size: 0.01,
            enum_types: vec![EnumType {
                name: "Integrator",
                description: "fixed-step integration method of the sub-steps",
                items: vec![("euler", EULER, "explicit Euler"), ("rk4", RK4, "classical Runge-Kutta 4")],
            }],
            ..ModelInfo::default()
        }
    }

    /// One line per variable; value references follow in this order from 0.
    fn declare(v: &mut Declarations<Self>) {
        v.time();
        v.real("m", "mass", field!(m)).parameter().start(1.0).unit("kg").min(1e-6);
        v.real("k", "spring stiffness", field!(k)).tunable().start(4.0).unit("N/m").min(0.0);
        v.real("d", "damping coefficient", field!(d)).tunable().start(0.4).unit("N.s/m").min(0.0);
        v.real("x0", "initial position", field!(x0)).parameter().start(1.0).unit("m");
        v.real("v0", "initial velocity", field!(v0)).parameter().start(0.0).unit("m/s");
        v.real("F", "external force", field!(f)).input().start(0.0).unit("N");
        v.real("x", "position", field!(x)).output().unit("m").depends_on(&[]).initial_depends_on(&["x0"]);
        v.real("v", "velocity", field!(v)).output().unit("m/s").depends_on(&[]).initial_depends_on(&["v0"]);
        v.real("a", "acceleration (direct feedthrough of F)", field!(a))
            .output()
            .unit("m/s2")
            .depends_on(&["F"])
            .initial_depends_on(&["m", "k", "d", "x0", "v0", "F", "damping_on"]);
        v.real("x_max", "a step that ends with |x| > x_max fails", field!(x_max))
            .tunable()
            .start(1e6)
            .unit("m")
            .min(0.0);
        v.integer("substeps", "integration sub-steps per communication step", field!(substeps))
            .parameter()
            .start(10)
            .min(1)
            .max(10000);
        v.integer("steps", "number of communication steps done", field!(steps))
            .output()
            .depends_on(&[])
            .initial_depends_on(&[]);
        v.boolean("damping_on", "damping switch", field!(damping_on)).tunable().start(true);
        v.boolean("stop", "true: the model ends the simulation at the next step", field!(stop)).input().start(false);
        v.string("label", "free text (\"panic\" makes doStep panic, for the tests)", field!(label))
            .parameter()
            .start("oscillator");
        v.enumeration("method", "integration method", "Integrator", field!(method)).tunable().start(RK4);
    }

    fn new() -> Self {
        Oscillator::default()
    }

    fn update_outputs(&mut self, _ctx: &Context, _time: f64) -> Result<(), FmuError> {
        if !self.initialized {
            (self.x, self.v) = (self.x0, self.v0);
        }
        self.a = self.accel(self.x, self.v);
        Ok(())
    }

    fn enter_initialization(&mut self, _ctx: &Context, _start_time: f64) -> Result<(), FmuError> {
        self.initialized = false;
        Ok(())
    }

    fn exit_initialization(&mut self, ctx: &Context, time: f64) -> Result<(), FmuError> {
        (self.x, self.v) = (self.x0, self.v0);
        self.initialized = true;
        let (x, v) = (self.x, self.v);
        ctx.log_args(Category::Events, format_args!("oscillator initialised at t = {time} s: x = {x} m, v = {v} m/s"));
        Ok(())
    }

    fn do_step(&mut self, ctx: &Context, time: f64, step: f64) -> Result<StepOutcome, FmuError> {
        if self.label == "panic" {
            panic!("label is \"panic\" (test hook)");
        }
        if self.stop {
            ctx.log_args(Category::Events, format_args!("input stop is true at t = {time} s"));
            return Ok(StepOutcome::EndedAt(time));
        }
        let n = self.substeps.max(1);
        let h = step / n as f64;
        let (mut x, mut v) = (self.x, self.v);
        for _ in 0..n {
            (x, v) = self.substep(x, v, h);
        }
        if !(x.is_finite() && v.is_finite()) || x.abs() > self.x_max {
            let (ax, max) = (x.abs(), self.x_max);
            return Err(FmuError::new(format!("step from t = {time} s: |x| = {ax} m exceeds x_max = {max} m")));
        }
        (self.x, self.v) = (x, v);
        self.steps += 1;
        Ok(StepOutcome::Ok)
    }

    fn serialize_state(&self, w: &mut hydroarm_fmi_export::ByteWriter) {
        w.bool(self.initialized);
    }

    fn deserialize_state(&mut self, r: &mut hydroarm_fmi_export::ByteReader) -> Result<(), FmuError> {
        self.initialized = r.bool()?;
        Ok(())
    }
}

impl Oscillator {
    /// Acceleration (m/s^2) at (x, v).
    fn accel(&self, x: f64, v: f64) -> f64 {
        let d = if self.damping_on { self.d } else { 0.0 };
        (self.f - self.k * x - d * v) / self.m
    }

    /// One sub-step of size `h` (s) from (x, v) by the chosen method.
    fn substep(&self, x: f64, v: f64, h: f64) -> (f64, f64) {
        match self.method {
            EULER => (x + h * v, v + h * self.accel(x, v)),
            _ => {
                let (k1x, k1v) = (v, self.accel(x, v));
                let (k2x, k2v) = (v + 0.5 * h * k1v, self.accel(x + 0.5 * h * k1x, v + 0.5 * h * k1v));
                let (k3x, k3v) = (v + 0.5 * h * k2v, self.accel(x + 0.5 * h * k2x, v + 0.5 * h * k2v));
                let (k4x, k4v) = (v + h * k3v, self.accel(x + h * k3x, v + h * k3v));
                (x + h / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x), v + h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v))
            }
        }
    }
}

/// `clone_from` field by field: the machinery's rollback copy before each step (this model's
/// step is not declared atomic, so that the machinery's rollback is tested) then reuses the
/// label's buffer instead of allocating a new one per step.
impl Clone for Oscillator {
    fn clone(&self) -> Self {
        let mut c = Oscillator { label: String::new(), ..*self };
        c.label.clone_from(&self.label);
        c
    }
    fn clone_from(&mut self, source: &Self) {
        let label = std::mem::take(&mut self.label);
        *self = Oscillator { label, ..*source };
        self.label.clone_from(&source.label);
    }
}

export_fmi2!(Oscillator);
