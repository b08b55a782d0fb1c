//! Every packaged FMU loaded through the `fmi` crate (the importer side of fmi-rs, the real C
//! ABI through libloading) and its modelDescription.xml parsed with `fmi-schema`. The FMUs are
//! `$HYDROARM_DIST/*.fmu` when set (tests/run.sh packages them first), else packaged by this
//! test with the workspace's `hydroarm package`.
use fmi::fmi2::import::Fmi2Import;
use fmi::fmi2::instance::{CoSimulation, Common, InstanceCS, ModelExchange};
use fmi::schema::fmi2::{Causality, Fmi2ModelDescription, ScalarVariableElement};
use fmi::traits::{FmiImport, FmiStatus};
use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::str::FromStr;
use std::sync::OnceLock;

/// `<dir>/hydroarm_*.fmu` (the FMUs this project exports; dist/hydraulic_circuit.fmu is
/// pythonfmu's, an embedded Python interpreter, tested in tests/python), sorted.
fn fmus_in(dir: &Path) -> Vec<PathBuf> {
    let mut fmus: Vec<PathBuf> =
        std::fs::read_dir(dir).map(|rd| rd.filter_map(|e| e.ok().map(|e| e.path())).collect()).unwrap_or_default();
    fmus.retain(|p| {
        p.extension().is_some_and(|e| e == "fmu")
            && p.file_name().is_some_and(|n| n.to_string_lossy().starts_with("hydroarm_"))
    });
    fmus.sort();
    fmus
}

/// The FMUs to test; fails loudly (never passes on nothing) when none can be had.
fn packaged_fmus() -> Vec<PathBuf> {
    static DIST: OnceLock<PathBuf> = OnceLock::new();
    let dist = DIST.get_or_init(|| {
        if let Some(d) = std::env::var_os("HYDROARM_DIST") {
            return PathBuf::from(d);
        }
        // This crate is outside the workspace: package with the workspace's own binary.
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
        let dist = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("dist");
        let st = Command::new(std::env::var("CARGO").unwrap_or_else(|_| "cargo".into()))
            .args(["run", "--release", "--bin", "hydroarm", "--manifest-path"])
            .arg(root.join("Cargo.toml"))
            .args(["--", "package", "--out"])
            .arg(&dist)
            .status()
            .expect("run cargo run --bin hydroarm -- package");
        assert!(st.success(), "hydroarm package failed");
        dist
    });
    let fmus = fmus_in(dist);
    assert!(!fmus.is_empty(), "no .fmu in {}", dist.display());
    fmus
}

fn model_description_xml(fmu: &PathBuf) -> String {
    let file = std::fs::File::open(fmu).expect("open fmu");
    let mut zip = zip::ZipArchive::new(file).expect("an .fmu is a zip archive");
    let mut xml = String::new();
    zip.by_name("modelDescription.xml")
        .expect("modelDescription.xml at the archive root")
        .read_to_string(&mut xml)
        .expect("UTF-8 modelDescription.xml");
    xml
}

fn real_vrs(md: &Fmi2ModelDescription, causality: Causality) -> Vec<u32> {
    md.model_variables
        .variables
        .iter()
        .filter(|v| v.causality == causality && matches!(v.elem, ScalarVariableElement::Real(_)))
        .map(|v| v.value_reference)
        .collect()
}

#[test]
fn fmi_schema_parses_every_model_description() {
    for fmu in packaged_fmus() {
        let xml = model_description_xml(&fmu);
        let md = Fmi2ModelDescription::from_str(&xml)
            .unwrap_or_else(|e| panic!("{}: fmi-schema rejects modelDescription.xml: {e}", fmu.display()));
        assert_eq!(md.fmi_version, "2.0");
        assert!(!md.guid.is_empty());
        let cs = md.co_simulation.as_ref().expect("a CoSimulation element");
        assert_eq!(Some(cs.model_identifier.as_str()), fmu.file_stem().and_then(|s| s.to_str()));
        // ModelStructure/Outputs lists exactly the outputs (1-based indices into ModelVariables)
        let outputs: Vec<usize> = md
            .model_variables
            .variables
            .iter()
            .enumerate()
            .filter(|(_, v)| v.causality == Causality::Output)
            .map(|(i, _)| i + 1)
            .collect();
        let listed: Vec<usize> = md.model_structure.outputs.unknowns.iter().map(|u| u.index as usize).collect();
        assert_eq!(listed, outputs, "{}: ModelStructure/Outputs", fmu.display());
        for dep in md.model_structure.outputs.unknowns.iter().flat_map(|u| u.dependencies.iter()) {
            assert!(
                (1..=md.model_variables.variables.len() as u32).contains(dep),
                "dependency index {dep} out of range"
            );
        }
        // names are unique (FMI 2.0 sec. 2.2.7)
        let mut names: Vec<&str> = md.model_variables.variables.iter().map(|v| v.name.as_str()).collect();
        names.sort_unstable();
        let n = names.len();
        names.dedup();
        assert_eq!(names.len(), n, "{}: duplicate variable names", fmu.display());
    }
}

fn start(inst: &mut InstanceCS, t0: f64) {
    inst.setup_experiment(None, t0, None).expect("setupExperiment");
    inst.enter_initialization_mode().expect("enterInitializationMode");
    inst.exit_initialization_mode().expect("exitInitializationMode");
}

#[test]
fn two_instances_at_once_step_and_read_outputs() {
    for fmu in packaged_fmus() {
        let import: Fmi2Import = fmi::import::from_path(&fmu)
            .unwrap_or_else(|e| panic!("{}: the fmi crate cannot import it: {e}", fmu.display()));
        let md = import.model_description();
        let outs = real_vrs(md, Causality::Output);
        let ins = real_vrs(md, Causality::Input);
        let de = md.default_experiment.as_ref();
        let t0 = de.and_then(|d| d.start_time).unwrap_or(0.0);
        let h = de.and_then(|d| d.step_size).unwrap_or(1e-3);
        let n = 40usize;

        let mut a = import.instantiate_cs("a", false, false).expect("instantiate a");
        let mut b = import.instantiate_cs("b", false, false).expect("instantiate b while a lives");
        start(&mut a, t0);
        start(&mut b, t0);
        let input =
            |k: usize| -> Vec<f64> { (0..ins.len()).map(|j| 0.1 * (0.37 * k as f64 + 1.3 * j as f64).sin()).collect() };

        // a runs the whole way; b lags half behind, then catches up: the two must not share state
        let mut ya = vec![vec![0.0; outs.len()]; n];
        let mut yb = vec![vec![0.0; outs.len()]; n];
        let step = |inst: &mut InstanceCS, k: usize, y: &mut Vec<f64>| {
            if !ins.is_empty() {
                inst.set_real(&ins, &input(k)).expect("setReal inputs");
            }
            inst.do_step(t0 + k as f64 * h, h, true).unwrap_or_else(|e| panic!("doStep {k}: {e:?}"));
            if !outs.is_empty() {
                inst.get_real(&outs, y).expect("getReal outputs");
            }
        };
        for (k, y) in ya.iter_mut().enumerate() {
            step(&mut a, k, y);
            if k % 2 == 1 {
                let kb = k / 2;
                step(&mut b, kb, &mut yb[kb]);
            }
        }
        for (kb, y) in yb.iter_mut().enumerate().skip(n / 2) {
            step(&mut b, kb, y);
        }
        for (k, (ya, yb)) in ya.iter().zip(&yb).enumerate() {
            assert!(ya.iter().all(|x| x.is_finite()), "{}: non-finite output at step {k}", fmu.display());
            assert_eq!(
                ya.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
                yb.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
                "{}: instance b differs from a at step {k}",
                fmu.display()
            );
        }
        a.terminate().expect("terminate a");
        b.terminate().expect("terminate b");
    }
}

#[test]
fn fmu_state_rollback_replays_identically_through_the_fmi_crate() {
    for fmu in packaged_fmus() {
        let import: Fmi2Import = fmi::import::from_path(&fmu).expect("import");
        let md = import.model_description();
        if md.co_simulation.as_ref().is_none_or(|c| c.can_get_and_set_fmu_state != Some(true)) {
            continue;
        }
        let outs = real_vrs(md, Causality::Output);
        let h = md.default_experiment.as_ref().and_then(|d| d.step_size).unwrap_or(1e-3);
        let mut a = import.instantiate_cs("rollback", false, false).expect("instantiate");
        start(&mut a, 0.0);
        for k in 0..5 {
            a.do_step(k as f64 * h, h, true).expect("doStep");
        }
        let saved = a.get_fmu_state().expect("getFMUstate");
        let bytes = a.serialize_fmu_state(&saved).expect("serialize");
        let run = |a: &mut InstanceCS| -> Vec<u64> {
            let mut y = vec![0.0; outs.len()];
            for k in 5..15 {
                a.do_step(k as f64 * h, h, true).expect("doStep");
            }
            if !outs.is_empty() {
                a.get_real(&outs, &mut y).expect("getReal");
            }
            y.iter().map(|x| x.to_bits()).collect()
        };
        let first = run(&mut a);
        a.set_fmu_state(&saved).ok().expect("setFMUstate");
        assert_eq!(run(&mut a), first, "{}: replay after setFMUstate", fmu.display());
        let restored = a.deserialize_fmu_state(&bytes).expect("deserialize");
        a.set_fmu_state(&restored).ok().expect("setFMUstate of the deserialized state");
        assert_eq!(run(&mut a), first, "{}: replay after deserialize", fmu.display());
    }
}

/// Every FMU that declares Model Exchange runs as ME through the `fmi` crate: its state vector
/// and derivatives are the variables its modelDescription names (the `derivative` attributes
/// and ModelStructure/Derivatives, in that order), read back through fmi2GetReal; an FMU
/// without the ModelExchange element refuses an ME instance.
#[test]
fn model_exchange_states_and_derivatives_are_the_declared_variables() {
    let mut with_me = 0;
    for fmu in packaged_fmus() {
        let import: Fmi2Import = fmi::import::from_path(&fmu).expect("import");
        let md = import.model_description();
        if md.model_exchange.is_none() {
            assert!(
                import.instantiate_me("me", false, false).is_err(),
                "{}: ME instance of a CS-only FMU",
                fmu.display()
            );
            continue;
        }
        with_me += 1;
        let vars = &md.model_variables.variables;
        let der = |i: u32| &vars[i as usize - 1];
        let ders: Vec<u32> = md.model_structure.derivatives.unknowns.iter().map(|u| u.index).collect();
        let der_vr: Vec<u32> = ders.iter().map(|&i| der(i).value_reference).collect();
        let state_vr: Vec<u32> = ders
            .iter()
            .map(|&i| match &der(i).elem {
                ScalarVariableElement::Real(r) => der(r.derivative.expect("a derivative attribute")).value_reference,
                _ => panic!("a state derivative must be a Real"),
            })
            .collect();
        let nx = ders.len();
        assert!(nx > 0, "{}: ModelExchange without states", fmu.display());
        let t0 = md.default_experiment.as_ref().and_then(|d| d.start_time).unwrap_or(0.0);
        let mut me = import.instantiate_me("me", false, false).expect("instantiate ME");
        me.setup_experiment(None, t0, None).expect("setupExperiment");
        me.enter_initialization_mode().expect("enterInitializationMode");
        me.exit_initialization_mode().expect("exitInitializationMode");
        let mut flags = fmi::EventFlags::default();
        me.new_discrete_states(&mut flags).expect("newDiscreteStates");
        assert!(!flags.discrete_states_need_update);
        me.enter_continuous_time_mode().expect("enterContinuousTimeMode");
        let mut x = vec![0.0; nx];
        me.get_continuous_states(&mut x).expect("getContinuousStates");
        for (k, v) in x.iter_mut().enumerate() {
            *v += 0.01 * (k + 1) as f64;
        }
        me.set_time(t0 + 1e-3).expect("setTime");
        me.set_continuous_states(&x).expect("setContinuousStates");
        let mut dx = vec![f64::NAN; nx];
        me.get_derivatives(&mut dx).expect("getDerivatives");
        let (mut xs, mut ds) = (vec![0.0; nx], vec![0.0; nx]);
        me.get_real(&state_vr, &mut xs).expect("getReal of the states");
        me.get_real(&der_vr, &mut ds).expect("getReal of the derivatives");
        assert_eq!(xs, x, "{}: the states are the derivative attributes' variables", fmu.display());
        assert_eq!(ds, dx, "{}: the derivatives are the Derivatives' variables", fmu.display());
        assert!(dx.iter().all(|d| d.is_finite()));
        let (mut event, mut stop) = (true, true);
        me.completed_integrator_step(true, &mut event, &mut stop).expect("completedIntegratorStep");
        assert!(!event && !stop);
    }
    assert!(with_me >= 1, "no packaged FMU declares Model Exchange");
}
