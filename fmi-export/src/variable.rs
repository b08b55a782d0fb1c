//! The variable table: one description per FMI variable, served by the C ABI (type and
//! permission checks) and written into modelDescription.xml. Built with small builder methods:
//!
//! ```
//! use hydroarm_fmi_export::variable::Variable;
//! let v = Variable::real(1, "q[1]", "joint angle").output().unit("rad").depends_on(&[]);
//! assert_eq!(v.name, "q[1]");
//! ```

/// `causality` attribute.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Causality {
    Parameter,
    CalculatedParameter,
    Input,
    Output,
    Local,
    Independent,
}

/// `variability` attribute.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Variability {
    Constant,
    Fixed,
    Tunable,
    Discrete,
    Continuous,
}

/// `initial` attribute.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Initial {
    Exact,
    Approx,
    Calculated,
}

impl Causality {
    pub fn as_str(self) -> &'static str {
        match self {
            Causality::Parameter => "parameter",
            Causality::CalculatedParameter => "calculatedParameter",
            Causality::Input => "input",
            Causality::Output => "output",
            Causality::Local => "local",
            Causality::Independent => "independent",
        }
    }
}

impl Variability {
    pub fn as_str(self) -> &'static str {
        match self {
            Variability::Constant => "constant",
            Variability::Fixed => "fixed",
            Variability::Tunable => "tunable",
            Variability::Discrete => "discrete",
            Variability::Continuous => "continuous",
        }
    }
}

impl Initial {
    pub fn as_str(self) -> &'static str {
        match self {
            Initial::Exact => "exact",
            Initial::Approx => "approx",
            Initial::Calculated => "calculated",
        }
    }
}

/// The FMI base type of a variable; enumerations travel through fmi2Get/SetInteger.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BaseType {
    Real,
    Integer,
    Boolean,
    String,
}

/// Type-specific attributes with the start value.
#[derive(Debug, Clone, PartialEq)]
pub enum Kind {
    Real {
        start: Option<f64>,
        unit: Option<&'static str>,
        min: Option<f64>,
        max: Option<f64>,
    },
    Integer {
        start: Option<i32>,
        min: Option<i32>,
        max: Option<i32>,
    },
    Boolean {
        start: Option<bool>,
    },
    String {
        start: Option<String>,
    },
    /// `declared_type` names an [`crate::EnumType`] of the model; values are its item values.
    Enumeration {
        declared_type: &'static str,
        start: Option<i32>,
    },
}

impl Kind {
    pub fn base_type(&self) -> BaseType {
        match self {
            Kind::Real { .. } => BaseType::Real,
            Kind::Integer { .. } | Kind::Enumeration { .. } => BaseType::Integer,
            Kind::Boolean { .. } => BaseType::Boolean,
            Kind::String { .. } => BaseType::String,
        }
    }
    fn has_start(&self) -> bool {
        match self {
            Kind::Real { start, .. } => start.is_some(),
            Kind::Integer { start, .. } | Kind::Enumeration { start, .. } => start.is_some(),
            Kind::Boolean { start } => start.is_some(),
            Kind::String { start } => start.is_some(),
        }
    }
}

/// One FMI scalar variable.
#[derive(Debug, Clone, PartialEq)]
pub struct Variable {
    pub vr: u32,
    pub name: String,
    pub description: String,
    pub causality: Causality,
    pub variability: Variability,
    /// `None`: no `initial` attribute (required for inputs and the independent variable).
    pub initial: Option<Initial>,
    pub kind: Kind,
    /// Outputs: value references of the inputs this output depends on directly (feedthrough).
    /// `None` = depends on all inputs.
    pub dependencies: Option<Vec<u32>>,
    /// Initial unknowns: value references of the knowns (inputs, `initial = exact` variables)
    /// the initial value depends on. `None` = depends on all knowns.
    pub initial_dependencies: Option<Vec<u32>>,
}

impl Variable {
    fn new(vr: u32, name: &str, description: &str, kind: Kind) -> Self {
        Variable {
            vr,
            name: name.to_string(),
            description: description.to_string(),
            causality: Causality::Local,
            variability: Variability::Continuous,
            initial: Some(Initial::Calculated),
            kind,
            dependencies: None,
            initial_dependencies: None,
        }
    }
    /// A Real; defaults to a continuous calculated local until a causality method is called.
    pub fn real(vr: u32, name: &str, description: &str) -> Self {
        Self::new(
            vr,
            name,
            description,
            Kind::Real {
                start: None,
                unit: None,
                min: None,
                max: None,
            },
        )
    }
    pub fn integer(vr: u32, name: &str, description: &str) -> Self {
        let mut v = Self::new(
            vr,
            name,
            description,
            Kind::Integer {
                start: None,
                min: None,
                max: None,
            },
        );
        v.variability = Variability::Discrete;
        v
    }
    pub fn boolean(vr: u32, name: &str, description: &str) -> Self {
        let mut v = Self::new(vr, name, description, Kind::Boolean { start: None });
        v.variability = Variability::Discrete;
        v
    }
    pub fn string(vr: u32, name: &str, description: &str) -> Self {
        let mut v = Self::new(vr, name, description, Kind::String { start: None });
        v.variability = Variability::Discrete;
        v
    }
    /// An enumeration of the model's declared type `declared_type`.
    pub fn enumeration(vr: u32, name: &str, description: &str, declared_type: &'static str) -> Self {
        let mut v = Self::new(
            vr,
            name,
            description,
            Kind::Enumeration {
                declared_type,
                start: None,
            },
        );
        v.variability = Variability::Discrete;
        v
    }

    /// The independent variable `time` (s): no start, no initial.
    pub fn time(vr: u32) -> Self {
        let mut v = Self::real(vr, "time", "simulation time").unit("s");
        v.causality = Causality::Independent;
        v.variability = Variability::Continuous;
        v.initial = None;
        v
    }

    /// Fixed parameter (set before initialisation ends) with its start value.
    pub fn parameter<T: Into<Start>>(mut self, start: T) -> Self {
        self.causality = Causality::Parameter;
        self.variability = Variability::Fixed;
        self.initial = Some(Initial::Exact);
        self.set_start(start.into());
        self
    }
    /// Tunable parameter (may also change between steps).
    pub fn tunable<T: Into<Start>>(self, start: T) -> Self {
        let mut v = self.parameter(start);
        v.variability = Variability::Tunable;
        v
    }
    /// Input with its start value; continuous for Reals, discrete otherwise.
    pub fn input<T: Into<Start>>(mut self, start: T) -> Self {
        self.causality = Causality::Input;
        self.initial = None;
        self.set_start(start.into());
        self
    }
    /// Output computed by the model (`initial = calculated`, no start).
    pub fn output(mut self) -> Self {
        self.causality = Causality::Output;
        self.initial = Some(Initial::Calculated);
        self
    }
    /// Calculated parameter (fixed by default; computed at initialisation from parameters).
    pub fn calculated_parameter(mut self) -> Self {
        self.causality = Causality::CalculatedParameter;
        self.variability = Variability::Fixed;
        self.initial = Some(Initial::Calculated);
        self
    }
    pub fn variability(mut self, v: Variability) -> Self {
        self.variability = v;
        self
    }
    pub fn unit(mut self, u: &'static str) -> Self {
        if let Kind::Real { unit, .. } = &mut self.kind {
            *unit = Some(u);
        }
        self
    }
    pub fn min(mut self, x: f64) -> Self {
        match &mut self.kind {
            Kind::Real { min, .. } => *min = Some(x),
            Kind::Integer { min, .. } => *min = Some(x as i32),
            _ => {}
        }
        self
    }
    pub fn max(mut self, x: f64) -> Self {
        match &mut self.kind {
            Kind::Real { max, .. } => *max = Some(x),
            Kind::Integer { max, .. } => *max = Some(x as i32),
            _ => {}
        }
        self
    }
    /// Direct dependencies of an output on inputs (value references); `&[]` = none.
    pub fn depends_on(mut self, inputs: &[u32]) -> Self {
        self.dependencies = Some(inputs.to_vec());
        self
    }
    /// Dependencies of an initial unknown on knowns (value references); `&[]` = none.
    pub fn initial_depends_on(mut self, knowns: &[u32]) -> Self {
        self.initial_dependencies = Some(knowns.to_vec());
        self
    }

    fn set_start(&mut self, s: Start) {
        match (&mut self.kind, s) {
            (Kind::Real { start, .. }, Start::Real(x)) => *start = Some(x),
            (Kind::Integer { start, .. }, Start::Integer(x)) => *start = Some(x),
            (Kind::Enumeration { start, .. }, Start::Integer(x)) => *start = Some(x),
            (Kind::Boolean { start }, Start::Boolean(x)) => *start = Some(x),
            (Kind::String { start }, Start::String(x)) => *start = Some(x),
            // A start of the wrong type is left unset; `validate` reports the missing start.
            _ => {}
        }
    }

    /// Whether the table entry is one of the causality/variability/initial combinations that
    /// FMI 2.0 allows (spec 2.2.7, table of combinations) with start present exactly when
    /// required. `Err` names the problem.
    pub fn validate(&self) -> Result<(), String> {
        use Causality as C;
        use Initial as I;
        use Variability as V;
        let ok_combo = match (self.causality, self.variability) {
            (C::Parameter, V::Fixed | V::Tunable) => self.initial == Some(I::Exact),
            (C::CalculatedParameter, V::Fixed | V::Tunable) => {
                matches!(self.initial, Some(I::Calculated | I::Approx))
            }
            (C::Input, V::Discrete | V::Continuous) => self.initial.is_none(),
            (C::Output, V::Constant) => self.initial == Some(I::Exact),
            (C::Output, V::Discrete | V::Continuous) => self.initial.is_some(),
            (C::Local, V::Constant) => self.initial == Some(I::Exact),
            (C::Local, V::Fixed | V::Tunable) => matches!(self.initial, Some(I::Calculated | I::Approx)),
            (C::Local, V::Discrete | V::Continuous) => self.initial.is_some(),
            (C::Independent, V::Continuous) => self.initial.is_none() && self.kind.base_type() == BaseType::Real,
            _ => false,
        };
        if !ok_combo {
            return Err(format!(
                "{}: causality {} / variability {} / initial {:?} is not allowed",
                self.name,
                self.causality.as_str(),
                self.variability.as_str(),
                self.initial.map(|i| i.as_str())
            ));
        }
        if self.variability == V::Continuous && self.kind.base_type() != BaseType::Real {
            return Err(format!("{}: only Reals can be continuous", self.name));
        }
        let needs_start = self.causality == C::Input || matches!(self.initial, Some(I::Exact | I::Approx));
        let forbids_start = self.causality == C::Independent || self.initial == Some(I::Calculated);
        if needs_start && !self.kind.has_start() {
            return Err(format!("{}: a start value is required", self.name));
        }
        if forbids_start && self.kind.has_start() {
            return Err(format!("{}: a start value is not allowed", self.name));
        }
        if let Kind::Real { start: Some(s), .. } = self.kind {
            if !s.is_finite() {
                return Err(format!("{}: non-finite start", self.name));
            }
        }
        if self.dependencies.is_some() && self.causality != C::Output {
            return Err(format!("{}: dependencies are only for outputs", self.name));
        }
        Ok(())
    }

    /// Whether `fmi2Set*` may change this variable in machine state `state`
    /// (FMI 2.0 CS, section 4.2.4: Instantiated: variability != constant with initial exact or
    /// approx; InitializationMode: initial exact, or input; StepComplete: input or tunable
    /// parameter).
    pub fn settable_in(&self, state: crate::state::MachineState) -> bool {
        use crate::state::MachineState as S;
        if self.variability == Variability::Constant || self.causality == Causality::Independent {
            return false;
        }
        let is_input = self.causality == Causality::Input;
        match state {
            S::Instantiated => is_input || matches!(self.initial, Some(Initial::Exact | Initial::Approx)),
            S::InitializationMode => is_input || self.initial == Some(Initial::Exact),
            S::StepComplete => {
                is_input || (self.causality == Causality::Parameter && self.variability == Variability::Tunable)
            }
            _ => false,
        }
    }
}

/// A start value of any base type (for the builder methods).
#[derive(Debug, Clone, PartialEq)]
pub enum Start {
    Real(f64),
    Integer(i32),
    Boolean(bool),
    String(String),
}

impl From<f64> for Start {
    fn from(x: f64) -> Self {
        Start::Real(x)
    }
}
impl From<i32> for Start {
    fn from(x: i32) -> Self {
        Start::Integer(x)
    }
}
impl From<bool> for Start {
    fn from(x: bool) -> Self {
        Start::Boolean(x)
    }
}
impl From<&str> for Start {
    fn from(x: &str) -> Self {
        Start::String(x.to_string())
    }
}

/// `n` Reals `base[1]..base[n]` with consecutive value references from `vr0`, built by `f`
/// from the element's (vr, name, 1-based index).
pub fn real_array(
    vr0: u32,
    base: &str,
    n: usize,
    description: &str,
    f: impl Fn(Variable, usize) -> Variable,
) -> Vec<Variable> {
    (1..=n)
        .map(|i| {
            let v = Variable::real(
                vr0 + i as u32 - 1,
                &format!("{base}[{i}]"),
                &format!("{description} {i}"),
            );
            f(v, i)
        })
        .collect()
}

/// `n` Reals `name[1]..name[n]` with consecutive value references from `vr0`, element `i`
/// (0-based) described as "`description` (joint i+1)" and finished by `f(variable, i)`: the
/// per-joint blocks of the arm's FMUs.
pub fn joint_reals(
    vr0: u32,
    name: &str,
    description: &str,
    n: usize,
    f: &dyn Fn(Variable, usize) -> Variable,
) -> Vec<Variable> {
    (0..n)
        .map(|i| {
            let v = Variable::real(
                vr0 + i as u32,
                &format!("{name}[{}]", i + 1),
                &format!("{description} (joint {})", i + 1),
            );
            f(v, i)
        })
        .collect()
}

/// Value references of the Reals a model stores itself (inputs and parameters), in table
/// order: what an FMU writes into its serialized state besides its continuous state.
pub fn stored_real_vrs(variables: &[Variable]) -> Vec<u32> {
    variables
        .iter()
        .filter(|v| {
            matches!(v.causality, Causality::Input | Causality::Parameter) && matches!(v.kind, Kind::Real { .. })
        })
        .map(|v| v.vr)
        .collect()
}
