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
                assert_eq!(*s, if name == "friction_on" { cfg.friction_on } else { cfg.end_stops_on }, "{name}");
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
    assert_eq!(n, 19 + 14 + 7 + 2 + 42 + 28 + 30);
}

/// ModelStructure: ddq depends on every input (listed), the other outputs on none.
#[test]
fn model_structure_dependencies() {
    let vars = vars();
    let md = build(&Plant::info(), &vars, "{x}").unwrap();
    let index_of = |name: &str| vars.iter().position(|v| v.name == name).unwrap() + 1;
    let mut all_inputs: Vec<usize> =
        vars.iter().enumerate().filter(|(_, v)| v.causality == Causality::Input).map(|(i, _)| i + 1).collect();
    assert_eq!(all_inputs.len(), 19);
    all_inputs.sort_unstable();
    let all = all_inputs.iter().map(|i| i.to_string()).collect::<Vec<_>>().join(" ");
    let outputs = md.model_structure.outputs.unwrap().unknowns;
    assert_eq!(outputs.len(), 61);
    for u in &outputs {
        let v = &vars[u.index - 1];
        assert_eq!(v.causality, Causality::Output);
        let deps = u.dependencies.as_deref();
        if v.name.starts_with("ddq[") {
            assert_eq!(deps, Some(all.as_str()), "{}", v.name);
        } else {
            assert_eq!(deps, Some(""), "{} must not depend on the inputs", v.name);
        }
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
