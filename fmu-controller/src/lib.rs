//! The controller FMU. STUB.
