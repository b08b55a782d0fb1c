//! `hydroarm package` on a machine without zig and without mingw-w64 (both hidden from it):
//! `auto` falls back to the host build, linux64 only, and says so; `--win64 yes` and
//! `--linux portable` refuse instead of shipping less than asked.
mod common;
use std::process::Command;

/// `hydroarm package --only hydroarm_oscillator` with cargo-zigbuild, zig and the mingw-w64
/// linker out of reach: PATH without the folders that hold cargo-zigbuild or zig, no `$ZIG`,
/// and a linker for the Windows target that does not exist.
fn package_without_cross_tools(extra: &[&str], out: &std::path::Path) -> std::process::Output {
    let path = std::env::var_os("PATH").unwrap_or_default();
    let kept: Vec<_> = std::env::split_paths(&path)
        .filter(|d| !d.join("cargo-zigbuild").exists() && !d.join("zig").exists() && !d.join("python-zig").exists())
        .collect();
    let mut cmd: Command = common::bin();
    cmd.args(["package", "--only", "hydroarm_oscillator", "--out"])
        .arg(out)
        .args(extra)
        .env("PATH", std::env::join_paths(kept).unwrap())
        .env_remove("ZIG")
        .env("CARGO_TARGET_X86_64_PC_WINDOWS_GNU_LINKER", "/nonexistent/x86_64-w64-mingw32-gcc");
    cmd.output().expect("run hydroarm package")
}

#[test]
fn without_cross_tools_auto_packages_the_host_build_and_says_so() {
    let out = common::tmp("package_host");
    let r = package_without_cross_tools(&[], &out);
    let stdout = String::from_utf8_lossy(&r.stdout);
    assert!(r.status.success(), "{stdout}\n{}", String::from_utf8_lossy(&r.stderr));
    assert!(stdout.contains("platforms: linux64 (host build"), "{stdout}");
    assert!(stdout.contains("note: no win64 DLLs") && stdout.contains("note: linux64 is the host build"), "{stdout}");
    let z = zip::ZipArchive::new(std::fs::File::open(out.join("hydroarm_oscillator.fmu")).unwrap()).unwrap();
    let binaries: Vec<&str> = z.file_names().filter(|n| n.starts_with("binaries/")).collect();
    assert_eq!(binaries, ["binaries/linux64/hydroarm_oscillator.so"]);
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn a_required_platform_without_its_tools_is_an_error() {
    let out = common::tmp("package_required");
    for flag in ["--win64=yes", "--linux=portable"] {
        let r = package_without_cross_tools(&[flag], &out);
        let stderr = String::from_utf8_lossy(&r.stderr);
        assert!(!r.status.success(), "{flag} succeeded without its tools");
        let named = flag.replace('=', " ");
        assert!(stderr.contains(&named), "{flag}: the error does not say which flag failed: {stderr}");
        assert!(!out.join("hydroarm_oscillator.fmu").exists(), "{flag}: an FMU was written anyway");
    }
    let _ = std::fs::remove_dir_all(&out);
}
