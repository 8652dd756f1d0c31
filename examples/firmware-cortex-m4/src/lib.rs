//! The scenario run by the Cortex-M4F firmware and by its host twin: the same code, in
//! `f32`, on both sides (see README.md).
//!
//! Everything here is panic-free by construction (no indexing that can fail, no unwrap,
//! no `core::fmt`): the firmware's link-time proof (README.md) covers it as well as the
//! core.
#![no_std]
#![forbid(unsafe_code)]
#![deny(
    missing_docs,
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    clippy::indexing_slicing
)]

pub mod plant;
pub mod report;
pub mod scenario;
