//! The host side of FMI 2.0 Co-Simulation: what a master (and a test) needs to drive an FMU
//! through its C ABI, over the C types of `hydroarm_fmi_export::types` (no binding generator).
//!
//! - [`Fmi2Functions`]: the 34 functions of the standard, from a shared library (`dlsym`) or
//!   from an FMU crate linked into the binary ([`static_functions!`]);
//! - [`ModelDescription`]: the parts of modelDescription.xml a host uses (GUID, model
//!   identifier, variables by name);
//! - [`Fmu`]: a `.fmu` archive unpacked into a temporary directory and its library loaded
//!   ([`Fmu::open`]), or a linked FMU crate ([`Fmu::from_static`]);
//! - [`Instance`]: one instance, every call a safe method returning the raw status, messages
//!   recorded ([`Message`]), freed on drop; [`FmuState`] likewise.
pub mod description;
mod error;
mod fmu;
pub mod functions;
mod instance;
mod log;

pub use description::{BaseType, Causality, ModelDescription, ScalarVariable, Variability};
pub use error::{status_name, Error};
pub use fmu::Fmu;
pub use functions::Fmi2Functions;
pub use instance::{FmuState, GetValue, Instance, SetValue};
pub use log::{allocate_memory, as_callback_logger, free_memory, FixedLogger, Message};
