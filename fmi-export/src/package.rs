//! Writing the `.fmu` archive: modelDescription.xml, one binary per platform
//! (binaries/linux64/<id>.so, binaries/win64/<id>.dll), documentation/index.html, reproducibly (entries sorted by name, fixed 1980-01-01 timestamps,
//! fixed permissions, deflate at a fixed level: same inputs, same bytes).
use std::io::Write;
use std::path::Path;

/// A platform an FMU binary is built for (FMI 2.0 sec. 2.3: `binaries/<platform>/`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Platform {
    /// x86_64 Linux, `binaries/linux64/<id>.so`.
    Linux64,
    /// x86_64 Windows, `binaries/win64/<id>.dll`.
    Win64,
}

impl Platform {
    /// The archive path of the binary of `model_identifier` for this platform.
    pub fn archive_path(self, model_identifier: &str) -> String {
        match self {
            Platform::Linux64 => format!("binaries/linux64/{model_identifier}.so"),
            Platform::Win64 => format!("binaries/win64/{model_identifier}.dll"),
        }
    }
}

/// One built shared library and the platform it runs on.
pub struct Binary<'a> {
    pub platform: Platform,
    pub path: &'a Path,
}

/// The files of one FMU archive.
pub struct FmuFiles<'a> {
    pub model_identifier: &'a str,
    pub model_description: &'a str,
    pub documentation_html: &'a str,
    /// The built shared libraries, at most one per platform.
    pub binaries: &'a [Binary<'a>],
}

/// modelDescription.xml and documentation/index.html read from a built FMU library (its
/// exported `hydroarm_fmi_artifact`, see [`crate::abi::artifact`]): the text comes from the very
/// binary that is packaged, so it cannot drift from the C ABI.
pub fn artifacts_from_library(so: &Path) -> Result<(String, String), String> {
    type Artifact = unsafe extern "C" fn(std::ffi::c_int, *mut std::ffi::c_char, usize) -> usize;
    // SAFETY: loading a library of this workspace, built by `export_fmi2!`; its initialisers are
    // Rust's (none run user code). The symbol has the `Artifact` signature (same macro).
    let lib = unsafe { libloading::Library::new(so) }.map_err(|e| format!("{}: {e}", so.display()))?;
    let f: libloading::Symbol<Artifact> = unsafe { lib.get(b"hydroarm_fmi_artifact\0") }
        .map_err(|e| format!("{}: no hydroarm_fmi_artifact ({e}): not built with export_fmi2!", so.display()))?;
    let read = |kind| -> Result<String, String> {
        // SAFETY: NULL buffer with len 0 only returns the length; then a buffer of len + 1.
        let n = unsafe { f(kind, std::ptr::null_mut(), 0) };
        let mut buf = vec![0u8; n + 1];
        unsafe { f(kind, buf.as_mut_ptr() as *mut std::ffi::c_char, buf.len()) };
        buf.truncate(n);
        let s = String::from_utf8(buf).map_err(|e| e.to_string())?;
        match s.strip_prefix("ERROR: ") {
            Some(e) => Err(e.to_string()),
            None => Ok(s),
        }
    };
    Ok((read(0)?, read(1)?))
}

/// The archive as bytes.
pub fn fmu_bytes(f: &FmuFiles) -> std::io::Result<Vec<u8>> {
    let libraries = f.binaries.iter().map(|b| std::fs::read(b.path)).collect::<std::io::Result<Vec<_>>>()?;
    let mut entries: Vec<(String, &[u8], u32)> = vec![
        ("modelDescription.xml".into(), f.model_description.as_bytes(), 0o644),
        ("documentation/index.html".into(), f.documentation_html.as_bytes(), 0o644),
    ];
    for (b, bytes) in f.binaries.iter().zip(&libraries) {
        let name = b.platform.archive_path(f.model_identifier);
        if entries.iter().any(|(n, _, _)| *n == name) {
            return Err(std::io::Error::new(std::io::ErrorKind::InvalidInput, format!("two binaries for {name}")));
        }
        entries.push((name, bytes, 0o755));
    }
    entries.sort_by(|a, b| a.0.cmp(&b.0));
    let mut buf = std::io::Cursor::new(Vec::new());
    {
        let mut z = zip::ZipWriter::new(&mut buf);
        let opts = zip::write::SimpleFileOptions::default()
            .compression_method(zip::CompressionMethod::Deflated)
            .compression_level(Some(6))
            .last_modified_time(zip::DateTime::default());
        for (name, data, mode) in entries {
            z.start_file(name, opts.unix_permissions(mode)).map_err(std::io::Error::other)?;
            z.write_all(data)?;
        }
        z.finish().map_err(std::io::Error::other)?;
    }
    Ok(buf.into_inner())
}

/// Write `<out_dir>/<model_identifier>.fmu`; returns its path.
pub fn write_fmu(out_dir: &Path, f: &FmuFiles) -> std::io::Result<std::path::PathBuf> {
    std::fs::create_dir_all(out_dir)?;
    let path = out_dir.join(format!("{}.fmu", f.model_identifier));
    std::fs::write(&path, fmu_bytes(f)?)?;
    Ok(path)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn archive_is_reproducible_and_sorted() {
        let dir = std::env::temp_dir().join(format!("hydroarm_pkg_test_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let so = dir.join("libx.so");
        std::fs::write(&so, b"\x7fELF fake library").unwrap();
        let dll = dir.join("x.dll");
        std::fs::write(&dll, b"MZ fake library").unwrap();
        let binaries =
            [Binary { platform: Platform::Win64, path: &dll }, Binary { platform: Platform::Linux64, path: &so }];
        let files = FmuFiles {
            model_identifier: "x",
            model_description: "<a/>",
            documentation_html: "<html/>",
            binaries: &binaries,
        };
        let a = fmu_bytes(&files).unwrap();
        std::thread::sleep(std::time::Duration::from_millis(1100));
        let b = fmu_bytes(&files).unwrap();
        assert_eq!(a, b);
        let mut z = zip::ZipArchive::new(std::io::Cursor::new(a)).unwrap();
        let names: Vec<String> = (0..z.len()).map(|i| z.by_index(i).unwrap().name().to_string()).collect();
        assert_eq!(
            names,
            ["binaries/linux64/x.so", "binaries/win64/x.dll", "documentation/index.html", "modelDescription.xml"]
        );
        let mut s = String::new();
        std::io::Read::read_to_string(&mut z.by_name("modelDescription.xml").unwrap(), &mut s).unwrap();
        assert_eq!(s, "<a/>");
        let twice =
            [Binary { platform: Platform::Linux64, path: &so }, Binary { platform: Platform::Linux64, path: &so }];
        assert!(fmu_bytes(&FmuFiles { binaries: &twice, ..files }).is_err(), "two linux64 binaries accepted");
        std::fs::remove_dir_all(&dir).ok();
    }
}
