//! Shared by the integration tests: the packaged FMUs (packaged by the tests themselves) and
//! the `hydroarm` binary.
#![allow(dead_code)]
use std::path::PathBuf;
use std::process::Command;
use std::sync::OnceLock;

pub fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_hydroarm"))
}

/// The folder with the plant, controller and SSP: `$HYDROARM_DIST` if set (tests/run.sh
/// packages it before the tests; packaged here if something is missing), else a folder of this
/// test run that `hydroarm package` fills once per test process, so the tests always see the
/// FMUs of the sources under test.
pub fn dist() -> PathBuf {
    static DIST: OnceLock<PathBuf> = OnceLock::new();
    DIST.get_or_init(|| {
        let (dist, fresh) = match std::env::var_os("HYDROARM_DIST") {
            Some(d) => (PathBuf::from(d), false),
            None => (PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("dist"), true),
        };
        let need = ["hydroarm_plant.fmu", "hydroarm_controller.fmu", "hydroarm_system.ssp"];
        if fresh || need.iter().any(|f| !dist.join(f).exists()) {
            eprintln!("running `hydroarm package --out {}`", dist.display());
            let st = bin().args(["package", "--out"]).arg(&dist).status().expect("run hydroarm package");
            assert!(st.success(), "hydroarm package failed");
        }
        dist
    })
    .clone()
}

/// A fresh temporary folder for one test.
pub fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("hydroarm_tools_{name}_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("create temp dir");
    d
}
