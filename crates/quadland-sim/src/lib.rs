//! # quadland-sim
//!
//! The simulator around `quadland-core`: the vehicle ([`plant`], eq. 1–2) and the heaving
//! platform ([`platform`], eq. 3 or a JONSWAP ship heave) and the sensors ([`sensors`]:
//! relative distance and vertical acceleration, §VI-D). Everything is `f64`, every
//! parameter struct is serde data with documented defaults and a `validate()`, and every
//! random draw is seeded: a run is reproducible from (scenario, seed).
#![forbid(unsafe_code)]
#![deny(missing_docs)]

pub mod error;
pub mod plant;
pub mod platform;
pub mod sensors;

pub use error::{Result, SimError};
pub use plant::{Contact, Plant, PlantParams, PlantState};
pub use platform::{Platform, PlatformSpec, Sinusoid};
pub use sensors::{SensorParams, SensorReading, Sensors};
