//! The plant FMU. STUB.
