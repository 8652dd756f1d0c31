//! # quadland-sim
//!
//! The simulator around `quadland-core`: the vehicle ([`plant`], eq. 1–2), the heaving
//! platform ([`platform`], eq. 3 or a JONSWAP ship heave), the sensors ([`sensors`]:
//! relative distance and vertical acceleration, §VI-D) and MCAP logging ([`log`]); on top of
//! them the paper's experiments: [`scenario`] (TOML runs; files and `--set` both go through
//! the one override path, [`overrides`]), [`controller`] (the controllers behind one trait:
//! the proposed `Lander`, and in [`baseline`] the constant-divergence landing of Herissé et
//! al. 2012 and a PX4/ArduPilot-style constant-speed descent), [`simulate()`] (the closed
//! loop and its one recorder: trace, MCAP log and metrics), [`sweep()`] (the campaign around
//! a scenario: random seas, sensor faults, vehicle, control rate; outcome classes and the
//! deck-motion envelope) and [`figures`] (Figs. 3–6 and the campaign figure). The
//! `quadland` binary is the CLI over all of these.
//! Everything is `f64`, every parameter struct is serde data with documented defaults and a
//! `validate()`, and every random draw is seeded: a run is reproducible from
//! (scenario, seed).
//!
//! One open-loop period at the paper's 50 Hz, with motors off (free fall onto the
//! platform of eq. 20):
//!
//! ```
//! use quadland_sim::log::{LogMeta, Logger, SensorsMsg, TruthMsg};
//! use quadland_sim::plant::{Plant, PlantConfig};
//! use quadland_sim::platform::{Platform, PlatformSpec};
//! use quadland_sim::sensors::{SensorConfig, Sensors};
//!
//! # fn main() -> Result<(), quadland_sim::SimError> {
//! let seed = 1;
//! let platform = Platform::new(&PlatformSpec::paper_eq20(), seed)?;
//! let mut plant = Plant::new(PlantConfig { z0: 0.5, ..PlantConfig::default() })?;
//! let mut sensors = Sensors::new(&SensorConfig::default(), seed)?;
//! let path = std::env::temp_dir().join(format!("quadland-lib-doc-{}.mcap", std::process::id()));
//! let mut log = Logger::create(&path, &LogMeta::new("free-fall", seed))?;
//! let (dt, mut t) = (0.02, 0.0);
//! while t < 2.0 {
//!     let s = plant.state();
//!     let m = platform.motion(t);
//!     let reading = sensors.update(t, s.z - m.zd, plant.acceleration())?;
//!     log.write(&TruthMsg { t, z: s.z, z_dot: s.z_dot, zd: m.zd, zd_dot: m.zd_dot, contact: s.landed })?;
//!     log.write(&SensorsMsg { t, rel_distance: reading.rel_distance, accel: reading.accel })?;
//!     let u = 0.0; // the core's Lander would compute the thrust from `reading` here
//!     plant.step(dt, u, &platform, t)?;
//!     t += dt;
//! }
//! log.finish()?;
//! let touchdown = plant.touchdown().expect("fell onto the platform");
//! assert!(touchdown.rel_velocity < -2.0);
//! # std::fs::remove_file(&path)?;
//! # Ok(())
//! # }
//! ```
#![forbid(unsafe_code)]
#![deny(missing_docs)]

pub mod baseline;
pub mod controller;
pub mod error;
pub mod figures;
pub mod log;
pub mod log_live;
pub mod log_proto;
pub mod log_scene;
mod log_writer;
pub mod overrides;
pub mod plant;
pub mod platform;
pub mod scenario;
pub mod sensors;
pub mod simulate;
pub mod sweep;

pub use error::{Result, SimError};
pub use log::{LogFormat, LogMeta, LogOptions, Logger};
pub use overrides::OverrideError;
pub use plant::{Contact, Plant, PlantConfig, PlantState};
pub use platform::{Platform, PlatformSpec, Sinusoid};
pub use scenario::{Controller, Scenario, ScenarioError};
pub use sensors::{SensorConfig, SensorReading, Sensors};
pub use simulate::{
    MODE_NAMES, MODES, PHASE_NAMES, PHASES, SimResult, Summary, Trace, mode_code, phase_code,
    simulate, simulate_logged, simulate_with,
};
pub use sweep::{Envelope, Outcome, SweepConfig, SweepRow, sweep, sweep_range};
