//! FMI export (owner: fmi). STUB.
