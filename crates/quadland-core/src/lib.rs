//! # quadland-core
//!
//! The control structure of *Fast, safe and precise landing of a quadrotor on an
//! oscillating platform* as `no_std`, heap-free Rust on fixed-size nalgebra types. One
//! control period runs the pipeline, one module per stage:
//!
//! ```text
//! measurements (relative distance y = z - z_d, maybe missing; vertical acceleration)
//!   -> estimation  (UKF, §V)          -> MotionEstimate {z, ż, z_d, ż_d, z̈_d, accel bias, σ's}
//!   -> reference   (generator, §IV)   -> Reference {z_r, ż_r, z̈_r, phase}
//!   -> control     (ARC, §III)        -> thrust command u
//!   supervisor: the modes that run the three as one loop (hover-and-estimate, landing,
//!   touchdown, off, abort/go-around) and the trigger that decides when a landing may start
//! ```
//!
//! | stage | module | the main types |
//! |---|---|---|
//! | 1. motion estimation (§V) | [`estimation`] | [`PlatformUkf`], [`MotionEstimate`], [`HoverInitializer`], [`HoverObserver`] |
//! | 2. landing reference (§IV) | [`reference`](mod@reference) | [`TrajectoryGenerator`], [`GeneratorConfig`], [`Reference`], [`Phase`] |
//! | 3. tracking control (§III) | [`control`] | [`ArcController`], [`ArcConfig`] |
//! | the loop | [`supervisor`] | [`Lander`], [`LanderConfig`], [`Command`], [`Diagnostics`], [`Mode`], [`Reason`] |
//!
//! Every type is also re-exported at the crate root. Every algorithm is generic over the
//! scalar type ([`Real`]: `f32` for firmware, `f64` for hosts). Nothing allocates and
//! nothing panics: every failure is a typed error, and an input error changes nothing.
//!
//! ## The loop, as firmware runs it
//!
//! ```
//! use quadland_core::{Lander, LanderConfig, Mode};
//!
//! let mut lander = Lander::<f32>::new(LanderConfig::default())?;
//! lander.request_landing(); // starts once the trigger passes (§VI-D)
//! let dt = 0.01; // 100 Hz control
//! for k in 0..200 {
//!     let accel = 0.0; // vertical acceleration, gravity removed (m/s²)
//!     // relative distance at 50 Hz; `None` in periods without a sample
//!     let y = (k % 2 == 0).then_some(3.0);
//!     let cmd = lander.step(dt, accel, y)?;
//!     // apply cmd.thrust (N) to the motors; cmd.mode and cmd.change (with its reason)
//!     // say what the loop does; lander.diagnostics() has the estimate, the reference,
//!     // the innovation and why a request waits
//!     assert!(cmd.thrust.is_finite());
//!     assert_eq!(cmd.mode, Mode::Hover);
//! }
//! # Ok::<(), quadland_core::LanderError>(())
//! ```
//!
//! The stages can be used alone: [`PlatformUkf`] (§V), [`TrajectoryGenerator`] (§IV),
//! [`ArcController`] (§III).
//!
//! ## Feature flags
//! - `std` (default): links `std`; turn it off (`default-features = false`) for firmware.
//! - `serde`: `Serialize`/`Deserialize` for configuration and output structs.
//! - `small-code`: code size over speed, for flash-limited firmware (the Cortex-M4F example
//!   enables it). About twenty small helpers that would be inlined at several callers each
//!   stay out of line (each marked so where it is defined: inlined, each copy cost more
//!   text than the call), the root finder's search is one copy for every function, and the
//!   checks of a configuration that is a constant at the call are inlined so that they
//!   fold away. The same arithmetic; about 9 % more instructions a hover step.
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
mod trig;

pub use control::*;
pub use error::{ConfigError, InputError};
pub use estimation::*;
pub use reference::*;
pub use scalar::Real;
pub use supervisor::*;
