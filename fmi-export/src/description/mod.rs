//! What an FMU says about itself, generated from its declarations (expanded by the same
//! table the C ABI serves): modelDescription.xml with a GUID derived from its content
//! (this file), documentation/index.html ([`html`]) and the markdown table of the README
//! ([`markdown`]); [`units`] holds the SI decomposition of the unit names.
mod html;
mod markdown;
mod units;

pub use html::documentation_html;
pub use markdown::markdown_table;
pub use units::si_unit;

use crate::logging::CATEGORIES;
use crate::model::{FmuModel, ModelInfo};
use crate::table::Table;
use crate::variable::{BaseType, Causality, Initial, Kind, Variability, Variable};
use hydroarm_model_description as md;
use sha2::{Digest, Sha256};

/// The FMI 2.0 scalar variables of `M` as its modelDescription lists them (its declarations
/// expanded; every problem of them joined in the error).
pub fn variables<M: FmuModel>() -> Result<Vec<Variable>, String> {
    Table::<M>::new().map(|t| t.vars).map_err(|e| e.join("; "))
}

/// Whether `v` is a continuous state: some variable is declared its derivative.
fn is_state(v: &Variable, vars: &[Variable]) -> bool {
    vars.iter().any(|w| w.derivative == Some(v.vr))
}

/// Problems of a variable table: an invalid combination, duplicate vr or name, unknown unit
/// or enumeration type, dependency on a non-input (or non-state), a derivative of a variable
/// that cannot be a state, or of a state that has another. Empty = valid.
pub fn check_table(info: &ModelInfo, vars: &[Variable]) -> Vec<String> {
    let mut errs = Vec::new();
    let mut vrs = std::collections::HashSet::new();
    let mut names = std::collections::HashSet::new();
    for v in vars {
        if let Err(e) = v.validate() {
            errs.push(e);
        }
        if !vrs.insert(v.vr) {
            errs.push(format!("{}: duplicate value reference {}", v.name, v.vr));
        }
        if !names.insert(v.name.as_str()) {
            errs.push(format!("{}: duplicate name", v.name));
        }
        match &v.kind {
            Kind::Real { unit: Some(u), .. } if si_unit(u).is_none() => {
                errs.push(format!("{}: unknown unit {u}", v.name))
            }
            Kind::Enumeration { declared_type, start } => {
                match info.enum_types.iter().find(|t| t.name == *declared_type) {
                    None => errs.push(format!("{}: unknown enumeration type {declared_type}", v.name)),
                    Some(t) => {
                        if let Some(s) = start {
                            if !t.items.iter().any(|it| it.1 == *s) {
                                errs.push(format!("{}: start {s} is not an item of {declared_type}", v.name));
                            }
                        }
                    }
                }
            }
            _ => {}
        }
        for dep in v.dependencies.iter().flatten() {
            if !vars.iter().any(|w| w.vr == *dep && (w.causality == Causality::Input || is_state(w, vars))) {
                errs.push(format!("{}: dependency vr {dep} is not an input or a continuous state", v.name));
            }
        }
        if let Some(of) = v.derivative {
            match vars.iter().find(|w| w.vr == of) {
                Some(w)
                    if w.kind.base_type() == BaseType::Real
                        && w.variability == Variability::Continuous
                        && matches!(w.causality, Causality::Output | Causality::Local) => {}
                _ => errs.push(format!("{}: derivative of vr {of}, not a continuous Real output or local", v.name)),
            }
            if vars.iter().filter(|w| w.derivative == Some(of)).count() > 1 {
                errs.push(format!("{}: vr {of} is declared the state of more than one derivative", v.name));
            }
        }
        for dep in v.initial_dependencies.iter().flatten() {
            if !vars
                .iter()
                .any(|w| w.vr == *dep && (w.causality == Causality::Input || w.initial == Some(Initial::Exact)))
            {
                errs.push(format!("{}: initial dependency vr {dep} is not a known (input or initial=exact)", v.name));
            }
        }
    }
    if vars.iter().filter(|v| v.causality == Causality::Independent).count() > 1 {
        errs.push("more than one independent variable".into());
    }
    errs
}

/// Whether the variable is an InitialUnknown of a Co-Simulation FMU (outputs with initial
/// approx/calculated, calculated parameters).
fn is_initial_unknown(v: &Variable) -> bool {
    (v.causality == Causality::Output && matches!(v.initial, Some(Initial::Approx | Initial::Calculated)))
        || v.causality == Causality::CalculatedParameter
}

fn opt_real(x: Option<f64>) -> Result<Option<String>, md::WriteError> {
    x.map(md::fmt_real).transpose()
}

/// The 1-based index in `vars` of the variable of value reference `vr`.
fn index_of_vr(vars: &[Variable], vr: u32) -> Option<usize> {
    vars.iter().position(|w| w.vr == vr).map(|i| i + 1)
}

fn scalar(v: &Variable, vars: &[Variable]) -> Result<md::ScalarVariable, md::WriteError> {
    let kind = match &v.kind {
        Kind::Real { start, unit, min, max } => md::VariableKind::Real(md::RealAttrs {
            unit: unit.map(str::to_string),
            min: opt_real(*min)?,
            max: opt_real(*max)?,
            start: opt_real(*start)?,
            derivative: v.derivative.and_then(|vr| index_of_vr(vars, vr)),
            ..Default::default()
        }),
        Kind::Integer { start, min, max } => {
            md::VariableKind::Integer(md::IntegerAttrs { start: *start, min: *min, max: *max, ..Default::default() })
        }
        Kind::Boolean { start } => md::VariableKind::Boolean(md::BooleanAttrs { start: *start, ..Default::default() }),
        Kind::String { start } => {
            md::VariableKind::String(md::StringAttrs { start: start.clone(), ..Default::default() })
        }
        Kind::Enumeration { declared_type, start } => md::VariableKind::Enumeration(md::EnumerationAttrs {
            declared_type: declared_type.to_string(),
            start: *start,
            ..Default::default()
        }),
    };
    Ok(md::ScalarVariable {
        name: v.name.clone(),
        value_reference: v.vr,
        description: (!v.description.is_empty()).then(|| v.description.clone()),
        causality: v.causality.as_str().into(),
        variability: v.variability.as_str().into(),
        initial: v.initial.map(|i| i.as_str().to_string()),
        kind,
    })
}

/// The model description structure with the given GUID.
pub fn build(info: &ModelInfo, vars: &[Variable], guid: &str) -> Result<md::ModelDescription, String> {
    let errs = check_table(info, vars);
    if !errs.is_empty() {
        return Err(errs.join("; "));
    }
    let e = |x: md::WriteError| x.to_string();
    // providesDirectionalDerivative of both interfaces, set in this one place.
    let directional = info.capabilities.provides_directional_derivative;
    // 1-based index of a value reference (dependencies are on inputs/exact: unique per vr among those).
    let index_of =
        |vr: u32, pred: &dyn Fn(&Variable) -> bool| vars.iter().position(|w| w.vr == vr && pred(w)).map(|i| i + 1);
    let deps = |list: &Option<Vec<u32>>, pred: &dyn Fn(&Variable) -> bool| -> Option<Vec<usize>> {
        list.as_ref().map(|l| {
            let mut d: Vec<usize> = l.iter().filter_map(|&vr| index_of(vr, pred)).collect();
            d.sort_unstable();
            d.dedup();
            d
        })
    };
    // The knowns of Outputs and Derivatives: inputs, and in Model Exchange the continuous states.
    let is_input = |w: &Variable| w.causality == Causality::Input || is_state(w, vars);
    let is_known = |w: &Variable| w.causality == Causality::Input || w.initial == Some(Initial::Exact);
    let outputs: Vec<md::Unknown> = vars
        .iter()
        .enumerate()
        .filter(|(_, v)| v.causality == Causality::Output)
        .map(|(i, v)| md::Unknown::new(i + 1, deps(&v.dependencies, &is_input).as_deref()))
        .collect();
    let derivatives: Vec<md::Unknown> = vars
        .iter()
        .enumerate()
        .filter(|(_, v)| v.derivative.is_some())
        .map(|(i, v)| md::Unknown::new(i + 1, deps(&v.dependencies, &is_input).as_deref()))
        .collect();
    // Model Exchange adds the continuous states and their derivatives (initial approx or
    // calculated) to the initial unknowns.
    let initial: Vec<md::Unknown> = vars
        .iter()
        .enumerate()
        .filter(|(_, v)| {
            is_initial_unknown(v)
                || ((v.derivative.is_some() || is_state(v, vars))
                    && matches!(v.initial, Some(Initial::Approx | Initial::Calculated)))
        })
        .map(|(i, v)| md::Unknown::new(i + 1, deps(&v.initial_dependencies, &is_known).as_deref()))
        .collect();

    let mut unit_names: Vec<&str> = vars
        .iter()
        .filter_map(|v| match v.kind {
            Kind::Real { unit: Some(u), .. } => Some(u),
            _ => None,
        })
        .collect();
    unit_names.sort_unstable();
    unit_names.dedup();
    let units = unit_names
        .iter()
        .map(|n| md::Unit { name: n.to_string(), base_unit: si_unit(n).expect("checked") })
        .collect::<Vec<_>>();

    let types = info
        .enum_types
        .iter()
        .map(|t| md::SimpleType {
            name: t.name.into(),
            description: (!t.description.is_empty()).then(|| t.description.into()),
            enumeration: md::EnumerationType {
                items: t
                    .items
                    .iter()
                    .map(|(n, val, d)| md::EnumItem {
                        name: n.to_string(),
                        value: *val,
                        description: (!d.is_empty()).then(|| d.to_string()),
                    })
                    .collect(),
            },
        })
        .collect::<Vec<_>>();

    Ok(md::ModelDescription {
        fmi_version: "2.0".into(),
        model_name: info.model_name.into(),
        guid: guid.into(),
        description: Some(info.description.into()),
        author: (!info.author.is_empty()).then(|| info.author.into()),
        version: Some(info.version.into()),
        license: None,
        generation_tool: Some(concat!("hydroarm-fmi-export ", env!("CARGO_PKG_VERSION")).into()),
        variable_naming_convention: "structured".into(),
        number_of_event_indicators: info.event_indicators as u32,
        model_exchange: info.model_exchange.then(|| md::ModelExchange {
            model_identifier: info.model_identifier.into(),
            needs_execution_tool: false,
            completed_integrator_step_not_needed: false,
            can_be_instantiated_only_once_per_process: false,
            can_not_use_memory_management_functions: true,
            can_get_and_set_fmu_state: true,
            can_serialize_fmu_state: true,
            provides_directional_derivative: directional,
        }),
        co_simulation: md::CoSimulation {
            model_identifier: info.model_identifier.into(),
            needs_execution_tool: false,
            can_handle_variable_communication_step_size: info.can_handle_variable_step,
            can_interpolate_inputs: info.capabilities.can_interpolate_inputs,
            max_output_derivative_order: info.capabilities.max_output_derivative_order,
            can_run_asynchronuously: false,
            can_be_instantiated_only_once_per_process: false,
            can_not_use_memory_management_functions: true,
            can_get_and_set_fmu_state: true,
            can_serialize_fmu_state: true,
            provides_directional_derivative: directional,
        },
        unit_definitions: (!units.is_empty()).then_some(md::UnitDefinitions { units }),
        type_definitions: (!types.is_empty()).then_some(md::TypeDefinitions { simple_types: types }),
        log_categories: Some(md::LogCategories {
            categories: CATEGORIES
                .iter()
                .map(|(n, d)| md::Category { name: n.to_string(), description: Some(d.to_string()) })
                .collect(),
        }),
        default_experiment: Some(md::DefaultExperiment {
            start_time: Some(md::fmt_real(info.start_time).map_err(e)?),
            stop_time: Some(md::fmt_real(info.stop_time).map_err(e)?),
            tolerance: Some(md::fmt_real(info.tolerance).map_err(e)?),
            step_size: Some(md::fmt_real(info.step_size).map_err(e)?),
        }),
        model_variables: md::ModelVariables {
            variables: vars.iter().map(|v| scalar(v, vars)).collect::<Result<_, _>>().map_err(e)?,
        },
        model_structure: md::ModelStructure {
            outputs: (!outputs.is_empty()).then_some(md::Unknowns { unknowns: outputs }),
            derivatives: (!derivatives.is_empty()).then_some(md::Unknowns { unknowns: derivatives }),
            initial_unknowns: (!initial.is_empty()).then_some(md::Unknowns { unknowns: initial }),
        },
    })
}

const GUID_PLACEHOLDER: &str = "{00000000-0000-0000-0000-000000000000}";

/// The GUID: SHA-256 of the XML written with a zero GUID, as {8-4-4-4-12} hex.
pub fn guid_of(info: &ModelInfo, vars: &[Variable]) -> Result<String, String> {
    let xml = build(info, vars, GUID_PLACEHOLDER)?.to_xml().map_err(|e| e.to_string())?;
    let h = Sha256::digest(xml.as_bytes());
    let x: String = h[..16].iter().map(|b| format!("{b:02x}")).collect();
    Ok(format!("{{{}-{}-{}-{}-{}}}", &x[0..8], &x[8..12], &x[12..16], &x[16..20], &x[20..32]))
}

/// The complete modelDescription.xml of model `M`.
pub fn model_description_xml<M: FmuModel>() -> Result<String, String> {
    let (info, vars) = (M::info(), variables::<M>()?);
    let guid = guid_of(&info, &vars)?;
    build(&info, &vars, &guid)?.to_xml().map_err(|e| e.to_string())
}

/// The GUID of model `M`.
pub fn guid<M: FmuModel>() -> Result<String, String> {
    guid_of(&M::info(), &variables::<M>()?)
}
