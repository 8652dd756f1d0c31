//! The true platform motion: a sum of sinusoids (eq. 3), or ship heave sampled from a
//! JONSWAP wave spectrum.
//!
//! Both are a [`Platform`] holding a list of [`Sinusoid`]s; z_d, ż_d and z̈_d are exact at
//! any t. The single-sinusoid UKF of §V models only n = 1: the multi-sinusoid and JONSWAP
//! options give it motion it does not model.
//!
//! ```
//! use quadland_sim::platform::{Platform, PlatformSpec};
//! // The paper's eq. (20): z_d = 0.1·sin(2π·0.3·t).
//! let platform = Platform::new(&PlatformSpec::paper_eq20(), 0).unwrap();
//! let m = platform.motion(0.0);
//! assert!(m.zd.abs() < 1e-12 && (m.zd_dot - 0.1 * 2.0 * std::f64::consts::PI * 0.3).abs() < 1e-12);
//! ```

use crate::error::{Result, SimError};
use quadland_core::error::{check_finite, check_non_negative, check_positive};
use quadland_core::{ConfigError, PlatformMotion};
use rand::rngs::ChaCha8Rng;
use rand::{RngExt, SeedableRng};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// Standard gravity used by the wave spectrum (deep-water dispersion), m/s².
const G_WAVE: f64 = 9.81;

/// Largest number of spectrum components accepted.
pub const MAX_COMPONENTS: usize = 4096;

/// One component A·sin(2πf·t + φ) of eq. (3).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Sinusoid {
    /// A_i, m (a negative amplitude is the same as φ + π).
    pub amplitude: f64,
    /// f_i, Hz (ω_i = 2π·f_i).
    pub freq_hz: f64,
    /// φ_i, rad.
    #[serde(default)]
    pub phase: f64,
}

impl Sinusoid {
    /// ω = 2π·f, rad/s.
    pub fn omega(&self) -> f64 {
        2.0 * PI * self.freq_hz
    }

    fn validate(&self) -> std::result::Result<(), ConfigError> {
        check_finite("platform.components.amplitude", self.amplitude)?;
        check_non_negative("platform.components.freq_hz", self.freq_hz)?;
        check_finite("platform.components.phase", self.phase)
    }
}

/// How the platform moves; `kind` selects the variant in TOML/JSON:
///
/// ```toml
/// [platform]
/// kind = "sinusoids"
/// components = [{ amplitude = 0.1, freq_hz = 0.3, phase = 0.0 }]
/// ```
///
/// ```toml
/// [platform]
/// kind = "jonswap"
/// hs = 0.5        # significant wave height, m
/// tp = 6.0        # peak period, s
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum PlatformSpec {
    /// z_d ≡ 0 (landing on the ground, §VI-C).
    Still,
    /// Eq. (3) with any n ≥ 1 components.
    Sinusoids {
        /// The components (A_i, f_i, φ_i).
        components: Vec<Sinusoid>,
    },
    /// Ship heave following the wave elevation (heave RAO of 1) with a JONSWAP spectrum,
    /// sampled into `n_components` sinusoids with seeded random phases. `gamma = 1` gives
    /// the Pierson–Moskowitz spectrum.
    Jonswap {
        /// Significant wave height H_s = 4·√m0, m (> 0).
        hs: f64,
        /// Peak period T_p = 1/f_p, s (> 0).
        tp: f64,
        /// Peak enhancement factor γ (≥ 1; default 3.3, the North Sea value).
        #[serde(default = "default_gamma")]
        gamma: f64,
        /// Number of sampled components (1..=4096; default 128).
        #[serde(default = "default_n_components")]
        n_components: usize,
        /// Lowest sampled frequency, Hz (default 0.5·f_p).
        #[serde(default)]
        f_min: Option<f64>,
        /// Highest sampled frequency, Hz (default 4·f_p: ≈ 99.5 % of m0 lies below).
        #[serde(default)]
        f_max: Option<f64>,
        /// Seed for the phases and the frequency jitter; `None` uses the run's seed.
        #[serde(default)]
        seed: Option<u64>,
    },
    /// Swell plus wind sea: the heave is the sum of two independent JONSWAP seas (a
    /// narrow long-period swell and a broader, shorter wind sea), each sampled into
    /// `n_components` sinusoids on its own band [0.5, 4]·f_p. The total H_s is
    /// √(H_s,swell² + H_s,wind²).
    SwellAndWindSea {
        /// The swell (e.g. H_s 0.4 m, T_p 12 s, γ 5).
        swell: SeaState,
        /// The wind sea (e.g. H_s 0.3 m, T_p 5 s, γ 3.3).
        wind_sea: SeaState,
        /// Components per spectrum (1..=2048; default 128).
        #[serde(default = "default_n_components")]
        n_components: usize,
        /// Seed for the phases; `None` uses the run's seed.
        #[serde(default)]
        seed: Option<u64>,
    },
}

/// One JONSWAP sea state: H_s, T_p, γ.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SeaState {
    /// Significant wave height H_s = 4·√m0, m (> 0).
    pub hs: f64,
    /// Peak period T_p, s (> 0).
    pub tp: f64,
    /// Peak enhancement γ (≥ 1; default 3.3).
    #[serde(default = "default_gamma")]
    pub gamma: f64,
}

impl SeaState {
    fn validate(&self, prefix: &'static [&'static str; 3]) -> std::result::Result<(), ConfigError> {
        check_positive(prefix[0], self.hs)?;
        check_positive(prefix[1], self.tp)?;
        if !(self.gamma.is_finite() && self.gamma >= 1.0) {
            return Err(ConfigError::new(prefix[2], self.gamma, "finite and >= 1"));
        }
        Ok(())
    }
}

/// Samples a JONSWAP spectrum on [lo, hi] into `n` components (see [`Platform::new`]).
fn sample_jonswap(
    spectrum: &JonswapSpectrum,
    lo: f64,
    hi: f64,
    n: usize,
    rng: &mut ChaCha8Rng,
) -> Vec<Sinusoid> {
    let df = (hi - lo) / n as f64;
    (0..n)
        .map(|i| {
            let f = lo + (i as f64 + rng.random::<f64>()) * df;
            let s = spectrum.density(f);
            Sinusoid {
                amplitude: (2.0 * s * df).sqrt(),
                freq_hz: f,
                phase: 2.0 * PI * rng.random::<f64>(),
            }
        })
        .collect()
}

fn default_gamma() -> f64 {
    3.3
}

fn default_n_components() -> usize {
    128
}

impl Default for PlatformSpec {
    /// The paper's simulation platform, eq. (20).
    fn default() -> Self {
        Self::paper_eq20()
    }
}

impl PlatformSpec {
    /// Eq. (20): z_d = a·sin(2πft) with a = 0.1 m, f = 0.3 Hz.
    pub fn paper_eq20() -> Self {
        Self::Sinusoids {
            components: vec![Sinusoid {
                amplitude: 0.1,
                freq_hz: 0.3,
                phase: 0.0,
            }],
        }
    }

    /// Checks every field; the error names the field and its bound.
    pub fn validate(&self) -> std::result::Result<(), ConfigError> {
        match self {
            Self::Still => Ok(()),
            Self::Sinusoids { components } => {
                if components.is_empty() || components.len() > MAX_COMPONENTS {
                    return Err(ConfigError::new(
                        "platform.components",
                        components.len() as f64,
                        "a list of 1..=4096 components",
                    ));
                }
                components.iter().try_for_each(Sinusoid::validate)
            }
            Self::Jonswap {
                hs,
                tp,
                gamma,
                n_components,
                f_min,
                f_max,
                ..
            } => {
                check_positive("platform.hs", *hs)?;
                check_positive("platform.tp", *tp)?;
                if !(gamma.is_finite() && *gamma >= 1.0) {
                    return Err(ConfigError::new(
                        "platform.gamma",
                        *gamma,
                        "finite and >= 1",
                    ));
                }
                if *n_components == 0 || *n_components > MAX_COMPONENTS {
                    return Err(ConfigError::new(
                        "platform.n_components",
                        *n_components as f64,
                        "in 1..=4096",
                    ));
                }
                let (lo, hi) = jonswap_band(*tp, *f_min, *f_max);
                check_positive("platform.f_min", lo)?;
                check_positive("platform.f_max", hi)?;
                if hi <= lo {
                    return Err(ConfigError::new("platform.f_max", hi, "> f_min"));
                }
                Ok(())
            }
            Self::SwellAndWindSea {
                swell,
                wind_sea,
                n_components,
                ..
            } => {
                swell.validate(&[
                    "platform.swell.hs",
                    "platform.swell.tp",
                    "platform.swell.gamma",
                ])?;
                wind_sea.validate(&[
                    "platform.wind_sea.hs",
                    "platform.wind_sea.tp",
                    "platform.wind_sea.gamma",
                ])?;
                if *n_components == 0 || *n_components > MAX_COMPONENTS / 2 {
                    return Err(ConfigError::new(
                        "platform.n_components",
                        *n_components as f64,
                        "in 1..=2048",
                    ));
                }
                Ok(())
            }
        }
    }
}

fn jonswap_band(tp: f64, f_min: Option<f64>, f_max: Option<f64>) -> (f64, f64) {
    let fp = 1.0 / tp;
    (f_min.unwrap_or(0.5 * fp), f_max.unwrap_or(4.0 * fp))
}

/// The unnormalised JONSWAP shape (α = 1), frequency in Hz:
/// S(f) = g²(2π)⁻⁴ f⁻⁵ exp(−5/4 (f_p/f)⁴) γ^r, r = exp(−(f − f_p)²/(2σ²f_p²)),
/// σ = 0.07 for f ≤ f_p, 0.09 above.
fn jonswap_shape(f: f64, fp: f64, gamma: f64) -> f64 {
    if f <= 0.0 {
        return 0.0;
    }
    let sigma = if f <= fp { 0.07 } else { 0.09 };
    let r = (-(f - fp).powi(2) / (2.0 * sigma * sigma * fp * fp)).exp();
    G_WAVE
        * G_WAVE
        * (2.0 * PI).powi(-4)
        * f.powi(-5)
        * (-1.25 * (fp / f).powi(4)).exp()
        * gamma.powf(r)
}

/// ∫₀^∞ of [`jonswap_shape`] by Simpson's rule on [0.2 f_p, 60 f_p] (the shape is below
/// e⁻³⁰⁰ of its peak under 0.2 f_p, and the tail above 60 f_p is < 1e-7 of the total).
fn jonswap_shape_m0(fp: f64, gamma: f64) -> f64 {
    let (a, b) = (0.2 * fp, 60.0 * fp);
    let n = 20_000; // even; h = 0.003·f_p resolves the peak (width 0.07·f_p)
    let h = (b - a) / n as f64;
    let mut sum = jonswap_shape(a, fp, gamma) + jonswap_shape(b, fp, gamma);
    for i in 1..n {
        let w = if i % 2 == 1 { 4.0 } else { 2.0 };
        sum += w * jonswap_shape(a + i as f64 * h, fp, gamma);
    }
    sum * h / 3.0
}

/// The JONSWAP variance density S(f), m²/Hz, scaled so that its full integral is
/// m0 = (H_s/4)² (α is found once, numerically, by [`JonswapSpectrum::new`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JonswapSpectrum {
    fp: f64,
    gamma: f64,
    alpha: f64,
}

impl JonswapSpectrum {
    /// The spectrum of significant wave height `hs` (m), peak period `tp` (s) and peak
    /// enhancement `gamma` (1 = Pierson–Moskowitz). Inputs are not checked here;
    /// [`PlatformSpec::validate`] does.
    pub fn new(hs: f64, tp: f64, gamma: f64) -> Self {
        let fp = 1.0 / tp;
        Self {
            fp,
            gamma,
            alpha: (hs / 4.0).powi(2) / jonswap_shape_m0(fp, gamma),
        }
    }

    /// S(f), m²/Hz, at frequency `f` (Hz); 0 for f ≤ 0.
    pub fn density(&self, f: f64) -> f64 {
        self.alpha * jonswap_shape(f, self.fp, self.gamma)
    }

    /// The peak frequency f_p = 1/T_p, Hz.
    pub fn peak_frequency(&self) -> f64 {
        self.fp
    }
}

/// The truth platform: z_d(t) = Σ A_i sin(ω_i t + φ_i), with exact derivatives.
#[derive(Debug, Clone, PartialEq)]
pub struct Platform {
    components: Vec<Sinusoid>,
}

impl Platform {
    /// Builds the platform of `spec`. `run_seed` seeds the JONSWAP phases when the spec has
    /// no seed of its own; other kinds ignore it.
    ///
    /// JONSWAP sampling: the band [f_min, f_max] is cut into n equal bins of width Δf; each
    /// component takes a frequency drawn uniformly inside its bin (so the sum does not repeat
    /// with period 1/Δf), the amplitude A_i = √(2 S(f_i) Δf) and a phase uniform in [0, 2π).
    pub fn new(spec: &PlatformSpec, run_seed: u64) -> Result<Self> {
        spec.validate()?;
        let components = match spec {
            PlatformSpec::Still => Vec::new(),
            PlatformSpec::Sinusoids { components } => components.clone(),
            PlatformSpec::Jonswap {
                hs,
                tp,
                gamma,
                n_components,
                f_min,
                f_max,
                seed,
            } => {
                let (lo, hi) = jonswap_band(*tp, *f_min, *f_max);
                let spectrum = JonswapSpectrum::new(*hs, *tp, *gamma);
                let mut rng = ChaCha8Rng::seed_from_u64(seed.unwrap_or(run_seed));
                sample_jonswap(&spectrum, lo, hi, *n_components, &mut rng)
            }
            PlatformSpec::SwellAndWindSea {
                swell,
                wind_sea,
                n_components,
                seed,
            } => {
                let mut rng = ChaCha8Rng::seed_from_u64(seed.unwrap_or(run_seed));
                let mut out = Vec::with_capacity(2 * n_components);
                for sea in [swell, wind_sea] {
                    let (lo, hi) = jonswap_band(sea.tp, None, None);
                    let spectrum = JonswapSpectrum::new(sea.hs, sea.tp, sea.gamma);
                    out.extend(sample_jonswap(&spectrum, lo, hi, *n_components, &mut rng));
                }
                out
            }
        };
        Ok(Self { components })
    }

    /// A platform from explicit components (validated like [`PlatformSpec::Sinusoids`],
    /// except that an empty list is a still platform).
    pub fn from_components(components: Vec<Sinusoid>) -> Result<Self> {
        if components.len() > MAX_COMPONENTS {
            return Err(SimError::Config(ConfigError::new(
                "platform.components",
                components.len() as f64,
                "at most 4096 components",
            )));
        }
        components.iter().try_for_each(Sinusoid::validate)?;
        Ok(Self { components })
    }

    /// The components (A_i, f_i, φ_i).
    pub fn components(&self) -> &[Sinusoid] {
        &self.components
    }

    /// z_d(t), m.
    pub fn zd(&self, t: f64) -> f64 {
        self.components
            .iter()
            .map(|c| c.amplitude * (c.omega() * t + c.phase).sin())
            .sum()
    }

    /// ż_d(t), m/s.
    pub fn zd_dot(&self, t: f64) -> f64 {
        self.components
            .iter()
            .map(|c| c.amplitude * c.omega() * (c.omega() * t + c.phase).cos())
            .sum()
    }

    /// z̈_d(t), m/s².
    pub fn zd_ddot(&self, t: f64) -> f64 {
        self.components
            .iter()
            .map(|c| {
                let w = c.omega();
                -c.amplitude * w * w * (w * t + c.phase).sin()
            })
            .sum()
    }

    /// z_d, ż_d and z̈_d at `t` in one pass.
    pub fn motion(&self, t: f64) -> PlatformMotion<f64> {
        let mut m = PlatformMotion {
            zd: 0.0,
            zd_dot: 0.0,
            zd_ddot: 0.0,
        };
        for c in &self.components {
            let w = c.omega();
            let (s, co) = (w * t + c.phase).sin_cos();
            m.zd += c.amplitude * s;
            m.zd_dot += c.amplitude * w * co;
            m.zd_ddot -= c.amplitude * w * w * s;
        }
        m
    }

    /// The time-averaged variance of z_d, Σ A_i²/2, m².
    pub fn variance(&self) -> f64 {
        self.components
            .iter()
            .map(|c| 0.5 * c.amplitude * c.amplitude)
            .sum()
    }

    /// Upper bounds (Σ|A_i|, Σ|A_i|ω_i, Σ|A_i|ω_i²) on |z_d|, |ż_d|, |z̈_d|.
    pub fn peak_bounds(&self) -> PlatformMotion<f64> {
        let mut m = PlatformMotion {
            zd: 0.0,
            zd_dot: 0.0,
            zd_ddot: 0.0,
        };
        for c in &self.components {
            let (a, w) = (c.amplitude.abs(), c.omega());
            m.zd += a;
            m.zd_dot += a * w;
            m.zd_ddot += a * w * w;
        }
        m
    }
}
