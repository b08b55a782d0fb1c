//! FMI 2.0 `modelDescription.xml`: serde structs mirroring the schema (fmi2ModelDescription.xsd)
//! and the quick-xml writer.
//!
//! Only what an FMI 2.0 Model Exchange and Co-Simulation FMU needs is modelled. Element order
//! follows the schema's `xs:sequence` (ModelExchange, CoSimulation, UnitDefinitions,
//! TypeDefinitions, LogCategories, DefaultExperiment, ModelVariables, ModelStructure); XML
//! attributes are the fields renamed with `@`; optional attributes are skipped when `None`. Numbers are stored as strings formatted
//! by [`fmt_real`] so that the XML holds the exact (round-trip) value of every `f64`.
use serde::Serialize;

/// Root element `fmiModelDescription`.
#[derive(Debug, Clone, Serialize, PartialEq)]
#[serde(rename = "fmiModelDescription")]
pub struct ModelDescription {
    #[serde(rename = "@fmiVersion")]
    pub fmi_version: String,
    #[serde(rename = "@modelName")]
    pub model_name: String,
    #[serde(rename = "@guid")]
    pub guid: String,
    #[serde(rename = "@description", skip_serializing_if = "Option::is_none")]
    pub description: Option<String>,
    #[serde(rename = "@author", skip_serializing_if = "Option::is_none")]
    pub author: Option<String>,
    #[serde(rename = "@version", skip_serializing_if = "Option::is_none")]
    pub version: Option<String>,
    #[serde(rename = "@license", skip_serializing_if = "Option::is_none")]
    pub license: Option<String>,
    #[serde(rename = "@generationTool", skip_serializing_if = "Option::is_none")]
    pub generation_tool: Option<String>,
    #[serde(rename = "@variableNamingConvention")]
    pub variable_naming_convention: String,
    #[serde(rename = "@numberOfEventIndicators")]
    pub number_of_event_indicators: u32,
    #[serde(rename = "ModelExchange", skip_serializing_if = "Option::is_none")]
    pub model_exchange: Option<ModelExchange>,
    #[serde(rename = "CoSimulation")]
    pub co_simulation: CoSimulation,
    #[serde(rename = "UnitDefinitions", skip_serializing_if = "Option::is_none")]
    pub unit_definitions: Option<UnitDefinitions>,
    #[serde(rename = "TypeDefinitions", skip_serializing_if = "Option::is_none")]
    pub type_definitions: Option<TypeDefinitions>,
    #[serde(rename = "LogCategories", skip_serializing_if = "Option::is_none")]
    pub log_categories: Option<LogCategories>,
    #[serde(rename = "DefaultExperiment", skip_serializing_if = "Option::is_none")]
    pub default_experiment: Option<DefaultExperiment>,
    #[serde(rename = "ModelVariables")]
    pub model_variables: ModelVariables,
    #[serde(rename = "ModelStructure")]
    pub model_structure: ModelStructure,
}

/// `ModelExchange` element: model identifier and capability flags.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct ModelExchange {
    #[serde(rename = "@modelIdentifier")]
    pub model_identifier: String,
    #[serde(rename = "@needsExecutionTool")]
    pub needs_execution_tool: bool,
    #[serde(rename = "@completedIntegratorStepNotNeeded")]
    pub completed_integrator_step_not_needed: bool,
    #[serde(rename = "@canBeInstantiatedOnlyOncePerProcess")]
    pub can_be_instantiated_only_once_per_process: bool,
    #[serde(rename = "@canNotUseMemoryManagementFunctions")]
    pub can_not_use_memory_management_functions: bool,
    #[serde(rename = "@canGetAndSetFMUstate")]
    pub can_get_and_set_fmu_state: bool,
    #[serde(rename = "@canSerializeFMUstate")]
    pub can_serialize_fmu_state: bool,
    #[serde(rename = "@providesDirectionalDerivative")]
    pub provides_directional_derivative: bool,
}

/// `CoSimulation` element: model identifier and capability flags.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct CoSimulation {
    #[serde(rename = "@modelIdentifier")]
    pub model_identifier: String,
    #[serde(rename = "@needsExecutionTool")]
    pub needs_execution_tool: bool,
    #[serde(rename = "@canHandleVariableCommunicationStepSize")]
    pub can_handle_variable_communication_step_size: bool,
    #[serde(rename = "@canInterpolateInputs")]
    pub can_interpolate_inputs: bool,
    #[serde(rename = "@maxOutputDerivativeOrder")]
    pub max_output_derivative_order: u32,
    #[serde(rename = "@canRunAsynchronuously")]
    pub can_run_asynchronuously: bool,
    #[serde(rename = "@canBeInstantiatedOnlyOncePerProcess")]
    pub can_be_instantiated_only_once_per_process: bool,
    #[serde(rename = "@canNotUseMemoryManagementFunctions")]
    pub can_not_use_memory_management_functions: bool,
    #[serde(rename = "@canGetAndSetFMUstate")]
    pub can_get_and_set_fmu_state: bool,
    #[serde(rename = "@canSerializeFMUstate")]
    pub can_serialize_fmu_state: bool,
    #[serde(rename = "@providesDirectionalDerivative")]
    pub provides_directional_derivative: bool,
}

#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct UnitDefinitions {
    #[serde(rename = "Unit")]
    pub units: Vec<Unit>,
}

/// `Unit` with its SI `BaseUnit` exponents.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct Unit {
    #[serde(rename = "@name")]
    pub name: String,
    #[serde(rename = "BaseUnit")]
    pub base_unit: BaseUnit,
}

/// Exponents of the SI base units (plus rad); zero exponents are omitted.
#[derive(Debug, Clone, Copy, Default, Serialize, PartialEq, Eq)]
pub struct BaseUnit {
    #[serde(rename = "@kg", skip_serializing_if = "is_zero")]
    pub kg: i32,
    #[serde(rename = "@m", skip_serializing_if = "is_zero")]
    pub m: i32,
    #[serde(rename = "@s", skip_serializing_if = "is_zero")]
    pub s: i32,
    #[serde(rename = "@A", skip_serializing_if = "is_zero")]
    pub a: i32,
    #[serde(rename = "@K", skip_serializing_if = "is_zero")]
    pub k: i32,
    #[serde(rename = "@mol", skip_serializing_if = "is_zero")]
    pub mol: i32,
    #[serde(rename = "@cd", skip_serializing_if = "is_zero")]
    pub cd: i32,
    #[serde(rename = "@rad", skip_serializing_if = "is_zero")]
    pub rad: i32,
}

fn is_zero(x: &i32) -> bool {
    *x == 0
}

#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct TypeDefinitions {
    #[serde(rename = "SimpleType")]
    pub simple_types: Vec<SimpleType>,
}

/// `SimpleType`: here only enumeration types are declared.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct SimpleType {
    #[serde(rename = "@name")]
    pub name: String,
    #[serde(rename = "@description", skip_serializing_if = "Option::is_none")]
    pub description: Option<String>,
    #[serde(rename = "Enumeration")]
    pub enumeration: EnumerationType,
}

#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct EnumerationType {
    #[serde(rename = "Item")]
    pub items: Vec<EnumItem>,
}

#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct EnumItem {
    #[serde(rename = "@name")]
    pub name: String,
    #[serde(rename = "@value")]
    pub value: i32,
    #[serde(rename = "@description", skip_serializing_if = "Option::is_none")]
    pub description: Option<String>,
}

#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct LogCategories {
    #[serde(rename = "Category")]
    pub categories: Vec<Category>,
}

#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct Category {
    #[serde(rename = "@name")]
    pub name: String,
    #[serde(rename = "@description", skip_serializing_if = "Option::is_none")]
    pub description: Option<String>,
}

#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct DefaultExperiment {
    #[serde(rename = "@startTime", skip_serializing_if = "Option::is_none")]
    pub start_time: Option<String>,
    #[serde(rename = "@stopTime", skip_serializing_if = "Option::is_none")]
    pub stop_time: Option<String>,
    #[serde(rename = "@tolerance", skip_serializing_if = "Option::is_none")]
    pub tolerance: Option<String>,
    #[serde(rename = "@stepSize", skip_serializing_if = "Option::is_none")]
    pub step_size: Option<String>,
}

#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct ModelVariables {
    #[serde(rename = "ScalarVariable")]
    pub variables: Vec<ScalarVariable>,
}

/// `ScalarVariable` with exactly one type element.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct ScalarVariable {
    #[serde(rename = "@name")]
    pub name: String,
    #[serde(rename = "@valueReference")]
    pub value_reference: u32,
    #[serde(rename = "@description", skip_serializing_if = "Option::is_none")]
    pub description: Option<String>,
    #[serde(rename = "@causality")]
    pub causality: String,
    #[serde(rename = "@variability")]
    pub variability: String,
    #[serde(rename = "@initial", skip_serializing_if = "Option::is_none")]
    pub initial: Option<String>,
    #[serde(rename = "$value")]
    pub kind: VariableKind,
}

/// The type element of a `ScalarVariable` (the serde variant name is the element name).
#[derive(Debug, Clone, Serialize, PartialEq)]
pub enum VariableKind {
    Real(RealAttrs),
    Integer(IntegerAttrs),
    Boolean(BooleanAttrs),
    String(StringAttrs),
    Enumeration(EnumerationAttrs),
}

#[derive(Debug, Clone, Default, Serialize, PartialEq)]
pub struct RealAttrs {
    #[serde(rename = "@declaredType", skip_serializing_if = "Option::is_none")]
    pub declared_type: Option<String>,
    #[serde(rename = "@quantity", skip_serializing_if = "Option::is_none")]
    pub quantity: Option<String>,
    #[serde(rename = "@unit", skip_serializing_if = "Option::is_none")]
    pub unit: Option<String>,
    #[serde(rename = "@min", skip_serializing_if = "Option::is_none")]
    pub min: Option<String>,
    #[serde(rename = "@max", skip_serializing_if = "Option::is_none")]
    pub max: Option<String>,
    #[serde(rename = "@nominal", skip_serializing_if = "Option::is_none")]
    pub nominal: Option<String>,
    #[serde(rename = "@start", skip_serializing_if = "Option::is_none")]
    pub start: Option<String>,
    /// A state derivative: the 1-based index of its state in ModelVariables.
    #[serde(rename = "@derivative", skip_serializing_if = "Option::is_none")]
    pub derivative: Option<usize>,
}

#[derive(Debug, Clone, Default, Serialize, PartialEq)]
pub struct IntegerAttrs {
    #[serde(rename = "@declaredType", skip_serializing_if = "Option::is_none")]
    pub declared_type: Option<String>,
    #[serde(rename = "@min", skip_serializing_if = "Option::is_none")]
    pub min: Option<i32>,
    #[serde(rename = "@max", skip_serializing_if = "Option::is_none")]
    pub max: Option<i32>,
    #[serde(rename = "@start", skip_serializing_if = "Option::is_none")]
    pub start: Option<i32>,
}

#[derive(Debug, Clone, Default, Serialize, PartialEq)]
pub struct BooleanAttrs {
    #[serde(rename = "@declaredType", skip_serializing_if = "Option::is_none")]
    pub declared_type: Option<String>,
    #[serde(rename = "@start", skip_serializing_if = "Option::is_none")]
    pub start: Option<bool>,
}

#[derive(Debug, Clone, Default, Serialize, PartialEq)]
pub struct StringAttrs {
    #[serde(rename = "@declaredType", skip_serializing_if = "Option::is_none")]
    pub declared_type: Option<String>,
    #[serde(rename = "@start", skip_serializing_if = "Option::is_none")]
    pub start: Option<String>,
}

#[derive(Debug, Clone, Default, Serialize, PartialEq)]
pub struct EnumerationAttrs {
    #[serde(rename = "@declaredType")]
    pub declared_type: String,
    #[serde(rename = "@min", skip_serializing_if = "Option::is_none")]
    pub min: Option<i32>,
    #[serde(rename = "@max", skip_serializing_if = "Option::is_none")]
    pub max: Option<i32>,
    #[serde(rename = "@start", skip_serializing_if = "Option::is_none")]
    pub start: Option<i32>,
}

/// `ModelStructure`; `Outputs`, `Derivatives` and `InitialUnknowns` are omitted when empty.
#[derive(Debug, Clone, Default, Serialize, PartialEq)]
pub struct ModelStructure {
    #[serde(rename = "Outputs", skip_serializing_if = "Option::is_none")]
    pub outputs: Option<Unknowns>,
    #[serde(rename = "Derivatives", skip_serializing_if = "Option::is_none")]
    pub derivatives: Option<Unknowns>,
    #[serde(rename = "InitialUnknowns", skip_serializing_if = "Option::is_none")]
    pub initial_unknowns: Option<Unknowns>,
}

#[derive(Debug, Clone, Default, Serialize, PartialEq)]
pub struct Unknowns {
    #[serde(rename = "Unknown")]
    pub unknowns: Vec<Unknown>,
}

/// `Unknown`: 1-based `index` into ModelVariables; `dependencies` `None` = depends on all
/// knowns, `Some(vec![])` = depends on none (written as `dependencies=""`).
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct Unknown {
    #[serde(rename = "@index")]
    pub index: usize,
    #[serde(rename = "@dependencies", skip_serializing_if = "Option::is_none")]
    pub dependencies: Option<String>,
}

impl Unknown {
    /// An unknown with an explicit (possibly empty) list of 1-based dependency indices.
    pub fn new(index: usize, dependencies: Option<&[usize]>) -> Self {
        Unknown {
            index,
            dependencies: dependencies.map(|d| d.iter().map(|i| i.to_string()).collect::<Vec<_>>().join(" ")),
        }
    }
}

/// An `f64` as the shortest string that parses back to the same value (valid `xs:double`).
/// Non-finite values have no place in a model description and are rejected.
pub fn fmt_real(x: f64) -> Result<String, WriteError> {
    if !x.is_finite() {
        return Err(WriteError::NonFinite(x));
    }
    // `{:?}` is Rust's shortest round-trip representation: "1.0", "1e-5", "0.143".
    Ok(format!("{x:?}"))
}

/// Errors of the writer.
#[derive(Debug)]
pub enum WriteError {
    Serialize(String),
    NonFinite(f64),
}

impl std::fmt::Display for WriteError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            WriteError::Serialize(s) => write!(f, "modelDescription serialization failed: {s}"),
            WriteError::NonFinite(x) => write!(f, "non-finite number {x} in modelDescription"),
        }
    }
}

impl std::error::Error for WriteError {}

impl ModelDescription {
    /// The document: XML declaration, then the root element indented by 2 spaces.
    pub fn to_xml(&self) -> Result<String, WriteError> {
        let mut body = String::new();
        let mut ser = quick_xml::se::Serializer::new(&mut body);
        ser.indent(' ', 2);
        self.serialize(ser).map_err(|e| WriteError::Serialize(e.to_string()))?;
        Ok(format!("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n{body}\n"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> ModelDescription {
        ModelDescription {
            fmi_version: "2.0".into(),
            model_name: "m".into(),
            guid: "{00000000-0000-0000-0000-000000000000}".into(),
            description: Some("a <test> & \"quote\"".into()),
            author: None,
            version: None,
            license: None,
            generation_tool: Some("t".into()),
            variable_naming_convention: "structured".into(),
            number_of_event_indicators: 0,
            model_exchange: None,
            co_simulation: CoSimulation {
                model_identifier: "m".into(),
                needs_execution_tool: false,
                can_handle_variable_communication_step_size: true,
                can_interpolate_inputs: false,
                max_output_derivative_order: 0,
                can_run_asynchronuously: false,
                can_be_instantiated_only_once_per_process: false,
                can_not_use_memory_management_functions: true,
                can_get_and_set_fmu_state: true,
                can_serialize_fmu_state: true,
                provides_directional_derivative: false,
            },
            unit_definitions: Some(UnitDefinitions {
                units: vec![Unit {
                    name: "N.m".into(),
                    base_unit: BaseUnit { kg: 1, m: 2, s: -2, ..Default::default() },
                }],
            }),
            type_definitions: None,
            log_categories: None,
            default_experiment: None,
            model_variables: ModelVariables {
                variables: vec![
                    ScalarVariable {
                        name: "time".into(),
                        value_reference: 0,
                        description: None,
                        causality: "independent".into(),
                        variability: "continuous".into(),
                        initial: None,
                        kind: VariableKind::Real(RealAttrs { unit: Some("s".into()), ..Default::default() }),
                    },
                    ScalarVariable {
                        name: "on".into(),
                        value_reference: 1,
                        description: None,
                        causality: "parameter".into(),
                        variability: "fixed".into(),
                        initial: Some("exact".into()),
                        kind: VariableKind::Boolean(BooleanAttrs { start: Some(true), ..Default::default() }),
                    },
                ],
            },
            model_structure: ModelStructure::default(),
        }
    }

    #[test]
    fn writes_schema_shaped_xml() {
        let xml = sample().to_xml().unwrap();
        assert!(xml.starts_with("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<fmiModelDescription "));
        assert!(xml.contains("<BaseUnit kg=\"1\" m=\"2\" s=\"-2\"/>"), "{xml}");
        assert!(xml.contains("<Real unit=\"s\"/>"), "{xml}");
        assert!(xml.contains("<Boolean start=\"true\"/>"), "{xml}");
        assert!(xml.contains("a &lt;test&gt; &amp; &quot;quote&quot;"), "{xml}");
        assert!(!xml.contains("ModelStructure>") || xml.contains("<ModelStructure/>"));
        // element order of the schema's sequence
        let co = xml.find("<CoSimulation").unwrap();
        let ud = xml.find("<UnitDefinitions").unwrap();
        let mv = xml.find("<ModelVariables").unwrap();
        let ms = xml.find("<ModelStructure").unwrap();
        assert!(co < ud && ud < mv && mv < ms);
    }

    #[test]
    fn reals_round_trip_and_reject_non_finite() {
        for x in [0.143, 1.0, -2.5e-12, 9000.0, 1.0 / 3.0] {
            assert_eq!(fmt_real(x).unwrap().parse::<f64>().unwrap().to_bits(), x.to_bits());
        }
        assert!(fmt_real(f64::NAN).is_err());
        assert!(fmt_real(f64::INFINITY).is_err());
    }

    #[test]
    fn unknown_dependencies() {
        assert_eq!(Unknown::new(3, Some(&[1, 2])).dependencies.as_deref(), Some("1 2"));
        assert_eq!(Unknown::new(3, Some(&[])).dependencies.as_deref(), Some(""));
        assert_eq!(Unknown::new(3, None).dependencies, None);
    }
}
