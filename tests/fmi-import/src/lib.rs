//! Importer-side tests of the packaged FMUs live in `tests/import.rs`, the checks against the
//! standard's header in `tests/signatures.rs` (this crate has no library code). Not a workspace
//! member (it needs libclang): tests/run.sh runs it.
