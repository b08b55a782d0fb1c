//! `hydroarm package [--out dist] [--only ID]...`: build each FMU crate's release cdylib and
//! zip it with its modelDescription.xml and documentation/index.html into
//! `<out>/<modelIdentifier>.fmu`. The XML and the documentation are read from the built library
//! itself (`hydroarm_fmi_export::package::artifacts_from_library`): generated from the same
//! variable table its C ABI serves, by the same binary, so the two cannot drift. (The FMU crates
//! are not linked into this tool: two of them in one binary would clash on their `fmi2*` symbols.)
//! Adding an FMU crate = one line in [`FMUS`]. When both the plant and the controller are in
//! the output folder, the coupled system is written beside them as `hydroarm_system.ssp`
//! (SSP 1.0, [`crate::ssp`]).
use anyhow::{bail, Context as _};
use hydroarm_fmi_export::package::{artifacts_from_library, fmu_bytes, FmuFiles};
use std::path::{Path, PathBuf};
use std::process::Command;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Output directory.
    #[arg(long, default_value = "dist")]
    pub out: PathBuf,
    /// Package only these model identifiers (default: all).
    #[arg(long)]
    pub only: Vec<String>,
    /// Do not run `cargo build` (use the libraries already in target/release).
    #[arg(long)]
    pub no_build: bool,
}

/// Every FMU crate of the workspace: (cargo package, model identifier = its `[lib] name`).
pub const FMUS: &[(&str, &str)] = &[
    ("hydroarm-fmu-oscillator", "hydroarm_oscillator"),
    ("hydroarm-fmu-plant", "hydroarm_plant"),
    ("hydroarm-fmu-controller", "hydroarm_controller"),
];

fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).parent().expect("tools/ is in the workspace").to_path_buf()
}

fn cargo() -> String {
    std::env::var("CARGO").unwrap_or_else(|_| "cargo".into())
}

fn target_dir(root: &Path) -> anyhow::Result<PathBuf> {
    if let Ok(d) = std::env::var("CARGO_TARGET_DIR") {
        return Ok(root.join(d));
    }
    let out = Command::new(cargo())
        .args(["metadata", "--format-version", "1", "--no-deps"])
        .current_dir(root)
        .output()
        .context("running cargo metadata")?;
    if !out.status.success() {
        bail!("cargo metadata failed: {}", String::from_utf8_lossy(&out.stderr));
    }
    let v: serde_json::Value = serde_json::from_slice(&out.stdout)?;
    Ok(PathBuf::from(v["target_directory"].as_str().context("no target_directory")?))
}

/// Write `bytes` to `path` through a temporary file and a rename, so a reader (a test, a
/// co-simulation) never sees a half-written archive.
pub fn write_atomically(path: &Path, bytes: &[u8]) -> anyhow::Result<()> {
    let dir = path.parent().context("output path has a parent")?;
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let name = path.file_name().context("output file name")?.to_string_lossy();
    let tmp = dir.join(format!(".{name}.{}.tmp", std::process::id()));
    std::fs::write(&tmp, bytes).with_context(|| format!("writing {}", tmp.display()))?;
    std::fs::rename(&tmp, path).with_context(|| format!("renaming to {}", path.display()))?;
    Ok(())
}

pub fn run(args: Args) -> anyhow::Result<()> {
    let root = workspace_root();
    let selected: Vec<(&str, &str)> =
        FMUS.iter().copied().filter(|(_, id)| args.only.is_empty() || args.only.iter().any(|o| o == id)).collect();
    if selected.is_empty() {
        bail!("no FMU crate matches {:?}", args.only);
    }
    if !args.no_build {
        let mut cmd = Command::new(cargo());
        cmd.args(["build", "--release", "--lib"]).current_dir(&root);
        for (package, _) in &selected {
            cmd.args(["-p", package]);
        }
        let status = cmd.status().context("running cargo build")?;
        if !status.success() {
            bail!("cargo build failed");
        }
    }
    let target = target_dir(&root)?;
    let out = if args.out.is_absolute() { args.out.clone() } else { std::env::current_dir()?.join(&args.out) };
    for (package, id) in selected {
        let so = target.join("release").join(format!("lib{id}.so"));
        if !so.exists() {
            bail!("{} not found (is [lib] name = \"{id}\" in {package}?)", so.display());
        }
        let (xml, html) = artifacts_from_library(&so).map_err(|e| anyhow::anyhow!("{id}: {e}"))?;
        let bytes = fmu_bytes(&FmuFiles {
            model_identifier: id,
            model_description: &xml,
            documentation_html: &html,
            shared_library: &so,
        })
        .with_context(|| format!("building {id}.fmu"))?;
        let path = out.join(format!("{id}.fmu"));
        write_atomically(&path, &bytes)?;
        println!("{}", path.display());
    }
    // The coupled system (SSP 1.0) whenever both FMUs of the closed loop are in `out`.
    let (p, c) = (crate::ssp::PLANT.1, crate::ssp::CONTROLLER.1);
    if out.join(format!("{p}.fmu")).exists() && out.join(format!("{c}.fmu")).exists() {
        let stop = hydroarm_model::trajectory::Trajectory::paper().duration();
        println!("{}", crate::ssp::write_ssp(&out, stop)?.display());
        if out.join(format!("{}.fmu", crate::ssp::CIRCUIT.1)).exists() {
            println!("{}", crate::ssp::write_hydraulic_ssp(&out, stop)?.display());
        }
    }
    Ok(())
}
