//! Writing the `.fmu` archive: modelDescription.xml, binaries/linux64/<id>.so,
//! documentation/index.html, reproducibly (entries sorted by name, fixed 1980-01-01 timestamps,
//! fixed permissions, deflate at a fixed level: same inputs, same bytes).
use std::io::Write;
use std::path::Path;

/// The files of one FMU archive.
pub struct FmuFiles<'a> {
    pub model_identifier: &'a str,
    pub model_description: &'a str,
    pub documentation_html: &'a str,
    /// The built shared library (target/release/lib<name>.so).
    pub shared_library: &'a Path,
}

/// The archive as bytes.
pub fn fmu_bytes(f: &FmuFiles) -> std::io::Result<Vec<u8>> {
    let so = std::fs::read(f.shared_library)?;
    let mut entries: Vec<(String, &[u8], u32)> = vec![
        ("modelDescription.xml".into(), f.model_description.as_bytes(), 0o644),
        (format!("binaries/linux64/{}.so", f.model_identifier), &so, 0o755),
        ("documentation/index.html".into(), f.documentation_html.as_bytes(), 0o644),
    ];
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
        let files = FmuFiles {
            model_identifier: "x",
            model_description: "<a/>",
            documentation_html: "<html/>",
            shared_library: &so,
        };
        let a = fmu_bytes(&files).unwrap();
        std::thread::sleep(std::time::Duration::from_millis(1100));
        let b = fmu_bytes(&files).unwrap();
        assert_eq!(a, b);
        let mut z = zip::ZipArchive::new(std::io::Cursor::new(a)).unwrap();
        let names: Vec<String> = (0..z.len()).map(|i| z.by_index(i).unwrap().name().to_string()).collect();
        assert_eq!(names, ["binaries/linux64/x.so", "documentation/index.html", "modelDescription.xml"]);
        let mut s = String::new();
        std::io::Read::read_to_string(&mut z.by_name("modelDescription.xml").unwrap(), &mut s).unwrap();
        assert_eq!(s, "<a/>");
        std::fs::remove_dir_all(&dir).ok();
    }
}
