//! One FMU ready to instantiate: its function table and its model description, and whatever
//! keeps the functions valid (the loaded library, the directory the archive was unpacked to).
use crate::description::ModelDescription;
use crate::{Error, Fmi2Functions};
use std::ffi::CString;
use std::path::Path;
use std::sync::Arc;

/// The `binaries/<platform>` folder of this host (FMI 2.0, section 2.3).
const PLATFORM: &str = if cfg!(target_os = "windows") {
    "win64"
} else if cfg!(target_os = "macos") {
    "darwin64"
} else {
    "linux64"
};

/// A loaded FMU, shared by its instances (cloning is cheap). The library is unloaded and the
/// unpacked directory removed when the last clone and the last instance are gone.
#[derive(Clone)]
pub struct Fmu(Arc<Loaded>);

struct Loaded {
    functions: Fmi2Functions,
    description: ModelDescription,
    /// `fmuResourceLocation` for fmi2Instantiate (a file URI), if the FMU has a directory.
    resource_location: Option<CString>,
    // Dropped in this order: the library before the directory it was loaded from.
    _library: Option<libloading::Library>,
    directory: Option<tempfile::TempDir>,
}

/// `file://` URI of an absolute path, bytes outside the unreserved set percent-encoded.
fn file_uri(path: &Path) -> CString {
    let mut uri = String::from("file://");
    for &b in path.to_string_lossy().as_bytes() {
        if b.is_ascii_alphanumeric() || b"/-._~".contains(&b) {
            uri.push(b as char);
        } else {
            uri.push_str(&format!("%{b:02X}"));
        }
    }
    CString::new(uri).expect("a path has no NUL byte")
}

impl Fmu {
    /// Unpack the `.fmu` archive at `path` into a fresh temporary directory, parse its
    /// modelDescription.xml and load `binaries/<platform>/<modelIdentifier>.<so|dylib|dll>`.
    pub fn open(path: &Path) -> Result<Fmu, Error> {
        let at = |m: String| Error::Archive(format!("{}: {m}", path.display()));
        let file = std::fs::File::open(path).map_err(|e| at(e.to_string()))?;
        let mut zip = zip::ZipArchive::new(file).map_err(|e| at(format!("not a zip archive: {e}")))?;
        let directory = tempfile::Builder::new()
            .prefix("hydroarm-fmu-")
            .tempdir()
            .map_err(|e| at(format!("temporary directory: {e}")))?;
        zip.extract(directory.path()).map_err(|e| at(format!("unzip: {e}")))?;
        let xml = std::fs::read_to_string(directory.path().join("modelDescription.xml"))
            .map_err(|e| at(format!("modelDescription.xml: {e}")))?;
        let description =
            ModelDescription::parse(&xml).map_err(|e| Error::Description(format!("{}: {e}", path.display())))?;
        let id = description.model_identifier()?;
        let library_path =
            directory.path().join("binaries").join(PLATFORM).join(format!("{id}.{}", std::env::consts::DLL_EXTENSION));
        // SAFETY: loading a library runs its initialisers: opening an FMU trusts its binary,
        // as every FMI host does.
        let library = unsafe { libloading::Library::new(&library_path) }
            .map_err(|e| Error::Library(format!("{}: {e}", library_path.display())))?;
        // SAFETY: an FMI 2.0 binary exports its fmi2* functions with the standard's signatures.
        let functions = unsafe { Fmi2Functions::from_library(&library) }
            .map_err(|e| Error::Library(format!("{}: {e}", library_path.display())))?;
        Ok(Fmu(Arc::new(Loaded {
            functions,
            description,
            resource_location: Some(file_uri(&directory.path().join("resources"))),
            _library: Some(library),
            directory: Some(directory),
        })))
    }

    /// An FMU crate linked into this binary: its functions (see [`crate::static_functions!`])
    /// and the text of its modelDescription.xml.
    pub fn from_static(functions: Fmi2Functions, model_description_xml: &str) -> Result<Fmu, Error> {
        Ok(Fmu(Arc::new(Loaded {
            functions,
            description: ModelDescription::parse(model_description_xml)?,
            resource_location: None,
            _library: None,
            directory: None,
        })))
    }

    pub fn description(&self) -> &ModelDescription {
        &self.0.description
    }

    pub fn functions(&self) -> &Fmi2Functions {
        &self.0.functions
    }

    pub(crate) fn resource_location(&self) -> Option<&CString> {
        self.0.resource_location.as_ref()
    }

    /// The directory the archive was unpacked to (removed with the last clone and instance);
    /// None for a linked FMU crate.
    pub fn directory(&self) -> Option<&Path> {
        self.0.directory.as_ref().map(|d| d.path())
    }

    /// The value reference of the variable `name`. Panics if there is none: for the fixed
    /// names of a test or a master; [`ModelDescription::find`] returns the error instead.
    pub fn vr(&self, name: &str) -> u32 {
        match self.description().find(name) {
            Ok(v) => v.value_reference,
            Err(e) => panic!("{e}"),
        }
    }

    /// The value references of `base[1]` .. `base[N]` (panics as [`Fmu::vr`]).
    pub fn vrs<const N: usize>(&self, base: &str) -> [u32; N] {
        core::array::from_fn(|i| self.vr(&format!("{base}[{}]", i + 1)))
    }
}
