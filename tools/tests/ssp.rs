//! dist/hydroarm_system.ssp (written by `hydroarm package`) parsed back: SSP 1.0 namespaces
//! and version, both components present as resources, every connection names an existing
//! variable of the right causality in the FMU's own modelDescription.xml, no cylinder force
//! connected; and the archive's bytes are reproducible.
mod common;
use fmi_schema::fmi2::{Causality, Fmi2ModelDescription};
use quick_xml::events::Event;
use quick_xml::name::{Namespace, ResolveResult};
use quick_xml::NsReader;
use std::collections::BTreeMap;
use std::io::Read;
use std::str::FromStr;

const SSD: &[u8] = b"http://ssp-standard.org/SSP1/SystemStructureDescription";
const SSC: &[u8] = b"http://ssp-standard.org/SSP1/SystemStructureCommon";

fn entry(z: &mut zip::ZipArchive<std::fs::File>, name: &str) -> Vec<u8> {
    let mut v = Vec::new();
    z.by_name(name).unwrap_or_else(|_| panic!("{name} in the .ssp")).read_to_end(&mut v).unwrap();
    v
}

fn model_description(fmu: &[u8]) -> Fmi2ModelDescription {
    let mut z = zip::ZipArchive::new(std::io::Cursor::new(fmu)).expect("resource .fmu is a zip");
    let mut xml = String::new();
    z.by_name("modelDescription.xml").unwrap().read_to_string(&mut xml).unwrap();
    Fmi2ModelDescription::from_str(&xml).expect("fmi-schema parses it")
}

/// connector name -> (kind, type element)
type Connectors = BTreeMap<String, (String, String)>;

#[derive(Debug, Default)]
struct Ssd {
    root_version: Option<String>,
    /// component name -> (source, connectors name -> (kind, type element))
    components: BTreeMap<String, (String, Connectors)>,
    connections: Vec<[String; 4]>,
}

fn attr(e: &quick_xml::events::BytesStart, key: &str) -> Option<String> {
    e.try_get_attribute(key).ok().flatten().map(|a| a.unescape_value().unwrap().into_owned())
}

fn parse(xml: &str) -> Ssd {
    let mut r = NsReader::from_str(xml);
    let mut ssd = Ssd::default();
    let mut component: Option<String> = None;
    let mut connector: Option<(String, String)> = None;
    // inside ssd:Annotations: tool-specific content (SSP 1.0 sec. 2.3), any namespace
    let mut in_annotations = false;
    loop {
        let (ns, ev) = r.read_resolved_event().expect("well-formed XML");
        let (start, e) = match ev {
            Event::Start(_) | Event::Empty(_) if in_annotations => continue,
            Event::Start(e) => (true, e),
            Event::Empty(e) => (false, e),
            Event::End(e) => {
                match e.local_name().as_ref() {
                    b"Annotations" if ns == ResolveResult::Bound(Namespace(SSD)) => in_annotations = false,
                    b"Component" => component = None,
                    b"Connector" => connector = None,
                    _ => {}
                }
                continue;
            }
            Event::Eof => break,
            _ => continue,
        };
        let ns = match ns {
            ResolveResult::Bound(Namespace(n)) => n.to_vec(),
            other => panic!("element {:?} outside the SSP namespaces: {other:?}", e.name()),
        };
        let local = String::from_utf8(e.local_name().as_ref().to_vec()).unwrap();
        if ns == SSC {
            // connector type
            let (c, kind) = connector.clone().expect("ssc type element inside a Connector");
            let comp = component.clone().unwrap();
            ssd.components.get_mut(&comp).unwrap().1.insert(c, (kind, local));
            continue;
        }
        assert_eq!(ns, SSD, "unexpected namespace of {local}");
        match local.as_str() {
            "SystemStructureDescription" => ssd.root_version = attr(&e, "version"),
            "Component" => {
                let name = attr(&e, "name").expect("Component name");
                let source = attr(&e, "source").expect("Component source");
                ssd.components.insert(name.clone(), (source, BTreeMap::new()));
                if start {
                    component = Some(name);
                }
            }
            "Connector" => {
                let c = (attr(&e, "name").expect("name"), attr(&e, "kind").expect("kind"));
                assert!(start, "Connector {} has no type element", c.0);
                connector = Some(c);
            }
            "Annotations" => in_annotations = start,
            "Connection" => ssd
                .connections
                .push(["startElement", "startConnector", "endElement", "endConnector"].map(|k| attr(&e, k).expect(k))),
            _ => {}
        }
    }
    ssd
}

#[test]
fn ssp_connections_name_existing_variables_with_the_right_causality() {
    let dist = common::dist();
    let mut z = zip::ZipArchive::new(std::fs::File::open(dist.join("hydroarm_system.ssp")).unwrap()).expect("zip");
    let xml = String::from_utf8(entry(&mut z, "SystemStructure.ssd")).expect("UTF-8");
    let ssd = parse(&xml);
    assert_eq!(ssd.root_version.as_deref(), Some("1.0"));
    assert_eq!(ssd.components.keys().collect::<Vec<_>>(), ["controller", "plant"]);
    let mut mds = BTreeMap::new();
    for (name, (source, connectors)) in &ssd.components {
        let md = model_description(&entry(&mut z, source));
        assert_eq!(md.co_simulation.as_ref().unwrap().model_identifier, format!("hydroarm_{name}"), "{source}");
        for (c, (kind, ty)) in connectors {
            let v = md
                .model_variables
                .variables
                .iter()
                .find(|v| &v.name == c)
                .unwrap_or_else(|| panic!("{name}.{c} missing"));
            let want = if kind == "output" { Causality::Output } else { Causality::Input };
            assert_eq!(v.causality, want, "{name}.{c}: connector kind {kind}");
            assert_eq!(ty, "Real", "{name}.{c}");
        }
        mds.insert(name.clone(), md);
    }
    assert_eq!(ssd.connections.len(), 21);
    for [se, sc, ee, ec] in &ssd.connections {
        let cau = |el: &str, c: &str| {
            mds[el].model_variables.variables.iter().find(|v| v.name == c).map(|v| v.causality.clone())
        };
        assert_eq!(cau(se, sc), Some(Causality::Output), "start {se}.{sc}");
        assert_eq!(cau(ee, ec), Some(Causality::Input), "end {ee}.{ec}");
        assert!(ssd.components[se].1.contains_key(sc) && ssd.components[ee].1.contains_key(ec), "connector declared");
        assert!(!ec.starts_with("cyl"), "cylinder force connected: torque would be applied twice");
    }
    for i in 1..=7 {
        for (se, sc, ee, ec) in [
            ("plant", format!("q[{i}]"), "controller", format!("q[{i}]")),
            ("plant", format!("dq[{i}]"), "controller", format!("dq[{i}]")),
            ("controller", format!("tau[{i}]"), "plant", format!("tau[{i}]")),
        ] {
            assert!(ssd.connections.contains(&[se.into(), sc, ee.into(), ec]), "connection {se} -> {ee} for joint {i}");
        }
    }
}

#[test]
fn ssp_bytes_are_reproducible() {
    common::dist(); // makes sure the cdylibs were built at least once
    let a = common::tmp("ssp_a");
    let b = common::tmp("ssp_b");
    for d in [&a, &b] {
        let st = common::bin()
            .args(["package", "--no-build", "--only", "hydroarm_plant", "--only", "hydroarm_controller", "--out"])
            .arg(d)
            .status()
            .unwrap();
        assert!(st.success());
    }
    let ra = std::fs::read(a.join("hydroarm_system.ssp")).unwrap();
    let rb = std::fs::read(b.join("hydroarm_system.ssp")).unwrap();
    assert!(ra.len() > 1000);
    assert!(ra == rb, "two packagings of the same libraries give different .ssp bytes");
    let _ = std::fs::remove_dir_all(&a);
    let _ = std::fs::remove_dir_all(&b);
}
