//! The FMI 2.0 Co-Simulation export machinery, written once for every FMU of the workspace.
//!
//! Three layers: the `extern "C"` shims emitted by [`export_fmi2!`] (one line each), the
//! pointer-checking layer [`abi`] (NULL checks, slices, state table, `catch_unwind`, status),
//! and the safe [`FmuModel`] trait a model implements (variable table + get/set by value
//! reference + step + state serialization). [`description`] generates modelDescription.xml and
//! documentation/index.html from the same variable table; [`package`] zips the `.fmu`.
//! No global state: everything lives in the instance.
pub mod abi;
pub mod bytes;
pub mod description;
mod finite;
pub mod instance;
mod kept;
pub mod logging;
pub mod model;
pub mod package;
pub mod state;
#[cfg(any(test, feature = "testing"))]
pub mod testing;
pub mod types;
pub mod variable;
mod vr_table;

pub use bytes::{ByteReader, ByteWriter};
pub use logging::Category;
pub use model::{Context, EnumType, FmuError, FmuModel, ModelInfo, StepOutcome};
pub use variable::{joint_reals, real_array, Causality, Initial, Variability, Variable};
