//! Scenarios: one TOML file says everything a run needs (vehicle, platform, sensors, the
//! lander's configuration, timing); a run is reproducible from (scenario, seed).
//!
//! Files name only what they change: a file is merged onto [`Scenario::default`] by
//! [`crate::overrides::apply`], the one override path that `--set` uses too (tables key by
//! key; a `platform` table with a `kind` is replaced whole, as its `kind` decides its
//! fields). A key that the result does not contain is an error naming it.

use crate::baseline::{ConstantSpeedConfig, DivergenceConfig};
use crate::overrides::{self, OverrideError};
use crate::plant::PlantConfig;
use crate::platform::PlatformSpec;
use crate::sensors::SensorConfig;
use crate::sweep::SweepConfig;
use quadland_core::ConfigError;
use quadland_core::LanderConfig;
use serde::{Deserialize, Serialize};

/// Which controller flies the landing.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Controller {
    /// The paper's structure: UKF + time-optimal generator + ARC, via `Lander::step`.
    #[default]
    Proposed,
    /// The constant optical-flow-divergence landing of Herissé et al. 2012 (paper's ref. 1).
    Divergence,
    /// A PX4/ArduPilot-style constant-speed descent with their land detector.
    Px4,
}

/// A complete run description (TOML, see the module docs).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// Short name (used for log file names).
    pub name: String,
    /// One line of prose.
    #[serde(default)]
    pub description: String,
    /// Simulated time, s (the run stops earlier once the motors are off).
    pub duration: f64,
    /// Default run seed (the CLI's `--seed` overrides it).
    #[serde(default)]
    pub seed: u64,
    /// Control period, s (default 0.01 = 100 Hz); the plant substeps at ≤ `plant.max_substep`.
    #[serde(default = "default_control_dt")]
    pub control_dt: f64,
    /// Time at which `request_landing()` is called, s.
    #[serde(default)]
    pub land_request_at: f64,
    /// Which controller flies.
    #[serde(default)]
    pub controller: Controller,
    /// The vehicle (eq. 1–2).
    #[serde(default)]
    pub plant: PlantConfig,
    /// The platform (eq. 3 or JONSWAP).
    #[serde(default)]
    pub platform: PlatformSpec,
    /// The sensors.
    #[serde(default)]
    pub sensors: SensorConfig,
    /// The lander (core) configuration.
    #[serde(default)]
    pub lander: LanderConfig<f64>,
    /// The divergence baseline's gains (used when `controller = "divergence"`).
    #[serde(default)]
    pub baseline: DivergenceConfig,
    /// The constant-speed baseline's settings (used when `controller = "px4"`).
    #[serde(default)]
    pub px4: ConstantSpeedConfig,
    /// The ranges `quadland sweep` draws from around this scenario.
    #[serde(default)]
    pub sweep: SweepConfig,
}

fn default_control_dt() -> f64 {
    0.01
}

impl Default for Scenario {
    fn default() -> Self {
        Self {
            name: "custom".into(),
            description: String::new(),
            duration: 30.0,
            seed: 0,
            control_dt: default_control_dt(),
            land_request_at: 0.0,
            controller: Controller::Proposed,
            plant: PlantConfig::default(),
            platform: PlatformSpec::default(),
            sensors: SensorConfig::default(),
            lander: LanderConfig::default(),
            baseline: DivergenceConfig::default(),
            px4: ConstantSpeedConfig::default(),
            sweep: SweepConfig::default(),
        }
    }
}

/// What can be wrong with a scenario file or an override.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ScenarioError {
    /// Not valid TOML, or a value of the wrong type.
    #[error("scenario: {0}")]
    Parse(String),
    /// A key the scenario does not have.
    #[error("unknown key `{0}`")]
    UnknownKey(String),
    /// A value outside its bound: "lander.limits.v_max = -1: must be finite and > 0".
    #[error("{key} = {value}: must be {bound}")]
    Invalid {
        /// Full dotted key.
        key: String,
        /// The value given.
        value: String,
        /// The bound in words.
        bound: String,
    },
    /// `Scenario::builtin` with a name that is not built in.
    #[error("no built-in scenario `{0}` (try `quadland scenarios`)")]
    UnknownScenario(String),
}

impl From<ScenarioError> for crate::SimError {
    fn from(e: ScenarioError) -> Self {
        crate::SimError::Scenario(e.to_string())
    }
}

/// The built-in scenarios: (name, TOML text).
const BUILTINS: [(&str, &str); 9] = [
    (
        "fig6-oscillating",
        include_str!("../scenarios/fig6-oscillating.toml"),
    ),
    (
        "fig3-divergence",
        include_str!("../scenarios/fig3-divergence.toml"),
    ),
    (
        "fig4-ground-effect",
        include_str!("../scenarios/fig4-ground-effect.toml"),
    ),
    (
        "fig5-estimation",
        include_str!("../scenarios/fig5-estimation.toml"),
    ),
    ("ship-heave", include_str!("../scenarios/ship-heave.toml")),
    (
        "sea-campaign",
        include_str!("../scenarios/sea-campaign.toml"),
    ),
    (
        "sea-swell-wind",
        include_str!("../scenarios/sea-swell-wind.toml"),
    ),
    (
        "sea-long-swell",
        include_str!("../scenarios/sea-long-swell.toml"),
    ),
    (
        "sea-short-chop",
        include_str!("../scenarios/sea-short-chop.toml"),
    ),
];

/// The default scenario of `quadland sweep`.
pub const DEFAULT_CAMPAIGN: &str = "sea-campaign";

/// The default scenario of `quadland run`.
pub const DEFAULT_SCENARIO: &str = "fig6-oscillating";

fn invalid(prefix: &str, e: ConfigError) -> ScenarioError {
    let key = if prefix.is_empty() || e.field.starts_with(prefix) {
        e.field.to_string()
    } else {
        format!("{prefix}{}", e.field)
    };
    ScenarioError::Invalid {
        key,
        value: format!("{}", e.value),
        bound: e.bound.to_string(),
    }
}

fn inv(key: &str, value: f64, bound: &str) -> ScenarioError {
    ScenarioError::Invalid {
        key: key.into(),
        value: format!("{value}"),
        bound: bound.into(),
    }
}

impl From<OverrideError> for ScenarioError {
    fn from(e: OverrideError) -> Self {
        match e {
            OverrideError::UnknownKey { key } => ScenarioError::UnknownKey(key),
            e => ScenarioError::Parse(e.to_string()),
        }
    }
}

impl Scenario {
    /// Names of the built-in scenarios.
    pub fn builtin_names() -> Vec<&'static str> {
        BUILTINS.iter().map(|(n, _)| *n).collect()
    }

    /// The TOML text of a built-in scenario.
    pub fn builtin_toml(name: &str) -> Result<&'static str, ScenarioError> {
        BUILTINS
            .iter()
            .find(|(n, _)| *n == name)
            .map(|(_, t)| *t)
            .ok_or_else(|| ScenarioError::UnknownScenario(name.into()))
    }

    /// A built-in scenario by name (see [`Scenario::builtin_names`]).
    pub fn builtin(name: &str) -> Result<Self, ScenarioError> {
        Self::from_toml_str(Self::builtin_toml(name)?)
    }

    /// Parses a scenario file and validates it: each top-level entry of the file is a patch
    /// merged onto [`Scenario::default`] by [`overrides::apply`] (the same path as
    /// [`Scenario::set`]).
    pub fn from_toml_str(text: &str) -> Result<Self, ScenarioError> {
        let file: toml::Table =
            toml::from_str(text).map_err(|e| ScenarioError::Parse(e.to_string()))?;
        let patches: Vec<(String, toml::Value)> = file.into_iter().collect();
        Self::default().with_overrides(&patches)
    }

    /// The scenario as TOML (complete: every key written out).
    pub fn to_toml_string(&self) -> Result<String, ScenarioError> {
        toml::to_string(self).map_err(|e| ScenarioError::Parse(e.to_string()))
    }

    /// This scenario with `patches` (dotted key, value) applied by [`overrides::apply`],
    /// validated.
    pub fn with_overrides(&self, patches: &[(String, toml::Value)]) -> Result<Self, ScenarioError> {
        let s = overrides::apply(self, patches)?;
        s.validate()?;
        Ok(s)
    }

    /// Overrides one (nested) key, `--set key=value` style: `key` is a dotted path
    /// (`lander.limits.v_max`), `value` is parsed by [`overrides::parse_value`] (a TOML
    /// value, `1.5`, `true`, `"x"`, `[1, 2]`, or else the text as a string). The result
    /// is re-validated; on error `self` is unchanged.
    pub fn set(&mut self, key: &str, value: &str) -> Result<(), ScenarioError> {
        *self = self.with_overrides(&[(key.to_string(), overrides::parse_value(value))])?;
        Ok(())
    }

    /// Checks every field (errors name the full dotted key and the bound), and that the
    /// plant and the lander's ARC agree on the thrust limits and that the controller's
    /// k_Gmax covers the plant's.
    pub fn validate(&self) -> Result<(), ScenarioError> {
        if !(self.duration.is_finite() && self.duration > 0.0) {
            return Err(inv("duration", self.duration, "finite and > 0"));
        }
        if !(self.control_dt.is_finite() && self.control_dt > 0.0 && self.control_dt <= 0.1) {
            return Err(inv("control_dt", self.control_dt, "in (0, 0.1] s"));
        }
        if !(self.land_request_at.is_finite() && self.land_request_at >= 0.0) {
            return Err(inv(
                "land_request_at",
                self.land_request_at,
                "finite and >= 0",
            ));
        }
        self.plant.validate().map_err(|e| invalid("plant.", e))?;
        if self.plant.max_substep > 0.001 {
            return Err(inv(
                "plant.max_substep",
                self.plant.max_substep,
                "<= 0.001 s",
            ));
        }
        self.platform
            .validate()
            .map_err(|e| invalid("platform.", e))?;
        self.sensors
            .distance
            .validate()
            .map_err(|e| invalid("sensors.distance.", e))?;
        self.sensors
            .accel
            .validate()
            .map_err(|e| invalid("sensors.accel.", e))?;
        let l = &self.lander;
        l.arc.validate().map_err(|e| invalid("lander.arc.", e))?;
        l.limits
            .validate()
            .map_err(|e| invalid("lander.limits.", e))?;
        l.estimator
            .noise
            .validate()
            .map_err(|e| invalid("lander.estimator.noise.", e))?;
        l.estimator
            .sigma
            .validate(5)
            .map_err(|e| invalid("lander.estimator.sigma.", e))?;
        l.validate().map_err(|e| invalid("lander.", e))?;
        self.baseline
            .validate()
            .map_err(|e| invalid("baseline.", e))?;
        self.px4.validate().map_err(|e| invalid("px4.", e))?;
        // Plant ↔ controller consistency.
        if self.plant.u_max != l.arc.u_max {
            return Err(inv(
                "plant.u_max",
                self.plant.u_max,
                "equal to lander.arc.u_max (the same motors)",
            ));
        }
        if self.plant.u_min != l.arc.u_min {
            return Err(inv(
                "plant.u_min",
                self.plant.u_min,
                "equal to lander.arc.u_min (the same motors)",
            ));
        }
        if self.plant.ground_effect && self.plant.k_g_max > l.arc.k_g_max {
            return Err(inv(
                "plant.k_g_max",
                self.plant.k_g_max,
                "<= lander.arc.k_g_max (θ_min = m/k_Gmax must cover the plant)",
            ));
        }
        let m = l.arc.mass;
        if !(self.plant.mass >= 0.5 * m && self.plant.mass <= 1.5 * m) {
            return Err(inv(
                "plant.mass",
                self.plant.mass,
                "within ±50 % of lander.arc.mass (a deliberate mismatch is allowed, a typo is not)",
            ));
        }
        if self.plant.mass * self.plant.gravity >= self.plant.u_max {
            return Err(inv(
                "plant.mass",
                self.plant.mass,
                "such that m·g < plant.u_max (it must be able to hover)",
            ));
        }
        Ok(())
    }
}
