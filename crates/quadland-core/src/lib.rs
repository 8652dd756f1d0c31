//! # quadland-core
//!
//! The control structure of *Fast, safe and precise landing of a quadrotor on an
//! oscillating platform* as `no_std`, heap-free Rust on fixed-size nalgebra types:
//!
//! ```text
//! measurements (relative distance y = z - z_d, maybe missing; vertical acceleration)
//!   -> motion estimation (UKF, §V)        -> MotionEstimate {z, z_dot, zd, zd_dot, zd_ddot}
//!   -> trajectory generation (§IV)        -> Reference {z, z_dot, z_ddot, phase}
//!   -> tracking control (ARC, §III)       -> thrust command u
//! ```
//!
//! Every algorithm is generic over the scalar type ([`Real`]: `f32` for firmware, `f64` for
//! hosts). Nothing allocates and nothing panics: every failure is a typed error.
//!
//! ## Feature flags
//! - `std` (default): links `std`; turn it off (`default-features = false`) for firmware.
//! - `serde`: `Serialize`/`Deserialize` for configuration and output structs.
#![no_std]
#![forbid(unsafe_code)]
#![deny(missing_docs)]
#![cfg_attr(
    not(test),
    deny(
        clippy::unwrap_used,
        clippy::expect_used,
        clippy::panic,
        clippy::indexing_slicing,
        clippy::unreachable
    )
)]

#[cfg(feature = "std")]
extern crate std;

pub mod arc;
pub mod consistency;
pub mod error;
pub mod estimate;
pub mod generator;
pub mod hover_init;
pub mod hover_observer;
pub mod lander;
pub mod lander_config;
pub mod nis_monitor;
pub mod platform;
pub mod platform_model;
pub mod reference;
pub mod scalar;
pub mod ukf;

pub use error::{ConfigError, InputError};
pub use platform::{PlatformMotion, PlatformState};
pub use reference::{Phase, Reference};
pub use scalar::Real;
