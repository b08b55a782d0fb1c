//! The FMI 2.0 Co-Simulation export machinery, written once for every FMU of the workspace.
//!
//! A model declares its variables once ([`declare`], [`FmuModel::declare`]) and implements its
//! behaviour ([`FmuModel`]); everything else is here. Three layers: the `extern "C"` shims
//! emitted by [`export_fmi2!`] (one line each), the pointer-checking layer [`abi`] (NULL checks,
//! slices, state table, `catch_unwind`, status), and the checked operations of one
//! [`instance`] over the expanded declarations ([`table`]). [`description`] generates
//! modelDescription.xml, documentation/index.html and the README table from the same table;
//! [`package`] zips the `.fmu`. No global mutable state: everything lives in the instance, but for
//! the variable table and GUID, built once per process and read-only after ([`Shared`]).
pub mod abi;
pub mod bytes;
pub mod declare;
pub mod derivatives;
pub mod description;
pub mod instance;
pub mod logging;
pub mod model;
pub mod package;
pub mod state;
pub(crate) mod table;
#[cfg(test)]
mod testing;
pub mod types;
pub mod variable;

pub use bytes::{ByteReader, ByteWriter};
pub use declare::{Access, At, Declaration, Declarations};
pub use derivatives::{Capabilities, DerivativeMode};
pub use logging::Category;
pub use model::{Context, EnumType, FmuError, FmuModel, ModelInfo, StepOutcome};
pub use table::Shared;
pub use variable::{Causality, Initial, Variability};
