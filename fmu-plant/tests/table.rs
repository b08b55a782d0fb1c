//! The declarations and the modelDescription generated from them: valid, start values equal to
//! the library's defaults, ModelStructure dependencies as the physics says, README complete.
use hydroarm_fmi_export::description::{build, check_table, guid, model_description_xml, variables};
use hydroarm_fmi_export::variable::{Kind, Variable};
use hydroarm_fmi_export::{Causality, FmuModel, Variability};
use hydroarm_model::params::{paper_friction, paper_limits, paper_waypoints};
use hydroarm_model::plant::PlantConfig;
use hydroarm_model::{cylinders, Model};
use hydroarm_plant::Plant;

fn vars() -> Vec<Variable> {
    variables::<Plant>().expect("valid declarations")
}

#[test]
fn table_is_valid_and_xml_builds() {
    assert_eq!(check_table(&Plant::info(), &vars()), Vec::<String>::new());
    let xml = model_description_xml::<Plant>().unwrap();
    assert!(xml.contains("canHandleVariableCommunicationStepSize=\"true\""));
    assert!(xml.contains("variableNamingConvention=\"structured\""));
    assert!(xml.contains(&guid::<Plant>().unwrap()));
}

/// Counts: 19 inputs, 7 x 4 joint outputs, 3 x 5 cylinder outputs, pose, energy, stop flags.
#[test]
fn table_has_every_variable_of_the_interface() {
    let vars = vars();
    let names: Vec<&str> = vars.iter().map(|v| v.name.as_str()).collect();
    let count = |c: Causality| vars.iter().filter(|v| v.causality == c).count();
    assert_eq!(count(Causality::Input), 19);
    assert_eq!(count(Causality::Output), 28 + 15 + 10 + 1 + 7);
    for n in [
        "tau[1]",
        "tau[7]",
        "cyl2.F",
        "cyl6.F",
        "tau_ext[7]",
        "q[1]",
        "dq[7]",
        "ddq[3]",
        "tau_f[7]",
        "cyl2.L",
        "cyl6.v",
        "cyl4.arm",
        "ee.x",
        "ee.y",
        "ee.z",
        "ee.roll",
        "ee.pitch",
        "ee.yaw",
        "q0[1]",
        "dq0[7]",
        "friction_on",
        "end_stops_on",
        "g",
        "payload_mass",
        "mass_scale",
        "h_max",
        "h_contact",
        "max_substeps",
        "dq_bound",
        "friction.a1[3]",
        "friction.b3[7]",
        "cyl3.base.x",
        "cyl6.rod.z",
        "stop.k[2]",
        "stop.c[2]",
        "stop.q_min[1]",
        "stop.q_max[7]",
    ] {
        assert!(names.contains(&n), "{n} missing");
    }
    for v in &vars {
        if let Kind::Real { unit, .. } = v.kind {
            assert!(unit.is_some(), "{} has no unit", v.name);
        }
        assert!(!v.description.is_empty(), "{} has no description", v.name);
        if v.causality == Causality::Parameter {
            let fixed = v.name.starts_with("q0[") || v.name.starts_with("dq0[");
            assert_eq!(v.variability == Variability::Fixed, fixed, "{}", v.name);
        }
    }
}

/// Every start value is the library's default the variable stands for (the paper's model,
/// the default configuration, waypoint 1 at rest): each declaration reaches the right field.
#[test]
fn starts_are_the_library_defaults() {
    let (m, cfg, fr, lim, q0) =
        (Model::paper(), PlantConfig::default(), paper_friction(), paper_limits(), paper_waypoints()[0]);
    let pins = cylinders::default_pins();
    let index =
        |name: &str| -> usize { name[name.find('[').unwrap() + 1..name.len() - 1].parse::<usize>().unwrap() - 1 };
    let mut n = 0;
    for v in vars() {
        let want = match (&v.kind, v.name.as_str()) {
            (Kind::Real { start: None, .. } | Kind::Boolean { start: None }, _) => continue,
            (Kind::Boolean { start: Some(s) }, name) => {
                let want = match name {
                    "friction_on" => cfg.friction_on,
                    "end_stops_on" => cfg.end_stops_on,
                    _ => false, // stop_warning: fmi2OK at an end stop
                };
                assert_eq!(*s, want, "{name}");
                n += 1;
                continue;
            }
            (Kind::Integer { start, .. }, name) => {
                assert_eq!((name, *start), ("max_substeps", Some(cfg.max_substeps as i32)));
                n += 1;
                continue;
            }
            (_, "g") => m.gravity,
            (_, "payload_mass") => 0.0,
            (_, "mass_scale") => 1.0,
            (_, "h_max") => cfg.h_max,
            (_, "h_contact") => cfg.h_contact,
            (_, "dq_bound") => cfg.dq_bound,
            (_, name) if name.starts_with("q0[") => q0[index(name)],
            (_, name) if name.starts_with("tau") || name.starts_with("dq0[") || name.ends_with(".F") => 0.0,
            (_, name) if name.starts_with("friction.") => {
                let (k, i) = (name.as_bytes()[10] - b'1', index(name));
                if name.as_bytes()[9] == b'a' {
                    fr.a[i][k as usize]
                } else {
                    fr.b[i][k as usize]
                }
            }
            (_, name) if name.starts_with("stop.k[") => cfg.stop_stiffness[index(name)],
            (_, name) if name.starts_with("stop.c[") => cfg.stop_damping[index(name)],
            (_, name) if name.starts_with("stop.q_min[") => lim.q_min[index(name)],
            (_, name) if name.starts_with("stop.q_max[") => lim.q_max[index(name)],
            (_, name) => {
                // cylJ.base.x .. cylJ.rod.z: cylinder J - 2, axis x, y, z
                let p = &pins[(name.as_bytes()[3] - b'2') as usize];
                let c = (name.as_bytes()[name.len() - 1] - b'x') as usize;
                if name.contains(".base.") {
                    p.base[c]
                } else {
                    p.rod[c]
                }
            }
        };
        let Kind::Real { start: Some(s), .. } = v.kind else { panic!("{} has a start of another type", v.name) };
        assert_eq!(s.to_bits(), want.to_bits(), "{}", v.name);
        n += 1;
    }
    assert_eq!(n, 19 + 14 + 7 + 3 + 42 + 28 + 30);
}

/// ModelStructure: ddq depends on every state and input (listed), the other outputs on no
/// input and on the states their physics reads (Model Exchange); the states are q and dq,
/// der(q) = dq and der(dq) = ddq, in that order, with the outputs' dependencies.
#[test]
fn model_structure_dependencies() {
    let vars = vars();
    let md = build(&Plant::info(), &vars, "{x}").unwrap();
    let index_of = |name: &str| vars.iter().position(|v| v.name == name).unwrap() + 1;
    let list = |names: &[String]| {
        let mut i: Vec<usize> = names.iter().map(|n| index_of(n)).collect();
        i.sort_unstable();
        i.iter().map(|i| i.to_string()).collect::<Vec<_>>().join(" ")
    };
    let all7 = |b: &str| (1..=7).map(|i| format!("{b}[{i}]")).collect::<Vec<_>>();
    let inputs: Vec<String> = vars.iter().filter(|v| v.causality == Causality::Input).map(|v| v.name.clone()).collect();
    assert_eq!(inputs.len(), 19);
    let ddq_deps = list(&[all7("q"), all7("dq"), inputs].concat());
    let outputs = md.model_structure.outputs.unwrap().unknowns;
    assert_eq!(outputs.len(), 61);
    for u in &outputs {
        let v = &vars[u.index - 1];
        assert_eq!(v.causality, Causality::Output);
        let name = v.name.as_str();
        let (base, j) = match name.find('[') {
            Some(k) => (&name[..k], name[k + 1..name.len() - 1].to_string()),
            None if name.starts_with("cyl") => (&name[4..], name[3..4].to_string()),
            None => (name, String::new()),
        };
        let want: Vec<String> = match base {
            "ddq" => {
                assert_eq!(u.dependencies.as_deref(), Some(ddq_deps.as_str()), "{name}");
                continue;
            }
            "q" | "stop_active" | ".L" | ".arm" => vec![format!("q[{j}]")],
            "dq" | "tau_f" => vec![format!("dq[{j}]")],
            ".v" => vec![format!("q[{j}]"), format!("dq[{j}]")],
            "energy" => [all7("q"), all7("dq")].concat(),
            _ if name.starts_with("ee.") => all7("q"),
            _ => panic!("{name}: unexpected output"),
        };
        assert_eq!(u.dependencies.as_deref(), Some(list(&want).as_str()), "{name}");
    }
    // Derivatives: dq[1..7] then ddq[1..7], whose derivative attributes name q and dq.
    let ders = md.model_structure.derivatives.unwrap().unknowns;
    let names: Vec<&str> = ders.iter().map(|u| vars[u.index - 1].name.as_str()).collect();
    assert_eq!(names, [all7("dq"), all7("ddq")].concat());
    for (k, u) in ders.iter().enumerate() {
        let v = &vars[u.index - 1];
        let state = if k < 7 { format!("q[{}]", k + 1) } else { format!("dq[{}]", k - 6) };
        assert_eq!(v.derivative, Some(vars[index_of(&state) - 1].vr), "{}", v.name);
        let want = if k < 7 { index_of(&format!("dq[{}]", k + 1)).to_string() } else { ddq_deps.clone() };
        assert_eq!(u.dependencies.as_deref(), Some(want.as_str()), "{}", v.name);
    }
    // Initial unknowns: q[i] from q0[i] only.
    let init = md.model_structure.initial_unknowns.unwrap().unknowns;
    let q1 = init.iter().find(|u| u.index == index_of("q[1]")).unwrap();
    assert_eq!(q1.dependencies.as_deref(), Some(index_of("q0[1]").to_string().as_str()));
    // The cylinder length of joint 4 from its pins and q0[4].
    let l4 = init.iter().find(|u| u.index == index_of("cyl4.L")).unwrap();
    let mut want: Vec<usize> = ["base", "rod"]
        .iter()
        .flat_map(|p| ["x", "y", "z"].map(|a| index_of(&format!("cyl4.{p}.{a}"))))
        .chain([index_of("q0[4]")])
        .collect();
    want.sort_unstable();
    let want = want.iter().map(|i| i.to_string()).collect::<Vec<_>>().join(" ");
    assert_eq!(l4.dependencies.as_deref(), Some(want.as_str()));
}

/// The README documents every variable (name and unit in its table).
#[test]
fn readme_lists_every_variable() {
    let readme = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/README.md")).unwrap();
    let table = hydroarm_plant::markdown_table().unwrap();
    assert!(
        readme.contains(&table),
        "README.md's variable table is out of date: regenerate it with\n  cargo run --release -p hydroarm-fmu-plant --example plant_variable_table\n"
    );
    for name in ["`tau[1..7]`", "`cyl{i}.F`, i = 2..6", "`ee.qz`", "`friction.b3[1..7]`", "`cyl6.rod.z`"] {
        assert!(readme.contains(name), "{name} not in README");
    }
}
