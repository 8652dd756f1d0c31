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
//! ## The loop, as firmware runs it
//!
//! ```
//! use quadland_core::{Lander, Mode};
//! use quadland_core::LanderConfig;
//!
//! let mut lander = Lander::<f32>::new(LanderConfig::default())?;
//! lander.request_landing(); // waits until the estimate is consistent (§VI-D)
//! let dt = 0.01; // 100 Hz control
//! for k in 0..200 {
//!     let accel = 0.0; // vertical acceleration, gravity removed (m/s²)
//!     // relative distance at 50 Hz; `None` in periods without a sample
//!     let y = (k % 2 == 0).then_some(3.0);
//!     let cmd = lander.step(dt, accel, y)?;
//!     // apply cmd.thrust (N) to the motors; cmd.mode, cmd.change, cmd.waiting say why
//!     assert!(cmd.thrust.is_finite());
//!     assert_eq!(cmd.mode, Mode::Hover);
//! }
//! # Ok::<(), quadland_core::LanderError>(())
//! ```
//!
//! The pieces can be used alone: [`platform_model::PlatformUkf`] (§V),
//! [`generator::TrajectoryGenerator`] (§IV), [`arc::ArcController`] (§III).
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

pub mod control;
pub mod error;
pub mod estimation;
pub mod reference;
pub mod scalar;
pub mod supervisor;

pub use control::*;
pub use error::{ConfigError, InputError};
pub use estimation::*;
pub use reference::*;
pub use scalar::Real;
pub use supervisor::*;
