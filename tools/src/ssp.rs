//! SSP 1.0 description of the coupled system: `hydroarm_system.ssp` = zip of
//! `SystemStructure.ssd` + `resources/hydroarm_plant.fmu` + `resources/hydroarm_controller.fmu`,
//! so SSP-aware tools load the pair already wired.
//!
//! Coupling (the one `hydroarm simulate` uses): plant `q[i]`, `dq[i]` -> controller `q[i]`,
//! `dq[i]`; controller `tau[i]` -> plant `tau[i]`, i = 1..7. The controller's `cylN.F` outputs
//! are NOT connected to the plant's `cylN.F` inputs: the plant adds `F dL/dq` to `tau`, and
//! `cylN.F` is `tau[N]` divided by the moment arm, so wiring both would apply the torque twice.
//! Connect `cylN.F` instead of `tau[N]` only when a hydraulic circuit model sits between them
//! (and then set the controller's `tau[N]` connection aside).
//!
//! Every connector's kind and type are taken from the FMUs' own modelDescription.xml, and a
//! connection is only written if its start is an output and its end an input there. The
//! archive's bytes depend only on the two .fmu files (fixed timestamps, fixed order).
//!
//! OpenModelica's OMSimulator (2.1.3) reads a system's kind (weakly coupled co-simulation, its
//! step) only from its vendor annotation, SSP 1.0 sec. 2.3's tool-specific `ssc:Annotation`
//! of `type="org.openmodelica"`, and refuses a system without it. So the system carries the
//! form OMSimulator itself writes for a fixed-step master ([`oms_annotation`]); the standard
//! part stays valid against the SSP 1.0 schema (tests/ssp-schema, checked with xmllint by
//! tests/python/test_ssp_schema.py).

use anyhow::{anyhow, bail, Context as _};
use hydroarm_fmi_host::{BaseType, Causality, ModelDescription};
use hydroarm_model::N;
use std::io::{Read, Write};
use std::path::{Path, PathBuf};

/// Archive name written by `hydroarm package`.
pub const SSP_FILE: &str = "hydroarm_system.ssp";
/// Component names in the SSD and the FMUs they load.
pub const PLANT: (&str, &str) = ("plant", "hydroarm_plant");
pub const CONTROLLER: (&str, &str) = ("controller", "hydroarm_controller");

/// One connection: (start element, start connector, end element, end connector).
pub type Connection = (&'static str, String, &'static str, String);

/// The coupled variables (see the module docs).
pub fn connections() -> Vec<Connection> {
    let mut c = Vec::new();
    for i in 1..=N {
        c.push((PLANT.0, format!("q[{i}]"), CONTROLLER.0, format!("q[{i}]")));
        c.push((PLANT.0, format!("dq[{i}]"), CONTROLLER.0, format!("dq[{i}]")));
        c.push((CONTROLLER.0, format!("tau[{i}]"), PLANT.0, format!("tau[{i}]")));
    }
    c
}

/// modelDescription.xml of an .fmu (zip) given as bytes.
pub fn model_description_of(fmu: &[u8]) -> anyhow::Result<String> {
    let mut z = zip::ZipArchive::new(std::io::Cursor::new(fmu)).context("an .fmu is a zip archive")?;
    let mut xml = String::new();
    z.by_name("modelDescription.xml").context("modelDescription.xml at the archive root")?.read_to_string(&mut xml)?;
    Ok(xml)
}

/// The SSP connector type element (`ssc:Real`, ...) of an FMI base type.
fn type_tag(t: BaseType) -> &'static str {
    match t {
        BaseType::Real => "Real",
        BaseType::Integer => "Integer",
        BaseType::Boolean => "Boolean",
        BaseType::String => "String",
        BaseType::Enumeration => "Enumeration",
    }
}

fn escape(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}

/// The namespace OMSimulator binds to the prefix `oms` in the SSDs it writes.
const OMS_NAMESPACE: &str = "https://raw.githubusercontent.com/OpenModelica/OMSimulator/master/schema/oms.xsd";

/// OMSimulator's annotation of a system (the last child of `ssd:System`): a weakly coupled
/// system with its fixed-step master `oms-ma` at the communication step `step_size` (s). The
/// tolerances are OMSimulator's defaults; a fixed-step master does not use them.
fn oms_annotation(step_size: f64) -> String {
    format!(
        "    <ssd:Annotations>\n\
         \x20     <ssc:Annotation type=\"org.openmodelica\">\n\
         \x20       <oms:Annotations>\n\
         \x20         <oms:SimulationInformation>\n\
         \x20           <oms:FixedStepMaster description=\"oms-ma\" stepSize=\"{step_size}\" absoluteTolerance=\"0.0001\" relativeTolerance=\"0.0001\"/>\n\
         \x20         </oms:SimulationInformation>\n\
         \x20       </oms:Annotations>\n\
         \x20     </ssc:Annotation>\n\
         \x20   </ssd:Annotations>\n"
    )
}

/// SystemStructure.ssd for the plant and controller modelDescriptions; `stop_time` (s) goes
/// into the DefaultExperiment, the controller's DefaultExperiment stepSize (its sampling
/// period) is the communication step.
pub fn ssd_xml(plant_md: &str, controller_md: &str, stop_time: f64) -> anyhow::Result<String> {
    let plant = ModelDescription::parse(plant_md).map_err(|e| anyhow!("plant modelDescription: {e}"))?;
    let ctrl = ModelDescription::parse(controller_md).map_err(|e| anyhow!("controller modelDescription: {e}"))?;
    let step_size = ctrl
        .default_experiment
        .and_then(|d| d.step_size)
        .context("the controller's modelDescription has no DefaultExperiment stepSize (its sampling period)")?;
    let md_of = |el: &str| if el == PLANT.0 { &plant } else { &ctrl };
    let conns = connections();
    // Connectors per component, in first-use order: (name, kind, type).
    let mut connectors: [Vec<(String, &str, &str)>; 2] = [Vec::new(), Vec::new()];
    for (se, sc, ee, ec) in &conns {
        for (el, name, want) in [(se, sc, Causality::Output), (ee, ec, Causality::Input)] {
            let md = md_of(el);
            let v = md.variable(name).ok_or_else(|| anyhow!("{el}: no variable {name} in its modelDescription"))?;
            if v.causality != want {
                bail!("{el}.{name} has causality {:?}, the connection needs {want:?}", v.causality);
            }
            let kind = if want == Causality::Output { "output" } else { "input" };
            let list = &mut connectors[usize::from(*el == CONTROLLER.0)];
            if !list.iter().any(|(n, _, _)| n == name) {
                list.push((name.clone(), kind, type_tag(v.base_type)));
            }
        }
    }
    let mut x = String::new();
    x.push_str("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    x.push_str(&format!(
        "<ssd:SystemStructureDescription xmlns:ssc=\"http://ssp-standard.org/SSP1/SystemStructureCommon\" \
         xmlns:ssd=\"http://ssp-standard.org/SSP1/SystemStructureDescription\" \
         xmlns:oms=\"{OMS_NAMESPACE}\" version=\"1.0\" \
         name=\"hydroarm\" generationTool=\"hydroarm package\" \
         description=\"7-DOF hydraulic manipulator plant and its adaptive fuzzy sliding mode controller, coupled at a fixed communication step (1 ms default)\">\n"
    ));
    x.push_str(
        "  <ssd:System name=\"hydroarm_closed_loop\" description=\"plant q, dq to controller q, dq; controller tau to plant tau (joint torques, N.m). \
         The controller's cylN.F outputs are not connected: the plant adds cylN.F dL/dq to tau, so connecting both would apply the torque twice\">\n",
    );
    x.push_str("    <ssd:Elements>\n");
    for (k, (el, id)) in [PLANT, CONTROLLER].iter().enumerate() {
        let md = md_of(el);
        x.push_str(&format!(
            "      <ssd:Component name=\"{el}\" type=\"application/x-fmu-sharedlibrary\" source=\"resources/{id}.fmu\" implementation=\"CoSimulation\" description=\"{}\">\n",
            escape(md.description.as_deref().unwrap_or(id))
        ));
        x.push_str("        <ssd:Connectors>\n");
        for (name, kind, ty) in &connectors[k] {
            x.push_str(&format!(
                "          <ssd:Connector name=\"{}\" kind=\"{kind}\"><ssc:{ty}/></ssd:Connector>\n",
                escape(name)
            ));
        }
        x.push_str("        </ssd:Connectors>\n");
        x.push_str("      </ssd:Component>\n");
    }
    x.push_str("    </ssd:Elements>\n");
    x.push_str("    <ssd:Connections>\n");
    for (se, sc, ee, ec) in &conns {
        x.push_str(&format!(
            "      <ssd:Connection startElement=\"{se}\" startConnector=\"{}\" endElement=\"{ee}\" endConnector=\"{}\"/>\n",
            escape(sc),
            escape(ec)
        ));
    }
    x.push_str("    </ssd:Connections>\n");
    x.push_str(&oms_annotation(step_size));
    x.push_str("  </ssd:System>\n");
    x.push_str(&format!("  <ssd:DefaultExperiment startTime=\"0\" stopTime=\"{stop_time}\"/>\n"));
    x.push_str("</ssd:SystemStructureDescription>\n");
    Ok(x)
}

/// The .ssp archive as bytes: SystemStructure.ssd (deflated) and the two FMUs (stored:
/// already compressed), fixed timestamps and order.
pub fn ssp_bytes(plant_fmu: &[u8], controller_fmu: &[u8], stop_time: f64) -> anyhow::Result<Vec<u8>> {
    let ssd = ssd_xml(&model_description_of(plant_fmu)?, &model_description_of(controller_fmu)?, stop_time)?;
    let mut buf = std::io::Cursor::new(Vec::new());
    {
        let mut z = zip::ZipWriter::new(&mut buf);
        let base = zip::write::SimpleFileOptions::default()
            .last_modified_time(zip::DateTime::default())
            .unix_permissions(0o644);
        let deflate = base.compression_method(zip::CompressionMethod::Deflated).compression_level(Some(6));
        let stored = base.compression_method(zip::CompressionMethod::Stored);
        z.start_file("SystemStructure.ssd", deflate)?;
        z.write_all(ssd.as_bytes())?;
        z.start_file(format!("resources/{}.fmu", CONTROLLER.1), stored)?;
        z.write_all(controller_fmu)?;
        z.start_file(format!("resources/{}.fmu", PLANT.1), stored)?;
        z.write_all(plant_fmu)?;
        z.finish()?;
    }
    Ok(buf.into_inner())
}

/// Write `<dist>/hydroarm_system.ssp` from `<dist>/hydroarm_plant.fmu` and
/// `<dist>/hydroarm_controller.fmu`; returns its path.
pub fn write_ssp(dist: &Path, stop_time: f64) -> anyhow::Result<PathBuf> {
    let read = |id: &str| {
        let p = dist.join(format!("{id}.fmu"));
        std::fs::read(&p).with_context(|| format!("reading {}", p.display()))
    };
    let bytes = ssp_bytes(&read(PLANT.1)?, &read(CONTROLLER.1)?, stop_time)?;
    let path = dist.join(SSP_FILE);
    crate::package::write_atomically(&path, &bytes)?;
    Ok(path)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn md(name: &str, vars: &str) -> String {
        format!(
            "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<fmiModelDescription fmiVersion=\"2.0\" modelName=\"{name}\" guid=\"{{0}}\">\
             <CoSimulation modelIdentifier=\"{name}\"/><DefaultExperiment stepSize=\"0.002\"/>\
             <ModelVariables>{vars}</ModelVariables><ModelStructure/></fmiModelDescription>"
        )
    }

    fn vars(pairs: &[(&str, &str)]) -> String {
        let mut s = String::new();
        for (k, (name, caus)) in pairs.iter().enumerate() {
            for i in 1..=N {
                s.push_str(&format!(
                    "<ScalarVariable name=\"{name}[{i}]\" valueReference=\"{}\" causality=\"{caus}\"><Real/></ScalarVariable>",
                    10 * k + i
                ));
            }
        }
        s
    }

    #[test]
    fn ssd_lists_every_connection_and_rejects_wrong_causality() {
        let plant = md("p", &vars(&[("tau", "input"), ("q", "output"), ("dq", "output")]));
        let ctrl = md("c", &vars(&[("q", "input"), ("dq", "input"), ("tau", "output")]));
        let x = ssd_xml(&plant, &ctrl, 13.87).unwrap();
        assert_eq!(x.matches("<ssd:Connection ").count(), 3 * N);
        assert_eq!(x.matches("<ssd:Connector ").count(), 6 * N);
        assert!(x.contains("version=\"1.0\"") && x.contains("stopTime=\"13.87\""));
        assert!(!x.contains("Connector=\"cyl") && !x.contains("name=\"cyl"), "cylinder forces must not be connected");
        // OMSimulator's system annotation, last in ssd:System, with the controller's step
        let sim =
            "<oms:SimulationInformation>\n            <oms:FixedStepMaster description=\"oms-ma\" stepSize=\"0.002\"";
        assert!(x.contains(sim), "{x}");
        assert!(
            x.contains("<ssc:Annotation type=\"org.openmodelica\">")
                && x.contains(&format!("xmlns:oms=\"{OMS_NAMESPACE}\""))
        );
        assert!(x.find("</ssd:Connections>") < x.find("<ssd:Annotations>"));
        assert!(x.find("</ssd:Annotations>") < x.find("</ssd:System>"));
        // controller tau declared as an input: the connection controller.tau -> plant.tau is wrong
        let bad = md("c", &vars(&[("q", "input"), ("dq", "input"), ("tau", "input")]));
        assert!(ssd_xml(&plant, &bad, 13.87).is_err());
        let missing = md("c", &vars(&[("q", "input"), ("tau", "output")]));
        assert!(ssd_xml(&plant, &missing, 13.87).is_err());
    }
}
