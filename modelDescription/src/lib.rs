//! modelDescription (owner: fmi). STUB.
