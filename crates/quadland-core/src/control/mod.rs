//! **Stage 3 — tracking control (paper §III).**
//!
//! The adaptive robust controller ([`ArcController`], eqs. 5–11) turns the reference into a
//! thrust command u, adapting θ = m/k_G to the ground effect.

mod arc;

pub use arc::*;
