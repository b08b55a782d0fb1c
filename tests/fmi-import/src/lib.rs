//! Importer-side tests of the packaged FMUs live in `tests/import.rs` (this crate has no library
//! code). They read `dist/*.fmu` (or `$HYDROARM_DIST/*.fmu`): `tests/run.sh` packages first.
