//! One FMI 2.0 scalar variable as modelDescription.xml lists it, with the standard's rules on
//! its attributes. A model never writes these: they are expanded from its declarations
//! ([`crate::declare`]) by the table ([`crate::table`]).

/// `causality` attribute.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Causality {
    Parameter,
    CalculatedParameter,
    Input,
    Output,
    Local,
    Independent,
}

/// `variability` attribute.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Variability {
    Constant,
    Fixed,
    Tunable,
    Discrete,
    Continuous,
}

/// `initial` attribute.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Initial {
    Exact,
    Approx,
    Calculated,
}

impl Causality {
    const ALL: [Causality; 6] = [
        Causality::Parameter,
        Causality::CalculatedParameter,
        Causality::Input,
        Causality::Output,
        Causality::Local,
        Causality::Independent,
    ];
    /// The causality an attribute value names.
    pub fn from_name(s: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|c| c.as_str() == s)
    }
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
    const ALL: [Variability; 5] = [
        Variability::Constant,
        Variability::Fixed,
        Variability::Tunable,
        Variability::Discrete,
        Variability::Continuous,
    ];
    /// The variability an attribute value names.
    pub fn from_name(s: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|v| v.as_str() == s)
    }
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
    /// The initial an attribute value names.
    pub fn from_name(s: &str) -> Option<Self> {
        [Initial::Exact, Initial::Approx, Initial::Calculated].into_iter().find(|i| i.as_str() == s)
    }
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
    pub(crate) fn has_start(&self) -> bool {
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
    /// A state derivative: the value reference of the continuous state it is the time
    /// derivative of (the `derivative` attribute, there as the state's index).
    pub derivative: Option<u32>,
}

impl Variable {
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
        if self.dependencies.is_some() && self.causality != C::Output && self.derivative.is_none() {
            return Err(format!("{}: dependencies are only for outputs and state derivatives", self.name));
        }
        if self.derivative.is_some() && (self.kind.base_type() != BaseType::Real || self.variability != V::Continuous) {
            return Err(format!("{}: a state derivative must be a continuous Real", self.name));
        }
        Ok(())
    }

    /// Whether `fmi2Set*` may change this variable in machine state `state`
    /// (FMI 2.0 CS, section 4.2.4, and ME, 3.2.3: Instantiated: variability != constant with
    /// initial exact or approx; InitializationMode: initial exact, or input; StepComplete and
    /// EventMode: input or tunable parameter; ContinuousTimeMode: continuous input).
    pub fn settable_in(&self, state: crate::state::MachineState) -> bool {
        use crate::state::MachineState as S;
        if self.variability == Variability::Constant || self.causality == Causality::Independent {
            return false;
        }
        let is_input = self.causality == Causality::Input;
        match state {
            S::Instantiated => is_input || matches!(self.initial, Some(Initial::Exact | Initial::Approx)),
            S::InitializationMode => is_input || self.initial == Some(Initial::Exact),
            S::StepComplete | S::EventMode => {
                is_input || (self.causality == Causality::Parameter && self.variability == Variability::Tunable)
            }
            S::ContinuousTimeMode => is_input && self.variability == Variability::Continuous,
            _ => false,
        }
    }
}
