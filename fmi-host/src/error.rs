//! The host's errors: reading the archive and its description, loading the library, naming a
//! variable, and an FMI call that did not return fmi2OK or fmi2Warning.
use crate::log::Message;
use hydroarm_fmi_export::types::*;
use std::fmt;

/// The name of an `fmi2Status` value.
#[allow(non_upper_case_globals)]
pub fn status_name(status: fmi2Status) -> &'static str {
    match status {
        fmi2OK => "fmi2OK",
        fmi2Warning => "fmi2Warning",
        fmi2Discard => "fmi2Discard",
        fmi2Error => "fmi2Error",
        fmi2Fatal => "fmi2Fatal",
        fmi2Pending => "fmi2Pending",
        _ => "an invalid fmi2Status",
    }
}

#[derive(Debug)]
pub enum Error {
    /// Reading or unpacking the `.fmu` archive.
    Archive(String),
    /// `modelDescription.xml` missing or not what FMI 2.0 says.
    Description(String),
    /// `dlopen` or `dlsym` of the FMU's shared library.
    Library(String),
    /// What the host cannot pass: an unknown variable name, a variable of another type, a
    /// string with a NUL byte.
    Argument(String),
    /// `fmi2Instantiate` returned NULL; the messages the FMU logged meanwhile.
    Instantiate { instance: String, log: Vec<Message> },
    /// An FMI call returned `status` (neither fmi2OK nor fmi2Warning); `message` is the last
    /// error the instance logged, if any.
    Status { instance: String, call: &'static str, status: fmi2Status, message: Option<String> },
}

impl Error {
    /// The status of a failed FMI call.
    pub fn status(&self) -> Option<fmi2Status> {
        match self {
            Error::Status { status, .. } => Some(*status),
            _ => None,
        }
    }
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Error::Archive(m) | Error::Description(m) | Error::Library(m) | Error::Argument(m) => f.write_str(m),
            Error::Instantiate { instance, log } => {
                write!(f, "{instance}: fmi2Instantiate returned NULL")?;
                for m in log {
                    write!(f, "; {}", m.message)?;
                }
                Ok(())
            }
            Error::Status { instance, call, status, message } => {
                write!(f, "{instance}: {call} returned {}", status_name(*status))?;
                match message {
                    Some(m) => write!(f, ": {m}"),
                    None => Ok(()),
                }
            }
        }
    }
}

impl std::error::Error for Error {}
