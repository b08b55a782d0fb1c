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

/// The hydraulic system (issue 18): `hydroarm_hydraulic.ssp` with the circuit FMU built by
/// pythonfmu (`tools/hydraulic_circuit/`), written when `hydraulic_circuit.fmu` is in the folder.
pub const HYDRAULIC_SSP_FILE: &str = "hydroarm_hydraulic.ssp";
/// The circuit component and the FMU it loads.
pub const CIRCUIT: (&str, &str) = ("circuit", "hydraulic_circuit");
/// The hydraulic system's communication step (s): the largest at which its CE stays within 5 %
/// of a 0.1 ms run (0.43 % at 0.5 ms, 20.6 % at 1 ms: the circuit's force loop, see
/// tools/hydraulic_circuit/README.md).
pub const HYDRAULIC_STEP: f64 = 5e-4;
/// Joints driven by cylinders in the hydraulic system (the plant's cylN.* variables).
const CYLINDER_JOINTS: core::ops::RangeInclusive<usize> = 2..=6;

/// Connections of the hydraulic system: plant q, dq -> controller; controller tau[1], tau[7] ->
/// plant (joints 1 and 7 stay torque-driven); per cylinder N = 2..6 plant cylN.L, cylN.v ->
/// circuit cylN.L, cylN.v, controller cylN.F -> circuit cylN.F_demand, circuit cylN.F -> plant
/// cylN.F. The plant's tau[2..6] stay unconnected (0): the cylinders alone drive those joints.
pub fn hydraulic_connections() -> Vec<Connection> {
    let mut c = Vec::new();
    for i in 1..=N {
        c.push((PLANT.0, format!("q[{i}]"), CONTROLLER.0, format!("q[{i}]")));
        c.push((PLANT.0, format!("dq[{i}]"), CONTROLLER.0, format!("dq[{i}]")));
    }
    for i in [1, N] {
        c.push((CONTROLLER.0, format!("tau[{i}]"), PLANT.0, format!("tau[{i}]")));
    }
    for j in CYLINDER_JOINTS {
        c.push((PLANT.0, format!("cyl{j}.L"), CIRCUIT.0, format!("cyl{j}.L")));
        c.push((PLANT.0, format!("cyl{j}.v"), CIRCUIT.0, format!("cyl{j}.v")));
        c.push((CONTROLLER.0, format!("cyl{j}.F"), CIRCUIT.0, format!("cyl{j}.F_demand")));
        c.push((CIRCUIT.0, format!("cyl{j}.F"), PLANT.0, format!("cyl{j}.F")));
    }
    c
}

/// One component of a system: element name, FMU model identifier (`resources/<id>.fmu`), and
/// its modelDescription.xml.
pub struct Component<'a> {
    pub name: &'static str,
    pub id: &'static str,
    pub model_description: &'a str,
}

/// Names, descriptions and steps of one SSP system.
pub struct SystemInfo<'a> {
    /// The SystemStructureDescription's name and description.
    pub name: &'a str,
    pub description: &'a str,
    /// The ssd:System's name and description.
    pub system_name: &'a str,
    pub system_description: &'a str,
    /// The communication step (s) of OMSimulator's fixed-step master ([`oms_annotation`]).
    pub step_size: f64,
    /// The DefaultExperiment's stop time (s).
    pub stop_time: f64,
}

/// SystemStructure.ssd of `components` wired by `conns` (one writer for every system we ship;
/// every connector's kind and type from the FMUs' own modelDescriptions, start = output, end =
/// input checked there), with OMSimulator's system annotation.
pub fn system_ssd_xml(components: &[Component], conns: &[Connection], info: &SystemInfo) -> anyhow::Result<String> {
    let mds = components
        .iter()
        .map(|c| ModelDescription::parse(c.model_description).map_err(|e| anyhow!("{} modelDescription: {e}", c.name)))
        .collect::<anyhow::Result<Vec<_>>>()?;
    let index_of = |el: &str| {
        components.iter().position(|c| c.name == el).ok_or_else(|| anyhow!("connection names no component {el}"))
    };
    let mut connectors: Vec<Vec<(String, &str, &str)>> = vec![Vec::new(); components.len()];
    for (se, sc, ee, ec) in conns {
        for (el, name, want) in [(se, sc, Causality::Output), (ee, ec, Causality::Input)] {
            let k = index_of(el)?;
            let v = mds[k].variable(name).ok_or_else(|| anyhow!("{el}: no variable {name} in its modelDescription"))?;
            if v.causality != want {
                bail!("{el}.{name} has causality {:?}, the connection needs {want:?}", v.causality);
            }
            let kind = if want == Causality::Output { "output" } else { "input" };
            if !connectors[k].iter().any(|(n, _, _)| n == name) {
                connectors[k].push((name.clone(), kind, type_tag(v.base_type)));
            }
        }
    }
    let mut x = String::new();
    x.push_str("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    x.push_str(&format!(
        "<ssd:SystemStructureDescription xmlns:ssc=\"http://ssp-standard.org/SSP1/SystemStructureCommon\" \
         xmlns:ssd=\"http://ssp-standard.org/SSP1/SystemStructureDescription\" \
         xmlns:oms=\"{OMS_NAMESPACE}\" version=\"1.0\" \
         name=\"{}\" generationTool=\"hydroarm package\" description=\"{}\">\n",
        escape(info.name),
        escape(info.description)
    ));
    x.push_str(&format!(
        "  <ssd:System name=\"{}\" description=\"{}\">\n",
        escape(info.system_name),
        escape(info.system_description)
    ));
    x.push_str("    <ssd:Elements>\n");
    for ((c, md), list) in components.iter().zip(&mds).zip(&connectors) {
        x.push_str(&format!(
            "      <ssd:Component name=\"{}\" type=\"application/x-fmu-sharedlibrary\" source=\"resources/{}.fmu\" implementation=\"CoSimulation\" description=\"{}\">\n",
            c.name,
            c.id,
            escape(md.description.as_deref().unwrap_or(c.id))
        ));
        x.push_str("        <ssd:Connectors>\n");
        for (name, kind, ty) in list {
            x.push_str(&format!(
                "          <ssd:Connector name=\"{}\" kind=\"{kind}\"><ssc:{ty}/></ssd:Connector>\n",
                escape(name)
            ));
        }
        x.push_str("        </ssd:Connectors>\n      </ssd:Component>\n");
    }
    x.push_str("    </ssd:Elements>\n    <ssd:Connections>\n");
    for (se, sc, ee, ec) in conns {
        x.push_str(&format!(
            "      <ssd:Connection startElement=\"{se}\" startConnector=\"{}\" endElement=\"{ee}\" endConnector=\"{}\"/>\n",
            escape(sc),
            escape(ec)
        ));
    }
    x.push_str("    </ssd:Connections>\n");
    x.push_str(&oms_annotation(info.step_size));
    x.push_str("  </ssd:System>\n");
    x.push_str(&format!("  <ssd:DefaultExperiment startTime=\"0\" stopTime=\"{}\"/>\n", info.stop_time));
    x.push_str("</ssd:SystemStructureDescription>\n");
    Ok(x)
}

/// An .ssp archive: `ssd` (deflated) and the FMUs (stored), fixed timestamps, the given order.
pub fn archive_bytes(ssd: &str, fmus: &[(&str, &[u8])]) -> anyhow::Result<Vec<u8>> {
    let mut buf = std::io::Cursor::new(Vec::new());
    {
        let mut z = zip::ZipWriter::new(&mut buf);
        let base = zip::write::SimpleFileOptions::default()
            .last_modified_time(zip::DateTime::default())
            .unix_permissions(0o644);
        z.start_file("SystemStructure.ssd", base.compression_method(zip::CompressionMethod::Deflated))?;
        z.write_all(ssd.as_bytes())?;
        for (id, bytes) in fmus {
            z.start_file(format!("resources/{id}.fmu"), base.compression_method(zip::CompressionMethod::Stored))?;
            z.write_all(bytes)?;
        }
        z.finish()?;
    }
    Ok(buf.into_inner())
}

/// Write `<dist>/hydroarm_hydraulic.ssp` from the plant, controller and circuit FMUs in `dist`.
pub fn write_hydraulic_ssp(dist: &Path, stop_time: f64) -> anyhow::Result<PathBuf> {
    let parts = [PLANT, CONTROLLER, CIRCUIT]
        .iter()
        .map(|&(name, id)| {
            let p = dist.join(format!("{id}.fmu"));
            let bytes = std::fs::read(&p).with_context(|| format!("reading {}", p.display()))?;
            let md = model_description_of(&bytes)?;
            Ok((name, id, bytes, md))
        })
        .collect::<anyhow::Result<Vec<_>>>()?;
    let components: Vec<Component> =
        parts.iter().map(|(name, id, _, md)| Component { name, id, model_description: md }).collect();
    let info = SystemInfo {
        name: "hydroarm_hydraulic",
        description: "the plant, its controller and a hydraulic circuit (pythonfmu) driving joints 2..6",
        system_name: "hydroarm_hydraulic",
        system_description:
            "joints 2..6 on valve-controlled cylinders: plant cylN.L, cylN.v to circuit; controller cylN.F to circuit \
             cylN.F_demand; circuit cylN.F to plant cylN.F; joints 1 and 7 torque-driven (controller tau[1], tau[7] to \
             plant); plant q, dq to controller",
        step_size: HYDRAULIC_STEP,
        stop_time,
    };
    let ssd = system_ssd_xml(&components, &hydraulic_connections(), &info)?;
    let fmus: Vec<(&str, &[u8])> = parts.iter().map(|(_, id, b, _)| (*id, b.as_slice())).collect();
    let path = dist.join(HYDRAULIC_SSP_FILE);
    crate::package::write_atomically(&path, &archive_bytes(&ssd, &fmus)?)?;
    Ok(path)
}

/// `hydroarm ssp [--dir dist]`: (re)write the SSP systems whose FMUs are in the folder, without
/// repackaging them (the circuit FMU is built by pythonfmu after `hydroarm package`).
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Folder with the .fmu files; the .ssp files are written there.
    #[arg(long, default_value = "dist")]
    pub dir: PathBuf,
}

pub fn run(args: Args) -> anyhow::Result<()> {
    let stop = hydroarm_model::trajectory::Trajectory::paper().duration();
    let has = |id: &str| args.dir.join(format!("{id}.fmu")).exists();
    if !(has(PLANT.1) && has(CONTROLLER.1)) {
        bail!("{}: {}.fmu and {}.fmu needed (hydroarm package)", args.dir.display(), PLANT.1, CONTROLLER.1);
    }
    println!("{}", write_ssp(&args.dir, stop)?.display());
    if has(CIRCUIT.1) {
        println!("{}", write_hydraulic_ssp(&args.dir, stop)?.display());
    } else {
        println!("no {}.fmu in {}: {HYDRAULIC_SSP_FILE} not written", CIRCUIT.1, args.dir.display());
    }
    Ok(())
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
    let ctrl = ModelDescription::parse(controller_md).map_err(|e| anyhow!("controller modelDescription: {e}"))?;
    let step_size = ctrl
        .default_experiment
        .and_then(|d| d.step_size)
        .context("the controller's modelDescription has no DefaultExperiment stepSize (its sampling period)")?;
    let components = [
        Component { name: PLANT.0, id: PLANT.1, model_description: plant_md },
        Component { name: CONTROLLER.0, id: CONTROLLER.1, model_description: controller_md },
    ];
    let info = SystemInfo {
        name: "hydroarm",
        description: "7-DOF hydraulic manipulator plant and its adaptive fuzzy sliding mode controller, coupled at a fixed communication step (1 ms default)",
        system_name: "hydroarm_closed_loop",
        system_description: "plant q, dq to controller q, dq; controller tau to plant tau (joint torques, N.m). \
             The controller's cylN.F outputs are not connected: the plant adds cylN.F dL/dq to tau, so connecting both would apply the torque twice",
        step_size,
        stop_time,
    };
    system_ssd_xml(&components, &connections(), &info)
}

/// The .ssp archive as bytes: SystemStructure.ssd (deflated) and the two FMUs (stored:
/// already compressed), fixed timestamps and order.
pub fn ssp_bytes(plant_fmu: &[u8], controller_fmu: &[u8], stop_time: f64) -> anyhow::Result<Vec<u8>> {
    let ssd = ssd_xml(&model_description_of(plant_fmu)?, &model_description_of(controller_fmu)?, stop_time)?;
    archive_bytes(&ssd, &[(CONTROLLER.1, controller_fmu), (PLANT.1, plant_fmu)])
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

    fn test_info() -> SystemInfo<'static> {
        let (name, description, system_name, system_description) = ("s", "d", "s", "d");
        SystemInfo { name, description, system_name, system_description, step_size: 5e-4, stop_time: 13.87 }
    }

    #[test]
    fn hydraulic_ssd_wires_three_components_and_checks_causality() {
        let mut p = vars(&[("tau", "input"), ("q", "output"), ("dq", "output")]);
        let mut h = String::new();
        for (k, j) in CYLINDER_JOINTS.enumerate() {
            let var = |name: &str, caus: &str, vr: usize| {
                format!("<ScalarVariable name=\"cyl{j}.{name}\" valueReference=\"{vr}\" causality=\"{caus}\"><Real/></ScalarVariable>")
            };
            p += &(var("L", "output", 100 + k) + &var("v", "output", 110 + k) + &var("F", "input", 120 + k));
            h += &(var("L", "input", 10 * k) + &var("v", "input", 10 * k + 1));
            h += &(var("F_demand", "input", 10 * k + 2) + &var("F", "output", 10 * k + 3));
        }
        let mut c = vars(&[("q", "input"), ("dq", "input"), ("tau", "output")]);
        for (k, j) in CYLINDER_JOINTS.enumerate() {
            c += &format!(
                "<ScalarVariable name=\"cyl{j}.F\" valueReference=\"{}\" causality=\"output\"><Real/></ScalarVariable>",
                200 + k
            );
        }
        let (plant, ctrl, circ) = (md("p", &p), md("c", &c), md("h", &h));
        let comps = |circ: &str| {
            [(PLANT, plant.clone()), (CONTROLLER, ctrl.clone()), (CIRCUIT, circ.to_string())]
                .map(|((name, id), model_description)| (name, id, model_description))
        };
        let parts = comps(&circ);
        let components: Vec<Component> =
            parts.iter().map(|(name, id, md)| Component { name, id, model_description: md }).collect();
        let x = system_ssd_xml(&components, &hydraulic_connections(), &test_info()).unwrap();
        // 14 q/dq + 2 tau + 4 per cylinder
        assert_eq!(x.matches("<ssd:Connection ").count(), 2 * N + 2 + 4 * 5);
        assert!(x.contains(
            "startElement=\"circuit\" startConnector=\"cyl6.F\" endElement=\"plant\" endConnector=\"cyl6.F\""
        ));
        assert!(!x.contains("endConnector=\"tau[3]\""), "tau[2..6] must stay unconnected");
        // every system carries OMSimulator's annotation, here with the hydraulic step
        assert!(x.contains("<oms:FixedStepMaster description=\"oms-ma\" stepSize=\"0.0005\""), "{x}");
        // circuit force declared an input: the connection circuit.cylN.F -> plant.cylN.F is wrong
        let bad = circ.replace(
            "cyl4.F\" valueReference=\"23\" causality=\"output\"",
            "cyl4.F\" valueReference=\"23\" causality=\"input\"",
        );
        assert_ne!(bad, circ);
        let parts = comps(&bad);
        let components: Vec<Component> =
            parts.iter().map(|(name, id, md)| Component { name, id, model_description: md }).collect();
        assert!(system_ssd_xml(&components, &hydraulic_connections(), &test_info()).is_err());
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
