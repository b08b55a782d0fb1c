//! The generated modelDescription.xml: well-formed, consistent with the variable table the C ABI
//! serves, deterministic, its GUID the one fmi2Instantiate accepts.
use hydroarm_fmi_export::description::{check_table, documentation_html, guid, model_description_xml, variables};
use hydroarm_fmi_export::{Causality, FmuModel};
use hydroarm_oscillator::Oscillator;
use quick_xml::events::Event;
use std::collections::HashMap;

/// (element name, attributes) of every start/empty element, in document order.
fn elements(xml: &str) -> Vec<(String, HashMap<String, String>)> {
    let mut r = quick_xml::Reader::from_str(xml);
    let mut out = Vec::new();
    let mut depth = 0i32;
    loop {
        match r.read_event().expect("well-formed XML") {
            Event::Start(e) | Event::Empty(e) => {
                let name = String::from_utf8(e.name().as_ref().to_vec()).unwrap();
                let attrs = e
                    .attributes()
                    .map(|a| {
                        let a = a.unwrap();
                        (String::from_utf8(a.key.as_ref().to_vec()).unwrap(), a.unescape_value().unwrap().into_owned())
                    })
                    .collect();
                out.push((name, attrs));
                depth += 1;
            }
            Event::End(_) => depth -= 1,
            Event::Eof => break,
            _ => {}
        }
        assert!(depth >= 0, "unbalanced elements");
    }
    out
}

#[test]
fn table_is_valid() {
    assert_eq!(check_table(&Oscillator::info(), &variables::<Oscillator>().unwrap()), Vec::<String>::new());
}

#[test]
fn xml_is_consistent_with_the_table() {
    let xml = model_description_xml::<Oscillator>().unwrap();
    assert_eq!(xml, model_description_xml::<Oscillator>().unwrap(), "deterministic");
    let els = elements(&xml);
    let root = &els[0];
    assert_eq!(root.0, "fmiModelDescription");
    assert_eq!(root.1["fmiVersion"], "2.0");
    assert_eq!(root.1["guid"], guid::<Oscillator>().unwrap());
    let g = &root.1["guid"];
    assert!(g.len() == 38 && g.starts_with('{') && g.ends_with('}') && g.matches('-').count() == 4);

    let vars = variables::<Oscillator>().unwrap();
    let svs: Vec<_> = els.iter().enumerate().filter(|(_, e)| e.0 == "ScalarVariable").collect();
    assert_eq!(svs.len(), vars.len());
    for ((k, sv), v) in svs.iter().zip(&vars) {
        assert_eq!(sv.1["name"], v.name);
        assert_eq!(sv.1["valueReference"], v.vr.to_string());
        assert_eq!(sv.1["causality"], v.causality.as_str());
        assert_eq!(sv.1["variability"], v.variability.as_str(), "explicit variability on every variable");
        assert_eq!(sv.1.get("initial").map(String::as_str), v.initial.map(|i| i.as_str()));
        let ty = &els[k + 1];
        assert!(["Real", "Integer", "Boolean", "String", "Enumeration"].contains(&ty.0.as_str()));
        if v.causality == Causality::Independent {
            assert!(!ty.1.contains_key("start"));
        }
    }
    // ModelStructure: every output listed, a depends on F (index 7), x on nothing.
    let idx = |name: &str| vars.iter().position(|v| v.name == name).unwrap() + 1;
    let pos_out = els.iter().position(|e| e.0 == "Outputs").unwrap();
    let pos_init = els.iter().position(|e| e.0 == "InitialUnknowns").unwrap();
    let outs: Vec<_> = els[pos_out + 1..pos_init].iter().filter(|e| e.0 == "Unknown").collect();
    let n_outputs = vars.iter().filter(|v| v.causality == Causality::Output).count();
    assert_eq!(outs.len(), n_outputs);
    let dep = |list: &[&(String, HashMap<String, String>)], name: &str| {
        list.iter().find(|e| e.1["index"] == idx(name).to_string()).map(|e| e.1.get("dependencies").cloned()).unwrap()
    };
    assert_eq!(dep(&outs, "a"), Some(idx("F").to_string()));
    assert_eq!(dep(&outs, "x"), Some(String::new()));
    let inits: Vec<_> = els[pos_init + 1..].iter().filter(|e| e.0 == "Unknown").collect();
    assert_eq!(dep(&inits, "x"), Some(idx("x0").to_string()));
    let indices: Vec<usize> = inits.iter().map(|e| e.1["index"].parse().unwrap()).collect();
    assert!(indices.windows(2).all(|w| w[0] < w[1]), "InitialUnknowns sorted");

    // Units declared for every unit used; enumeration type declared.
    let units: Vec<&str> = els.iter().filter(|e| e.0 == "Unit").map(|e| e.1["name"].as_str()).collect();
    for e in els.iter().filter(|e| e.0 == "Real") {
        if let Some(u) = e.1.get("unit") {
            assert!(units.contains(&u.as_str()), "{u}");
        }
    }
    assert!(els.iter().any(|e| e.0 == "SimpleType" && e.1["name"] == "Integrator"));
    let cats: Vec<&str> = els.iter().filter(|e| e.0 == "Category").map(|e| e.1["name"].as_str()).collect();
    for c in ["logEvents", "logStatusWarning", "logStatusError", "logStatusFatal", "logAll"] {
        assert!(cats.contains(&c));
    }
    let cs = els.iter().find(|e| e.0 == "CoSimulation").unwrap();
    assert_eq!(cs.1["modelIdentifier"], "hydroarm_oscillator");
    assert_eq!(cs.1["canGetAndSetFMUstate"], "true");
    assert_eq!(cs.1["canSerializeFMUstate"], "true");
    assert_eq!(cs.1["canHandleVariableCommunicationStepSize"], "true");
}

#[test]
fn guid_changes_with_the_content() {
    use hydroarm_fmi_export::description::guid_of;
    let info = Oscillator::info();
    let mut vars = variables::<Oscillator>().unwrap();
    let g0 = guid_of(&info, &vars).unwrap();
    vars[1].description.push('!');
    assert_ne!(guid_of(&info, &vars).unwrap(), g0);
}

/// A model whose declarations break the rules: every problem is reported (and
/// fmi2Instantiate would refuse it with them).
#[derive(Clone, Default)]
struct Bad {
    p: f64,
    y: f64,
    u: f64,
    e: i32,
}

impl FmuModel for Bad {
    fn info() -> hydroarm_fmi_export::ModelInfo {
        Oscillator::info()
    }
    fn declare(v: &mut hydroarm_fmi_export::Declarations<Self>) {
        use hydroarm_fmi_export::field;
        v.time();
        v.real("p", "", field!(p)).parameter().unit("furlong");
        v.real("dup", "", field!(y)).output().vr(1);
        v.real("y", "", field!(y)).output().depends_on(&["p"]);
        v.real("u", "", field!(u)).input().start(f64::NAN);
        v.enumeration("e", "", "NoSuchType", field!(e)).parameter().start(1);
    }
    fn new() -> Self {
        Bad::default()
    }
    fn do_step(
        &mut self,
        _: &hydroarm_fmi_export::Context,
        _: f64,
        _: f64,
    ) -> Result<hydroarm_fmi_export::StepOutcome, hydroarm_fmi_export::FmuError> {
        Ok(hydroarm_fmi_export::StepOutcome::Ok)
    }
}

#[test]
fn invalid_declarations_are_reported() {
    let errs = variables::<Bad>().expect_err("refused");
    for m in [
        "unknown unit furlong",
        "duplicate value reference 1",
        "is not an input",
        "non-finite start",
        "unknown enumeration type",
    ] {
        assert!(errs.contains(m), "{m} in {errs}");
    }
    assert!(model_description_xml::<Bad>().is_err());
}

#[test]
fn documentation_lists_every_variable() {
    let html = documentation_html::<Oscillator>().unwrap();
    for v in variables::<Oscillator>().unwrap() {
        assert!(html.contains(&format!("<code>{}</code>", v.name)), "{}", v.name);
    }
}

#[test]
fn fmi_schema_reads_it() {
    let xml = model_description_xml::<Oscillator>().unwrap();
    let md: fmi_schema::fmi2::Fmi2ModelDescription = fmi_schema::deserialize(&xml).expect("fmi-schema parses our XML");
    assert_eq!(md.guid, guid::<Oscillator>().unwrap());
    assert_eq!(md.model_variables.variables.len(), variables::<Oscillator>().unwrap().len());
    let n_out = variables::<Oscillator>().unwrap().iter().filter(|v| v.causality == Causality::Output).count();
    assert_eq!(md.model_structure.outputs.unknowns.len(), n_out);
}

#[test]
fn packager_reads_the_same_text_from_the_built_library() {
    // The cdylib is built next to the rlib the tests link.
    let target = std::env::var("CARGO_TARGET_DIR")
        .map(std::path::PathBuf::from)
        .unwrap_or_else(|_| std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../target"));
    let so = target.join("release/libhydroarm_oscillator.so");
    if !so.exists() {
        panic!("{} missing: run with --release", so.display());
    }
    let (xml, html) = hydroarm_fmi_export::package::artifacts_from_library(&so).unwrap();
    assert_eq!(xml, model_description_xml::<Oscillator>().unwrap());
    assert_eq!(html, documentation_html::<Oscillator>().unwrap());
}
