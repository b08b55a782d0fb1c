//! Derivatives a model may provide, and the capability flags that declare them.
//!
//! Three optional FMI 2.0 capabilities, each declared by one flag of [`Capabilities`] (part
//! of [`crate::ModelInfo`], written into modelDescription.xml from there) and implemented by
//! one method of [`crate::FmuModel`], whose default refuses:
//!
//! | flag | call | method |
//! |---|---|---|
//! | `providesDirectionalDerivative` | fmi2GetDirectionalDerivative (2.1.9) | [`crate::FmuModel::directional_derivative`] |
//! | `maxOutputDerivativeOrder` | fmi2GetRealOutputDerivatives (4.2.1) | [`crate::FmuModel::output_derivatives`] |
//! | `canInterpolateInputs` | fmi2SetRealInputDerivatives (4.2.1) | [`crate::FmuModel::set_input_derivatives`] |
//!
//! The machinery refuses a call whose flag is false before the model is asked, and checks
//! every pointer, count, value reference, order and value against the standard's rules (see
//! [`DerivativeMode`] for which unknowns and knowns each mode allows); the model only
//! computes. A model that sets a flag must implement the method (the refusing default would
//! make the flag a lie: the tests of each model exercise what it declares).

/// The optional capabilities a model declares (modelDescription.xml's CoSimulation element).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Capabilities {
    /// `providesDirectionalDerivative`: fmi2GetDirectionalDerivative is implemented.
    pub provides_directional_derivative: bool,
    /// `canInterpolateInputs`: fmi2SetRealInputDerivatives of order 1 is used by the next steps.
    pub can_interpolate_inputs: bool,
    /// `maxOutputDerivativeOrder`: fmi2GetRealOutputDerivatives answers orders 1..=this.
    pub max_output_derivative_order: u32,
}

/// The mode in which partial derivatives are asked, with the sets the standard (2.1.9) allows:
/// `v_unknown = h(v_known, v_rest)`, `dv_unknown = dh/dv_known dv_known`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DerivativeMode {
    /// Initialization Mode: unknowns are the Real InitialUnknowns (outputs with initial
    /// approx/calculated, calculated parameters); knowns are Real inputs and Real variables
    /// with initial = "exact" (the parameters an initial unknown's dependencies may name).
    Initialization,
    /// Co-Simulation Step Mode (stepComplete, stepFailed, terminated, error): unknowns are the
    /// Real outputs; knowns are the Real inputs (the only variables a master sets between
    /// steps; their partials at the current instant).
    Step,
    /// Model Exchange Continuous-Time Mode: unknowns are the Real continuous outputs and the
    /// state derivatives; knowns are the Real inputs and the continuous states.
    ContinuousTime,
}

/// The message of a capability the model does not provide (the default methods).
pub(crate) fn not_provided(flag: &str) -> crate::FmuError {
    crate::FmuError::new(format!("not provided by this model ({flag})"))
}
