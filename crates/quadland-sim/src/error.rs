//! The simulator's error type.

use quadland_core::{ConfigError, InputError};

/// Everything that can go wrong in the simulator: a bad configuration, bad run-time input,
/// or a failure writing or reading an MCAP log.
#[derive(Debug, thiserror::Error)]
pub enum SimError {
    /// A parameter outside its admissible range; names the field and the bound.
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// Bad run-time input (NaN thrust, `dt <= 0`, ...); the state was left unchanged.
    #[error(transparent)]
    Input(#[from] InputError),
    /// A `step` whose `dt` would need more than 10⁹ substeps of `max_substep`.
    #[error("dt = {dt} s would need more than 1e9 substeps of at most {max_substep} s")]
    TooManySubsteps {
        /// The step asked for, s.
        dt: f64,
        /// The plant's longest substep, s.
        max_substep: f64,
    },
    /// A scenario file or `--set` override that is not valid (names the key and bound).
    #[error("{0}")]
    Scenario(String),
    /// The core's Lander refused its configuration or an input.
    #[error("lander: {0}")]
    Lander(String),
    /// Run `index` of a campaign failed to set up (its drawn scenario is not valid).
    #[error("run {index}: {source}")]
    Run {
        /// The run's index in the campaign.
        index: usize,
        /// What failed.
        source: Box<SimError>,
    },
    /// The run was interrupted (Ctrl-C); the log was finished.
    #[error("interrupted")]
    Interrupted,
    /// Plotting failed.
    #[error("plot: {0}")]
    Plot(String),
    /// The mcap crate failed to write or read a log.
    #[error("mcap: {0}")]
    Mcap(#[from] mcap::McapError),
    /// File system error.
    #[error("i/o: {0}")]
    Io(#[from] std::io::Error),
    /// A message could not be encoded or decoded as JSON.
    #[error("json: {0}")]
    Json(#[from] serde_json::Error),
    /// A log whose content is not what this crate writes (e.g. a message time stamp that
    /// is negative or not finite, or a channel without a topic we know).
    #[error("log: {0}")]
    Log(String),
}

/// Shorthand for `Result<T, SimError>`.
pub type Result<T> = std::result::Result<T, SimError>;
