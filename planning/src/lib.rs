//! Planning (owner: planning). STUB.
