//! Controllers (owner: control). STUB.
