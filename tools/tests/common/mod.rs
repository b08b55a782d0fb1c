//! Shared by the integration tests: the packaged dist/ folder (packaged on demand) and the
//! `hydroarm` binary.
#![allow(dead_code)]
use std::path::PathBuf;
use std::process::Command;
use std::sync::Mutex;

static PACKAGE: Mutex<()> = Mutex::new(());

pub fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_hydroarm"))
}

/// `$HYDROARM_DIST` or `<workspace>/dist`, with the plant, controller and SSP in it: packages
/// them through the binary (`hydroarm package --out dist`) when one is missing.
pub fn dist() -> PathBuf {
    let dist = std::env::var_os("HYDROARM_DIST")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../dist"));
    let _g = PACKAGE.lock().unwrap_or_else(|e| e.into_inner());
    let need = ["hydroarm_plant.fmu", "hydroarm_controller.fmu", "hydroarm_system.ssp"];
    if need.iter().any(|f| !dist.join(f).exists()) {
        eprintln!(
            "{} lacks a packaged FMU or the SSP: running `hydroarm package --out {}`",
            dist.display(),
            dist.display()
        );
        let st = bin()
            .args(["package", "--out"])
            .arg(&dist)
            .status()
            .expect("run hydroarm package");
        assert!(st.success(), "hydroarm package failed");
    }
    dist
}

/// A fresh temporary folder for one test.
pub fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("hydroarm_tools_{name}_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("create temp dir");
    d
}
