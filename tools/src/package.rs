//! `hydroarm package [--out dist] [--only ID]...`: build each FMU crate's release cdylib and
//! zip it with its modelDescription.xml and documentation/index.html into
//! `<out>/<modelIdentifier>.fmu`. The XML comes from the FMU crate itself (linked here as an
//! rlib), generated from the same variable table its C ABI serves, so the two cannot drift.
//! Adding an FMU crate = one line in [`fmus`] (plus its dependency in tools/Cargo.toml).
use anyhow::{bail, Context as _};
use hydroarm_fmi_export::package::{write_fmu, FmuFiles};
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

/// One FMU crate: its cargo package and the functions `export_fmi2!` generated in it.
pub struct FmuCrate {
    pub package: &'static str,
    pub model_identifier: fn() -> &'static str,
    pub model_description: fn() -> Result<String, String>,
    pub documentation_html: fn() -> Result<String, String>,
}

macro_rules! fmu_crate {
    ($package:literal, $lib:ident) => {
        FmuCrate {
            package: $package,
            model_identifier: $lib::model_identifier,
            model_description: $lib::model_description,
            documentation_html: $lib::documentation_html,
        }
    };
}

/// Every FMU crate of the workspace.
pub fn fmus() -> Vec<FmuCrate> {
    vec![
        fmu_crate!("hydroarm-fmu-oscillator", hydroarm_oscillator),
        // fmu_crate!("hydroarm-fmu-plant", hydroarm_plant),
        // fmu_crate!("hydroarm-fmu-controller", hydroarm_controller),
    ]
}

fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("tools/ is in the workspace")
        .to_path_buf()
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

pub fn run(args: Args) -> anyhow::Result<()> {
    let root = workspace_root();
    let selected: Vec<FmuCrate> = fmus()
        .into_iter()
        .filter(|f| args.only.is_empty() || args.only.iter().any(|o| o == (f.model_identifier)()))
        .collect();
    if selected.is_empty() {
        bail!("no FMU crate matches {:?}", args.only);
    }
    if !args.no_build {
        let mut cmd = Command::new(cargo());
        cmd.args(["build", "--release", "--lib"]).current_dir(&root);
        for f in &selected {
            cmd.args(["-p", f.package]);
        }
        let status = cmd.status().context("running cargo build")?;
        if !status.success() {
            bail!("cargo build failed");
        }
    }
    let target = target_dir(&root)?;
    let out = if args.out.is_absolute() {
        args.out.clone()
    } else {
        std::env::current_dir()?.join(&args.out)
    };
    for f in &selected {
        let id = (f.model_identifier)();
        let xml = (f.model_description)().map_err(|e| anyhow::anyhow!("{id}: modelDescription: {e}"))?;
        let html = (f.documentation_html)().map_err(|e| anyhow::anyhow!("{id}: documentation: {e}"))?;
        let so = target.join("release").join(format!("lib{id}.so"));
        if !so.exists() {
            bail!("{} not found (is [lib] name = \"{id}\" in {}?)", so.display(), f.package);
        }
        let path = write_fmu(
            &out,
            &FmuFiles {
                model_identifier: id,
                model_description: &xml,
                documentation_html: &html,
                shared_library: &so,
            },
        )
        .with_context(|| format!("writing {id}.fmu"))?;
        println!("{}", path.display());
    }
    Ok(())
}
