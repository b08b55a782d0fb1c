//! The FMU binaries `hydroarm package` can build on this machine, and how.
//!
//! - linux64, portable: `cargo zigbuild --target x86_64-unknown-linux-gnu.2.17` links against
//!   glibc 2.17 symbol versions (the manylinux2014 baseline), so the `.so` loads on RHEL 7/8,
//!   Ubuntu 18.04+ and newer. Needs `cargo-zigbuild` and zig (PATH, `$ZIG`, or the `ziglang`
//!   Python package: tests/requirements.txt installs both into tests/.venv).
//! - linux64, host: plain `cargo build --release` (target/release, shared with the tool's own
//!   build, so no extra compile): the `.so` needs the build machine's glibc or newer and keeps
//!   its debug info (profile `release` has `debug = 1` for valgrind and callgrind).
//! - win64: `cargo build --target x86_64-pc-windows-gnu` with Debian's mingw-w64 linker
//!   (`.cargo/config.toml`); Rust's std for that target links libgcc statically, so the DLL
//!   imports system DLLs only (tests/python/test_windows.py checks it).
//!
//! Cross builds use the profile `fmu` (release code, no debug info): they compile the
//! dependency tree anyway, and an FMU binary ships without the ~9 MB of debug info.
use anyhow::{bail, Context as _};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

/// Rust target of the portable Linux build; the `.2.17` suffix is cargo-zigbuild's glibc pin.
const PORTABLE_TARGET: &str = "x86_64-unknown-linux-gnu";
const PORTABLE_GLIBC: &str = "2.17";
const WINDOWS_TARGET: &str = "x86_64-pc-windows-gnu";
/// The linker `.cargo/config.toml` names for [`WINDOWS_TARGET`].
const MINGW_LINKER: &str = "x86_64-w64-mingw32-gcc";
/// Profile of the cross builds (Cargo.toml: release without debug info).
const CROSS_PROFILE: &str = "fmu";

/// One way of building the FMU libraries.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Build {
    /// linux64 `.so` against glibc 2.17 (cargo-zigbuild).
    Portable,
    /// linux64 `.so` of the host toolchain (target/release).
    Host,
    /// win64 `.dll` (x86_64-pc-windows-gnu, mingw-w64).
    Windows,
}

impl Build {
    /// One line for the user: what the binary is and where it runs.
    pub fn describe(self) -> String {
        match self {
            Build::Portable => format!("linux64 (glibc >= {PORTABLE_GLIBC}, cargo zigbuild)"),
            Build::Host => "linux64 (host build: needs this machine's glibc or newer)".into(),
            Build::Windows => format!("win64 ({WINDOWS_TARGET}, mingw-w64)"),
        }
    }

    /// The built library of `model_identifier` under `target` (the cargo target directory).
    pub fn library(self, target: &Path, model_identifier: &str) -> PathBuf {
        match self {
            Build::Portable => {
                target.join(PORTABLE_TARGET).join(CROSS_PROFILE).join(format!("lib{model_identifier}.so"))
            }
            Build::Host => target.join("release").join(format!("lib{model_identifier}.so")),
            Build::Windows => target.join(WINDOWS_TARGET).join(CROSS_PROFILE).join(format!("{model_identifier}.dll")),
        }
    }

    /// Whether this machine has the tools for this build; `Err` says what is missing.
    pub fn available(self) -> Result<(), String> {
        match self {
            Build::Host => Ok(()),
            Build::Portable => {
                if !runs("cargo-zigbuild", &["--version"]) {
                    return Err("cargo-zigbuild not found (pip install cargo-zigbuild ziglang)".into());
                }
                // cargo-zigbuild's own search order: $ZIG, zig on PATH, python3 -m ziglang
                let zig = std::env::var_os("ZIG").is_some_and(|z| Path::new(&z).exists())
                    || runs("zig", &["version"])
                    || runs("python3", &["-m", "ziglang", "version"]);
                if zig {
                    Ok(())
                } else {
                    Err("zig not found (pip install ziglang)".into())
                }
            }
            Build::Windows => {
                let std_there = Command::new(rustc())
                    .args(["--print", "target-libdir", "--target", WINDOWS_TARGET])
                    .output()
                    .ok()
                    .filter(|o| o.status.success())
                    .and_then(|o| std::fs::read_dir(String::from_utf8_lossy(&o.stdout).trim()).ok())
                    .is_some_and(|mut d| {
                        d.any(|e| e.is_ok_and(|e| e.file_name().to_string_lossy().starts_with("libstd-")))
                    });
                if !std_there {
                    return Err(format!(
                        "Rust target {WINDOWS_TARGET} not installed (rustup target add {WINDOWS_TARGET})"
                    ));
                }
                let linker = std::env::var("CARGO_TARGET_X86_64_PC_WINDOWS_GNU_LINKER").unwrap_or(MINGW_LINKER.into());
                if runs(&linker, &["--version"]) {
                    Ok(())
                } else {
                    Err(format!("linker {linker} not found (Debian: apt-get install gcc-mingw-w64-x86-64)"))
                }
            }
        }
    }

    /// `cargo build` (or `cargo zigbuild`) of the library targets of `packages` in `root`.
    pub fn build(self, root: &Path, packages: &[&str]) -> anyhow::Result<()> {
        let mut cmd = Command::new(cargo());
        match self {
            Build::Host => cmd.args(["build", "--release"]),
            Build::Portable => cmd
                .args(["zigbuild", "--profile", CROSS_PROFILE, "--target"])
                .arg(format!("{PORTABLE_TARGET}.{PORTABLE_GLIBC}")),
            Build::Windows => cmd.args(["build", "--profile", CROSS_PROFILE, "--target", WINDOWS_TARGET]),
        };
        cmd.arg("--lib").current_dir(root);
        for p in packages {
            cmd.args(["-p", p]);
        }
        let status = cmd.status().with_context(|| format!("running {cmd:?}"))?;
        if !status.success() {
            bail!("{} build failed ({cmd:?})", self.describe());
        }
        Ok(())
    }
}

pub fn cargo() -> String {
    std::env::var("CARGO").unwrap_or_else(|_| "cargo".into())
}

fn rustc() -> String {
    std::env::var("RUSTC").unwrap_or_else(|_| "rustc".into())
}

/// Whether `program args` starts and exits with status 0 (its output discarded).
fn runs(program: &str, args: &[&str]) -> bool {
    Command::new(program)
        .args(args)
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success())
}
