//! `Fmu::open` on a real archive: the example oscillator's shared library, built and packaged
//! by this test as `hydroarm package` does, unpacked into a temporary directory, its functions
//! found by `dlsym`; the directory is gone once the last user is.
use hydroarm_fmi_export::package::{artifacts_from_library, fmu_bytes, Binary, FmuFiles, Platform};
use hydroarm_fmi_export::types::*;
use hydroarm_fmi_host::{Error, Fmu};
use std::path::{Path, PathBuf};
use std::process::Command;

/// `<tmp>/hydroarm_oscillator.fmu`, from the cdylib `cargo build` makes in this test's profile.
fn package_oscillator(tmp: &Path) -> PathBuf {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).parent().unwrap();
    let release = !cfg!(debug_assertions);
    let mut build = Command::new(std::env::var("CARGO").unwrap_or_else(|_| "cargo".into()));
    build.args(["build", "--lib", "-p", "hydroarm-fmu-oscillator"]).current_dir(root);
    if release {
        build.arg("--release");
    }
    assert!(build.status().expect("run cargo build").success(), "cargo build of the oscillator");
    // target/<profile>/deps/<this test> -> target/<profile>
    let exe = std::env::current_exe().unwrap();
    let profile_dir = exe.parent().and_then(Path::parent).unwrap();
    let so = profile_dir.join(format!("libhydroarm_oscillator.{}", std::env::consts::DLL_EXTENSION));
    let (xml, html) = artifacts_from_library(&so).unwrap();
    let bytes = fmu_bytes(&FmuFiles {
        model_identifier: "hydroarm_oscillator",
        model_description: &xml,
        documentation_html: &html,
        binaries: &[Binary { platform: Platform::Linux64, path: &so }],
    })
    .unwrap();
    let path = tmp.join("hydroarm_oscillator.fmu");
    std::fs::write(&path, bytes).unwrap();
    path
}

#[test]
fn an_archive_is_unpacked_loaded_and_removed() {
    let tmp = tempfile::tempdir().unwrap();
    let path = package_oscillator(tmp.path());
    let fmu = Fmu::open(&path).unwrap();
    let dir = fmu.directory().unwrap().to_path_buf();
    assert!(dir.join("modelDescription.xml").is_file() && dir.join("binaries/linux64").is_dir());
    let (a, b) = (fmu.instantiate("a", false).unwrap(), fmu.instantiate("b", false).unwrap());
    drop(fmu); // the instances keep the library and the directory
    for f in [&a, &b] {
        f.initialize(0.0, None).unwrap();
    }
    a.set("F", 0.5).unwrap();
    for _ in 0..100 {
        assert_eq!(a.step(0.01), fmi2OK);
        assert_eq!(b.step(0.01), fmi2OK);
    }
    let (xa, xb) = (a.get::<f64>("x").unwrap(), b.get::<f64>("x").unwrap());
    assert_ne!(xa, xb, "the force on a only must move a only");
    // b is the free damped oscillator (x0 = 1, w0 = 2, zeta = 0.1), RK4 at 1 ms sub-steps
    let (w0, z, t) = (2.0f64, 0.1f64, 1.0f64);
    let wd = w0 * (1.0 - z * z).sqrt();
    let xe = (-z * w0 * t).exp() * ((wd * t).cos() + z * w0 / wd * (wd * t).sin());
    assert!((xb - xe).abs() < 1e-9, "x {xb} vs {xe}");
    assert!(dir.exists());
    drop(a);
    assert!(dir.exists(), "b still uses the library");
    drop(b);
    assert!(!dir.exists(), "{} left behind", dir.display());
}

#[test]
fn what_is_not_an_fmu_is_an_error_naming_it() {
    let tmp = tempfile::tempdir().unwrap();
    let not_zip = tmp.path().join("a.fmu");
    std::fs::write(&not_zip, b"not a zip").unwrap();
    let e = Fmu::open(&not_zip).err().unwrap();
    assert!(matches!(e, Error::Archive(_)) && e.to_string().contains("a.fmu"), "{e}");
    // a zip without the binary its description names
    let no_binary = tmp.path().join("b.fmu");
    {
        use std::io::Write;
        let mut z = zip::ZipWriter::new(std::fs::File::create(&no_binary).unwrap());
        z.start_file("modelDescription.xml", zip::write::SimpleFileOptions::default()).unwrap();
        z.write_all(
            br#"<fmiModelDescription fmiVersion="2.0" modelName="b" guid="{1}"><CoSimulation modelIdentifier="b"/><ModelVariables/></fmiModelDescription>"#,
        )
        .unwrap();
        z.finish().unwrap();
    }
    let e = Fmu::open(&no_binary).err().unwrap();
    assert!(matches!(e, Error::Library(_)) && e.to_string().contains("linux64/b.so"), "{e}");
    assert!(Fmu::open(&tmp.path().join("missing.fmu")).is_err());
}
