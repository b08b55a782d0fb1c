//! Readable references of the fast dynamics, written for clarity, not speed; the fast paths
//! are tested against them.
//!
//! - [`aba`], [`rnea`], [`crba`]: Featherstone's articulated-body, recursive Newton-Euler and
//!   composite-rigid-body algorithms with 6x6 spatial matrices ([`spatial`]), generic over the
//!   scalar (any nalgebra `RealField`, e.g. dual numbers for derivatives);
//! - [`lagrange`]: the paper's own formulation (Sec. 3, Eqs. 9-15), f64, O(n^4).

pub mod aba;
pub mod crba;
pub mod lagrange;
pub mod rnea;
pub mod spatial;
