//! `hydroarm package [--out dist] [--only ID]... [--linux auto|portable|host] [--win64 auto|yes|no]`:
//! build each FMU crate's cdylib for every platform this machine can build ([`crate::platforms`]:
//! linux64 always, portable to glibc 2.17 when cargo-zigbuild and zig are there; win64 when the
//! Rust target and mingw-w64 are there) and zip them with the modelDescription.xml and
//! documentation/index.html into `<out>/<modelIdentifier>.fmu`. It prints which platforms it
//! packaged; `--linux portable` and `--win64 yes` make a missing toolchain an error instead of a
//! note (tests/run.sh passes both). The XML and the documentation are read from the built library
//! itself (`hydroarm_fmi_export::package::artifacts_from_library`): generated from the same
//! variable table its C ABI serves, by the same binary, so the two cannot drift. (The FMU crates
//! are not linked into this tool: two of them in one binary would clash on their `fmi2*` symbols.)
//! Adding an FMU crate = one line in [`FMUS`]. When both the plant and the controller are in
//! the output folder, the coupled system is written beside them as `hydroarm_system.ssp`
//! (SSP 1.0, [`crate::ssp`]).
use crate::platforms::{cargo, Build};
use anyhow::{bail, Context as _};
use hydroarm_fmi_export::package::{artifacts_from_library, fmu_bytes, Binary, FmuFiles, Platform};
use std::path::{Path, PathBuf};
use std::process::Command;

/// Which linux64 binary to package.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum Linux {
    /// portable when cargo-zigbuild and zig are found, else the host build
    Auto,
    /// glibc 2.17 (cargo zigbuild); an error if the tools are missing
    Portable,
    /// the host toolchain's build (target/release): needs this machine's glibc or newer
    Host,
}

/// Whether to package the win64 DLLs.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum Win64 {
    /// when the Rust target x86_64-pc-windows-gnu and the mingw-w64 linker are found
    Auto,
    /// always; an error if the target or the linker is missing
    Yes,
    No,
}

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Output directory.
    #[arg(long, default_value = "dist")]
    pub out: PathBuf,
    /// Package only these model identifiers (default: all).
    #[arg(long)]
    pub only: Vec<String>,
    /// Do not run `cargo build` (use the libraries already built; `auto` takes what exists).
    #[arg(long)]
    pub no_build: bool,
    /// The linux64 binary.
    #[arg(long, value_enum, default_value_t = Linux::Auto)]
    pub linux: Linux,
    /// The win64 DLLs.
    #[arg(long, value_enum, default_value_t = Win64::Auto)]
    pub win64: Win64,
}

impl Args {
    /// Package everything of the workspace into `out` with the defaults (`auto`).
    pub fn all_into(out: PathBuf) -> Self {
        Args { out, only: Vec::new(), no_build: false, linux: Linux::Auto, win64: Win64::Auto }
    }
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

/// The builds to package: `(build, why)` where `why` explains a fallback. With `--no-build`,
/// `auto` picks a build whose libraries all exist under `target`.
fn choose(args: &Args, target: &Path, ids: &[&str]) -> anyhow::Result<(Vec<Build>, Vec<String>)> {
    let built = |b: Build| ids.iter().all(|id| b.library(target, id).exists());
    let usable = |b: Build| {
        if args.no_build {
            if built(b) {
                Ok(())
            } else {
                Err("not built".to_string())
            }
        } else {
            b.available()
        }
    };
    let mut notes = Vec::new();
    let linux = match args.linux {
        Linux::Host => Build::Host,
        Linux::Portable => {
            usable(Build::Portable).map_err(|e| anyhow::anyhow!("--linux portable: {e}"))?;
            Build::Portable
        }
        Linux::Auto => match usable(Build::Portable) {
            Ok(()) => Build::Portable,
            Err(e) => {
                notes.push(format!("linux64 is the host build, not portable: {e}"));
                Build::Host
            }
        },
    };
    let mut builds = vec![linux];
    match (args.win64, usable(Build::Windows)) {
        (Win64::No, _) => {}
        (_, Ok(())) => builds.push(Build::Windows),
        (Win64::Yes, Err(e)) => bail!("--win64 yes: {e}"),
        (Win64::Auto, Err(e)) => notes.push(format!("no win64 DLLs: {e}")),
    }
    Ok((builds, notes))
}

pub fn run(args: Args) -> anyhow::Result<()> {
    let root = workspace_root();
    let selected: Vec<(&str, &str)> =
        FMUS.iter().copied().filter(|(_, id)| args.only.is_empty() || args.only.iter().any(|o| o == id)).collect();
    if selected.is_empty() {
        bail!("no FMU crate matches {:?}", args.only);
    }
    let target = target_dir(&root)?;
    let ids: Vec<&str> = selected.iter().map(|(_, id)| *id).collect();
    let (builds, notes) = choose(&args, &target, &ids)?;
    if !args.no_build {
        let packages: Vec<&str> = selected.iter().map(|(p, _)| *p).collect();
        for b in &builds {
            b.build(&root, &packages)?;
        }
    }
    let out = if args.out.is_absolute() { args.out.clone() } else { std::env::current_dir()?.join(&args.out) };
    for (package, id) in selected {
        let libs: Vec<(Platform, PathBuf)> = builds
            .iter()
            .map(|b| (if *b == Build::Windows { Platform::Win64 } else { Platform::Linux64 }, b.library(&target, id)))
            .collect();
        if let Some((_, missing)) = libs.iter().find(|(_, l)| !l.exists()) {
            bail!("{} not found (is [lib] name = \"{id}\" in {package}?)", missing.display());
        }
        // The XML and the documentation come from the linux64 library (loadable here); the
        // DLL is built from the same sources and serves the same table.
        let so = &libs[0].1;
        let (xml, html) = artifacts_from_library(so).map_err(|e| anyhow::anyhow!("{id}: {e}"))?;
        let binaries: Vec<Binary> = libs.iter().map(|(platform, path)| Binary { platform: *platform, path }).collect();
        let bytes = fmu_bytes(&FmuFiles {
            model_identifier: id,
            model_description: &xml,
            documentation_html: &html,
            binaries: &binaries,
        })
        .with_context(|| format!("building {id}.fmu"))?;
        let path = out.join(format!("{id}.fmu"));
        write_atomically(&path, &bytes)?;
        println!("{}", path.display());
    }
    let described: Vec<String> = builds.iter().map(|b| b.describe()).collect();
    println!("platforms: {}", described.join(", "));
    for n in notes {
        println!("note: {n}");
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
