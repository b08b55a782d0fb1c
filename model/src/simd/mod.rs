//! The vectorised building blocks of the hot paths (the plant's forward dynamics and friction,
//! the controller's evaluation), kept apart from the mathematics that uses them:
//!
//! - [`Pair`]: two f64 lanes operated on together (one SSE2 register on x86-64);
//! - [`sin_cos`]: sin and cos of all joint angles in one vectorised loop (fdlibm's kernels);
//! - [`exp`], [`tanh`]: branch-free, vectorisable when applied in a loop;
//! - [`all_finite`], [`all_finite_and_within`]: whole vectors checked in one test.
//!
//! Each is tested against its plain counterpart (libm, `is_finite`, element-wise arithmetic);
//! the readable references of the algorithms that use them do not use this module.

mod elementary;
mod finite;
mod pair;
mod trig;

pub use elementary::{exp, tanh};
pub use finite::{all_finite, all_finite_and_within};
pub use pair::Pair;
pub use trig::{sin_cos, sin_cos_after_first};
