//! Example FMU of the FMI machinery: a damped mass-spring oscillator
//! `m a = F - k x - d v` (SI units) with one variable of every FMI type, used to test the
//! machinery through its real C ABI. Hooks for the tests: `x_max` (a step that leaves
//! |x| <= x_max fails with fmi2Error and keeps the previous state), input `stop` (the model
//! ends the simulation: fmi2Discard), `label = "panic"` (do_step panics: the machinery must
//! catch it).
use hydroarm_fmi_export::{
    export_fmi2, ByteReader, ByteWriter, Category, Context, EnumType, FmuError, FmuModel, ModelInfo, StepOutcome,
    Variable,
};

/// Value references.
pub mod vr {
    pub const TIME: u32 = 0;
    pub const M: u32 = 1;
    pub const K: u32 = 2;
    pub const D: u32 = 3;
    pub const X0: u32 = 4;
    pub const V0: u32 = 5;
    pub const F: u32 = 6;
    pub const X: u32 = 7;
    pub const V: u32 = 8;
    pub const A: u32 = 9;
    pub const X_MAX: u32 = 10;
    pub const SUBSTEPS: u32 = 11;
    pub const STEPS: u32 = 12;
    pub const DAMPING_ON: u32 = 13;
    pub const STOP: u32 = 14;
    pub const LABEL: u32 = 15;
    pub const METHOD: u32 = 16;
}

/// Integration method (the enumeration type `Integrator`).
pub const EULER: i32 = 1;
pub const RK4: i32 = 2;

#[derive(Debug, PartialEq)]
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

/// `clone_from` field by field: the machinery's rollback copy before each step (this model's
/// step is not declared atomic, so that the machinery's rollback is tested) then reuses the
/// label's buffer instead of allocating a new one per step.
impl Clone for Oscillator {
    fn clone(&self) -> Self {
        let mut c = Oscillator {
            label: String::new(),
            ..*self
        };
        c.label.clone_from(&self.label);
        c
    }
    fn clone_from(&mut self, source: &Self) {
        let label = std::mem::take(&mut self.label);
        *self = Oscillator { label, ..*source };
        self.label.clone_from(&source.label);
    }
}

impl Oscillator {
    /// Acceleration (m/s^2) at (x, v).
    fn accel(&self, x: f64, v: f64) -> f64 {
        let d = if self.damping_on { self.d } else { 0.0 };
        (self.f - self.k * x - d * v) / self.m
    }

    fn substep(&self, x: f64, v: f64, h: f64) -> (f64, f64) {
        match self.method {
            EULER => (x + h * v, v + h * self.accel(x, v)),
            _ => {
                let (k1x, k1v) = (v, self.accel(x, v));
                let (k2x, k2v) = (v + 0.5 * h * k1v, self.accel(x + 0.5 * h * k1x, v + 0.5 * h * k1v));
                let (k3x, k3v) = (v + 0.5 * h * k2v, self.accel(x + 0.5 * h * k2x, v + 0.5 * h * k2v));
                let (k4x, k4v) = (v + h * k3v, self.accel(x + h * k3x, v + h * k3v));
                (
                    x + h / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x),
                    v + h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v),
                )
            }
        }
    }
}

impl FmuModel for Oscillator {
    fn info() -> ModelInfo {
        ModelInfo {
            model_identifier: "hydroarm_oscillator",
            model_name: "hydroarm_oscillator",
            description: "Damped mass-spring oscillator m a = F - k x - d v (example FMU of hydroarm-fmi-export)",
            author: "hydroarm",
            version: env!("CARGO_PKG_VERSION"),
            start_time: 0.0,
            stop_time: 10.0,
            tolerance: 1e-6,
            step_size: 0.01,
            can_handle_variable_step: true,
            enum_types: vec![EnumType {
                name: "Integrator",
                description: "fixed-step integration method of the sub-steps",
                items: vec![
                    ("euler", EULER, "explicit Euler"),
                    ("rk4", RK4, "classical Runge-Kutta 4"),
                ],
            }],
        }
    }

    fn variables() -> Vec<Variable> {
        use vr::*;
        vec![
            Variable::time(TIME),
            Variable::real(M, "m", "mass").parameter(1.0).unit("kg").min(1e-6),
            Variable::real(K, "k", "spring stiffness")
                .tunable(4.0)
                .unit("N/m")
                .min(0.0),
            Variable::real(D, "d", "damping coefficient")
                .tunable(0.4)
                .unit("N.s/m")
                .min(0.0),
            Variable::real(X0, "x0", "initial position").parameter(1.0).unit("m"),
            Variable::real(V0, "v0", "initial velocity").parameter(0.0).unit("m/s"),
            Variable::real(F, "F", "external force").input(0.0).unit("N"),
            Variable::real(X, "x", "position")
                .output()
                .unit("m")
                .depends_on(&[])
                .initial_depends_on(&[X0]),
            Variable::real(V, "v", "velocity")
                .output()
                .unit("m/s")
                .depends_on(&[])
                .initial_depends_on(&[V0]),
            Variable::real(A, "a", "acceleration (direct feedthrough of F)")
                .output()
                .unit("m/s2")
                .depends_on(&[F])
                .initial_depends_on(&[M, K, D, X0, V0, F, DAMPING_ON]),
            Variable::real(X_MAX, "x_max", "a step that ends with |x| > x_max fails")
                .tunable(1e6)
                .unit("m")
                .min(0.0),
            Variable::integer(SUBSTEPS, "substeps", "integration sub-steps per communication step")
                .parameter(10)
                .min(1.0)
                .max(10000.0),
            Variable::integer(STEPS, "steps", "number of communication steps done")
                .output()
                .depends_on(&[])
                .initial_depends_on(&[]),
            Variable::boolean(DAMPING_ON, "damping_on", "damping switch").tunable(true),
            Variable::boolean(STOP, "stop", "true: the model ends the simulation at the next step").input(false),
            Variable::string(
                LABEL,
                "label",
                "free text (\"panic\" makes doStep panic, for the tests)",
            )
            .parameter("oscillator"),
            Variable::enumeration(METHOD, "method", "integration method", "Integrator").tunable(RK4),
        ]
    }

    fn new() -> Self {
        Oscillator {
            m: 1.0,
            k: 4.0,
            d: 0.4,
            x0: 1.0,
            v0: 0.0,
            f: 0.0,
            x: 1.0,
            v: 0.0,
            a: -4.0,
            x_max: 1e6,
            substeps: 10,
            steps: 0,
            damping_on: true,
            stop: false,
            label: "oscillator".into(),
            method: RK4,
            initialized: false,
        }
    }

    fn get_real(&self, r: u32) -> Result<f64, FmuError> {
        use vr::*;
        Ok(match r {
            M => self.m,
            K => self.k,
            D => self.d,
            X0 => self.x0,
            V0 => self.v0,
            F => self.f,
            X => self.x,
            V => self.v,
            A => self.a,
            X_MAX => self.x_max,
            _ => return Err(FmuError::new(format!("no Real vr {r}"))),
        })
    }

    fn set_real(&mut self, r: u32, value: f64) -> Result<(), FmuError> {
        use vr::*;
        let slot = match r {
            M => &mut self.m,
            K => &mut self.k,
            D => &mut self.d,
            X0 => &mut self.x0,
            V0 => &mut self.v0,
            F => &mut self.f,
            X_MAX => &mut self.x_max,
            _ => return Err(FmuError::new(format!("Real vr {r} is not settable"))),
        };
        *slot = value;
        Ok(())
    }

    fn get_integer(&self, r: u32) -> Result<i32, FmuError> {
        match r {
            vr::SUBSTEPS => Ok(self.substeps),
            vr::STEPS => Ok(self.steps),
            vr::METHOD => Ok(self.method),
            _ => Err(FmuError::new(format!("no Integer vr {r}"))),
        }
    }

    fn set_integer(&mut self, r: u32, value: i32) -> Result<(), FmuError> {
        match r {
            vr::SUBSTEPS => self.substeps = value,
            vr::METHOD => self.method = value,
            _ => return Err(FmuError::new(format!("Integer vr {r} is not settable"))),
        }
        Ok(())
    }

    fn get_boolean(&self, r: u32) -> Result<bool, FmuError> {
        match r {
            vr::DAMPING_ON => Ok(self.damping_on),
            vr::STOP => Ok(self.stop),
            _ => Err(FmuError::new(format!("no Boolean vr {r}"))),
        }
    }

    fn set_boolean(&mut self, r: u32, value: bool) -> Result<(), FmuError> {
        match r {
            vr::DAMPING_ON => self.damping_on = value,
            vr::STOP => self.stop = value,
            _ => return Err(FmuError::new(format!("Boolean vr {r} is not settable"))),
        }
        Ok(())
    }

    fn get_string(&self, r: u32) -> Result<String, FmuError> {
        match r {
            vr::LABEL => Ok(self.label.clone()),
            _ => Err(FmuError::new(format!("no String vr {r}"))),
        }
    }

    fn set_string(&mut self, r: u32, value: &str) -> Result<(), FmuError> {
        match r {
            vr::LABEL => self.label = value.to_string(),
            _ => return Err(FmuError::new(format!("String vr {r} is not settable"))),
        }
        Ok(())
    }

    fn update_outputs(&mut self, _ctx: &Context, _time: f64) -> Result<(), FmuError> {
        if !self.initialized {
            self.x = self.x0;
            self.v = self.v0;
        }
        self.a = self.accel(self.x, self.v);
        Ok(())
    }

    fn enter_initialization(&mut self, _ctx: &Context, _start_time: f64) -> Result<(), FmuError> {
        self.initialized = false;
        Ok(())
    }

    fn exit_initialization(&mut self, ctx: &Context, time: f64) -> Result<(), FmuError> {
        self.x = self.x0;
        self.v = self.v0;
        self.initialized = true;
        ctx.log_args(
            Category::Events,
            format_args!(
                "oscillator initialised at t = {time} s: x = {} m, v = {} m/s",
                self.x, self.v
            ),
        );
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
            return Err(FmuError::new(format!(
                "step from t = {time} s: |x| = {} m exceeds x_max = {} m",
                x.abs(),
                self.x_max
            )));
        }
        self.x = x;
        self.v = v;
        self.steps += 1;
        Ok(StepOutcome::Ok)
    }

    fn serialize(&self, w: &mut ByteWriter) {
        w.f64s(&[
            self.m, self.k, self.d, self.x0, self.v0, self.f, self.x, self.v, self.a, self.x_max,
        ]);
        w.i32(self.substeps);
        w.i32(self.steps);
        w.bool(self.damping_on);
        w.bool(self.stop);
        w.str(&self.label);
        w.i32(self.method);
        w.bool(self.initialized);
    }

    fn deserialize(&mut self, r: &mut ByteReader) -> Result<(), FmuError> {
        let mut f = [0.0; 10];
        r.f64s(&mut f)?;
        [
            self.m, self.k, self.d, self.x0, self.v0, self.f, self.x, self.v, self.a, self.x_max,
        ] = f;
        self.substeps = r.i32()?;
        self.steps = r.i32()?;
        self.damping_on = r.bool()?;
        self.stop = r.bool()?;
        self.label = r.string()?;
        self.method = r.i32()?;
        self.initialized = r.bool()?;
        Ok(())
    }
}

export_fmi2!(Oscillator);
