//! What a host reads from an FMU's `modelDescription.xml` (FMI 2.0): the GUID, the
//! Co-Simulation model identifier and capabilities, the default experiment, and every scalar
//! variable with its value reference, base type, causality, variability, initial and start.
//! Unknown elements and attributes are skipped; the defaults are the standard's (causality
//! `local`, variability `continuous`).
use crate::Error;
use quick_xml::events::{BytesStart, Event};
use std::collections::HashMap;

/// The base type of a scalar variable (its child element).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum BaseType {
    Real,
    Integer,
    Boolean,
    String,
    Enumeration,
}

pub use hydroarm_fmi_export::variable::{Causality, Initial, Variability};

/// One `ScalarVariable`.
#[derive(Debug, Clone, PartialEq)]
pub struct ScalarVariable {
    pub name: String,
    pub value_reference: u32,
    pub description: Option<String>,
    pub causality: Causality,
    pub variability: Variability,
    pub initial: Option<Initial>,
    pub base_type: BaseType,
    /// The `start` attribute of the type element, as written.
    pub start: Option<String>,
    /// `declaredType` of the type element (a `SimpleType` name).
    pub declared_type: Option<String>,
}

/// The `CoSimulation` element.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct CoSimulation {
    pub model_identifier: String,
    pub can_handle_variable_communication_step_size: bool,
    pub can_get_and_set_fmu_state: bool,
    pub can_serialize_fmu_state: bool,
}

/// The `DefaultExperiment` element (times in s).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct DefaultExperiment {
    pub start_time: Option<f64>,
    pub stop_time: Option<f64>,
    pub tolerance: Option<f64>,
    pub step_size: Option<f64>,
}

/// A parsed `modelDescription.xml`.
#[derive(Debug, Clone)]
pub struct ModelDescription {
    pub fmi_version: String,
    pub model_name: String,
    pub guid: String,
    pub description: Option<String>,
    pub generation_tool: Option<String>,
    pub co_simulation: Option<CoSimulation>,
    pub default_experiment: Option<DefaultExperiment>,
    /// In document order (the 1-based indices of `ModelStructure` count in this order).
    pub variables: Vec<ScalarVariable>,
    by_name: HashMap<String, usize>,
}

fn attributes(e: &BytesStart) -> Result<HashMap<String, String>, Error> {
    let mut out = HashMap::new();
    for a in e.attributes() {
        let a = a.map_err(|err| Error::Description(format!("bad attribute: {err}")))?;
        let key = String::from_utf8_lossy(a.key.as_ref()).into_owned();
        let value =
            a.unescape_value().map_err(|err| Error::Description(format!("attribute {key}: {err}")))?.into_owned();
        out.insert(key, value);
    }
    Ok(out)
}

fn parse_bool(what: &str, v: Option<&String>) -> Result<bool, Error> {
    match v.map(String::as_str) {
        None | Some("false") | Some("0") => Ok(false),
        Some("true") | Some("1") => Ok(true),
        Some(x) => Err(Error::Description(format!("{what} = {x:?} is not a boolean"))),
    }
}

fn parse_f64(what: &str, v: Option<&String>) -> Result<Option<f64>, Error> {
    v.map(|x| x.trim().parse().map_err(|_| Error::Description(format!("{what} = {x:?} is not a number")))).transpose()
}

fn causality(v: Option<&str>) -> Result<Causality, Error> {
    let v = v.unwrap_or("local");
    Causality::from_name(v).ok_or_else(|| Error::Description(format!("unknown causality {v:?}")))
}

fn variability(v: Option<&str>) -> Result<Variability, Error> {
    let v = v.unwrap_or("continuous");
    Variability::from_name(v).ok_or_else(|| Error::Description(format!("unknown variability {v:?}")))
}

fn initial(v: Option<&str>) -> Result<Option<Initial>, Error> {
    v.map(|v| Initial::from_name(v).ok_or_else(|| Error::Description(format!("unknown initial {v:?}")))).transpose()
}

fn base_type(element: &[u8]) -> Option<BaseType> {
    Some(match element {
        b"Real" => BaseType::Real,
        b"Integer" => BaseType::Integer,
        b"Boolean" => BaseType::Boolean,
        b"String" => BaseType::String,
        b"Enumeration" => BaseType::Enumeration,
        _ => return None,
    })
}

/// A `ScalarVariable` whose type element has not been read yet.
struct Pending {
    attrs: HashMap<String, String>,
    typed: Option<ScalarVariable>,
}

impl Pending {
    fn typed(&mut self, ty: BaseType, type_attrs: HashMap<String, String>) -> Result<(), Error> {
        let a = &self.attrs;
        let name = a.get("name").ok_or_else(|| Error::Description("a ScalarVariable without name".into()))?.clone();
        let bad = |m: String| Error::Description(format!("variable {name:?}: {m}"));
        let vr = a
            .get("valueReference")
            .ok_or_else(|| bad("no valueReference".into()))?
            .parse::<u32>()
            .map_err(|e| bad(format!("valueReference: {e}")))?;
        if self.typed.is_some() {
            return Err(bad("more than one type element".into()));
        }
        self.typed = Some(ScalarVariable {
            value_reference: vr,
            description: a.get("description").cloned(),
            causality: causality(a.get("causality").map(String::as_str)).map_err(|e| bad(e.to_string()))?,
            variability: variability(a.get("variability").map(String::as_str)).map_err(|e| bad(e.to_string()))?,
            initial: initial(a.get("initial").map(String::as_str)).map_err(|e| bad(e.to_string()))?,
            base_type: ty,
            start: type_attrs.get("start").cloned(),
            declared_type: type_attrs.get("declaredType").cloned(),
            name,
        });
        Ok(())
    }
}

impl ModelDescription {
    /// Parse the text of a `modelDescription.xml`.
    pub fn parse(xml: &str) -> Result<Self, Error> {
        let mut reader = quick_xml::Reader::from_str(xml);
        let mut root: Option<HashMap<String, String>> = None;
        let mut co_simulation = None;
        let mut default_experiment = None;
        let mut variables = Vec::new();
        let mut pending: Option<Pending> = None;
        // Element names from the root down to the current element.
        let mut path: Vec<Vec<u8>> = Vec::new();
        loop {
            let event = reader.read_event().map_err(|e| Error::Description(format!("not well-formed XML: {e}")))?;
            let (e, empty) = match event {
                Event::Start(e) => (e, false),
                Event::Empty(e) => (e, true),
                Event::End(e) => {
                    if e.local_name().as_ref() == b"ScalarVariable" {
                        let p = pending.take().ok_or_else(|| Error::Description("unbalanced ScalarVariable".into()))?;
                        variables.push(p.typed.ok_or_else(|| {
                            Error::Description(format!(
                                "variable {:?} has no type element",
                                p.attrs.get("name").map_or("", String::as_str)
                            ))
                        })?);
                    }
                    path.pop();
                    continue;
                }
                Event::Eof => break,
                _ => continue,
            };
            let local = e.local_name().as_ref().to_vec();
            let parent = path.last().map(Vec::as_slice);
            match (parent, local.as_slice()) {
                (None, b"fmiModelDescription") => root = Some(attributes(&e)?),
                (None, other) => {
                    return Err(Error::Description(format!(
                        "root element is {:?}, not fmiModelDescription",
                        String::from_utf8_lossy(other)
                    )))
                }
                (Some(b"fmiModelDescription"), b"CoSimulation") => {
                    let a = attributes(&e)?;
                    co_simulation = Some(CoSimulation {
                        model_identifier: a
                            .get("modelIdentifier")
                            .ok_or_else(|| Error::Description("CoSimulation without modelIdentifier".into()))?
                            .clone(),
                        can_handle_variable_communication_step_size: parse_bool(
                            "canHandleVariableCommunicationStepSize",
                            a.get("canHandleVariableCommunicationStepSize"),
                        )?,
                        can_get_and_set_fmu_state: parse_bool("canGetAndSetFMUstate", a.get("canGetAndSetFMUstate"))?,
                        can_serialize_fmu_state: parse_bool("canSerializeFMUstate", a.get("canSerializeFMUstate"))?,
                    });
                }
                (Some(b"fmiModelDescription"), b"DefaultExperiment") => {
                    let a = attributes(&e)?;
                    default_experiment = Some(DefaultExperiment {
                        start_time: parse_f64("startTime", a.get("startTime"))?,
                        stop_time: parse_f64("stopTime", a.get("stopTime"))?,
                        tolerance: parse_f64("tolerance", a.get("tolerance"))?,
                        step_size: parse_f64("stepSize", a.get("stepSize"))?,
                    });
                }
                (Some(b"ModelVariables"), b"ScalarVariable") => {
                    if empty {
                        return Err(Error::Description("a ScalarVariable without type element".into()));
                    }
                    pending = Some(Pending { attrs: attributes(&e)?, typed: None });
                }
                (Some(b"ScalarVariable"), ty) => {
                    if let (Some(p), Some(ty)) = (pending.as_mut(), base_type(ty)) {
                        p.typed(ty, attributes(&e)?)?;
                    }
                }
                _ => {}
            }
            if !empty {
                path.push(local);
            }
        }
        let root = root.ok_or_else(|| Error::Description("no fmiModelDescription element".into()))?;
        let req = |k: &str| {
            root.get(k).cloned().ok_or_else(|| Error::Description(format!("fmiModelDescription without {k}")))
        };
        let mut by_name = HashMap::with_capacity(variables.len());
        for (i, v) in variables.iter().enumerate() {
            if by_name.insert(v.name.clone(), i).is_some() {
                return Err(Error::Description(format!("two variables named {:?}", v.name)));
            }
        }
        Ok(ModelDescription {
            fmi_version: req("fmiVersion")?,
            model_name: req("modelName")?,
            guid: req("guid")?,
            description: root.get("description").cloned(),
            generation_tool: root.get("generationTool").cloned(),
            co_simulation,
            default_experiment,
            variables,
            by_name,
        })
    }

    /// The variable named `name`.
    pub fn variable(&self, name: &str) -> Option<&ScalarVariable> {
        self.by_name.get(name).map(|&i| &self.variables[i])
    }

    /// The variable named `name`, or an error naming the model.
    pub fn find(&self, name: &str) -> Result<&ScalarVariable, Error> {
        self.variable(name).ok_or_else(|| Error::Argument(format!("{}: no variable named {name:?}", self.model_name)))
    }

    /// The value reference of `name` if it is of type `ty` (Integer also accepts Enumeration:
    /// both go through fmi2Get/SetInteger).
    pub fn value_reference(&self, name: &str, ty: BaseType) -> Result<u32, Error> {
        let v = self.find(name)?;
        let same = v.base_type == ty || (ty == BaseType::Integer && v.base_type == BaseType::Enumeration);
        if !same {
            return Err(Error::Argument(format!("{}: {name} is a {:?}, not a {ty:?}", self.model_name, v.base_type)));
        }
        Ok(v.value_reference)
    }

    /// The model identifier of the Co-Simulation interface.
    pub fn model_identifier(&self) -> Result<&str, Error> {
        self.co_simulation
            .as_ref()
            .map(|c| c.model_identifier.as_str())
            .ok_or_else(|| Error::Description(format!("{}: no CoSimulation element", self.model_name)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const XML: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="m" guid="{abc}" description="a &amp; b">
  <CoSimulation modelIdentifier="m_id" canGetAndSetFMUstate="true" canSerializeFMUstate="false"/>
  <DefaultExperiment startTime="0" stopTime="13.87" stepSize="0.001"/>
  <ModelVariables>
    <ScalarVariable name="time" valueReference="0" causality="independent"><Real/></ScalarVariable>
    <ScalarVariable name="q[1]" valueReference="100" causality="output"><Real unit="rad"/></ScalarVariable>
    <ScalarVariable name="method" valueReference="7" causality="parameter" variability="fixed"><Enumeration declaredType="Method" start="1"/></ScalarVariable>
    <ScalarVariable name="on" valueReference="8" causality="parameter" variability="tunable" initial="exact"><Boolean start="true"/></ScalarVariable>
    <ScalarVariable name="x" valueReference="9"><Real/></ScalarVariable>
  </ModelVariables>
  <ModelStructure><Outputs><Unknown index="2"/></Outputs></ModelStructure>
</fmiModelDescription>"#;

    #[test]
    fn reads_header_capabilities_and_variables() {
        let md = ModelDescription::parse(XML).unwrap();
        assert_eq!((md.fmi_version.as_str(), md.guid.as_str()), ("2.0", "{abc}"));
        assert_eq!(md.description.as_deref(), Some("a & b"));
        let cs = md.co_simulation.as_ref().unwrap();
        assert_eq!(md.model_identifier().unwrap(), "m_id");
        assert!(cs.can_get_and_set_fmu_state && !cs.can_serialize_fmu_state);
        assert!(!cs.can_handle_variable_communication_step_size);
        let de = md.default_experiment.unwrap();
        assert_eq!((de.stop_time, de.step_size, de.tolerance), (Some(13.87), Some(1e-3), None));
        assert_eq!(md.variables.len(), 5);
        let q = md.variable("q[1]").unwrap();
        assert_eq!((q.value_reference, q.causality, q.base_type), (100, Causality::Output, BaseType::Real));
        assert_eq!(q.variability, Variability::Continuous);
        let m = md.variable("method").unwrap();
        assert_eq!((m.base_type, m.declared_type.as_deref()), (BaseType::Enumeration, Some("Method")));
        assert_eq!((m.variability, m.start.as_deref()), (Variability::Fixed, Some("1")));
        let on = md.variable("on").unwrap();
        assert_eq!((on.initial, on.variability), (Some(Initial::Exact), Variability::Tunable));
        // the standard's defaults
        let x = md.variable("x").unwrap();
        assert_eq!((x.causality, x.variability, x.initial), (Causality::Local, Variability::Continuous, None));
        assert_eq!(md.value_reference("method", BaseType::Integer).unwrap(), 7);
        assert!(md.value_reference("q[1]", BaseType::Integer).is_err());
        assert!(md.find("nope").unwrap_err().to_string().contains("nope"));
    }

    #[test]
    fn rejects_what_a_host_cannot_use() {
        let cases = [
            ("<model/>", "root element"),
            (&XML.replace("guid=\"{abc}\" ", ""), "without guid"),
            (&XML.replace("valueReference=\"9\"", "valueReference=\"-9\""), "valueReference"),
            (
                &XML.replace("<Real/></ScalarVariable>\n  </ModelVariables>", "</ScalarVariable></ModelVariables>"),
                "no type element",
            ),
            (&XML.replace("name=\"x\"", "name=\"q[1]\""), "two variables"),
            (&XML.replace("causality=\"output\"", "causality=\"outlet\""), "unknown causality"),
            (&XML.replace("stopTime=\"13.87\"", "stopTime=\"soon\""), "not a number"),
            (&XML.replace("</ModelVariables>", ""), "not well-formed"),
        ];
        for (xml, want) in cases {
            let e = ModelDescription::parse(xml).unwrap_err().to_string();
            assert!(e.contains(want), "{want}: {e}");
        }
    }
}
