//! **The supervisor: the three stages as one loop.**
//!
//! The [`Lander`] owns the modes (hover-and-estimate → landing → touchdown → off, and
//! abort/go-around), decides when a landing may start (the trigger of §VI-D,
//! [`TriggerConfig`]), watches the filter's consistency ([`NisMonitor`]) and reports every
//! change with its [`Reason`]. Its whole configuration is one [`LanderConfig`].

mod config;
mod estimator;
mod lander;
mod landing_window;
mod modes;
mod nis_monitor;
mod trigger;

pub use config::*;
pub use lander::*;
pub use landing_window::*;
pub use modes::{
    Command, Diagnostics, HoverInitFailure, LanderError, LandingRecord, Mode, ModeChange, Reason,
    Waiting,
};
pub use nis_monitor::*;
pub use trigger::*;
