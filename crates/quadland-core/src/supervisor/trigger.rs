//! The landing trigger of §VI-D: "after the motion estimation module gives a consistent
//! estimation, which can be examined by testing whether the variation of the height
//! estimation ẑ(t) stays in a predefined scope, then the landing process begins."
//!
//! [`ConsistencyMonitor`] makes that test explicit: ẑ must stay within ±`z_band` of an anchor
//! value for `window` seconds (the anchor restarts whenever ẑ leaves the band), and the
//! standard deviations of the platform states x3, x4 (m) and x5 (rad/s) must be below their
//! thresholds. The frequency matters only through the platform's predicted motion: an error
//! σ_ω moves the predicted platform by about A·σ_ω·τ after τ seconds, so σ_ω may exceed
//! `sigma_omega_max` when A·σ_ω·`horizon` ≤ `sigma_sc_max` (a nearly still platform, whose
//! frequency the filter cannot and need not know). O(1) memory, no buffer.

use crate::scalar::Real;

/// Why the estimate is not (yet) consistent enough to land.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum NotConsistent {
    /// ẑ has not stayed inside its band for the whole window yet.
    HeightVarying,
    /// σ(x3) or σ(x4) is above its threshold.
    PlatformUncertain,
    /// σ(x5) is above its threshold.
    FrequencyUncertain,
    /// The UKF's innovations have not yet filled a NIS window, or their mean NIS exceeds
    /// `nis_abort_threshold`: the measurements do not fit the deck model well enough to
    /// plan on it (a broadband or long-period sea the filter's components do not follow).
    InnovationsInconsistent,
}

impl NotConsistent {
    /// A short description for logs.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::HeightVarying => "height estimate still varying",
            Self::PlatformUncertain => "platform height/phase uncertain",
            Self::FrequencyUncertain => "platform frequency uncertain",
            Self::InnovationsInconsistent => "innovations do not fit the deck model (mean NIS)",
        }
    }
}

/// Thresholds of the landing trigger.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct TriggerConfig<T> {
    /// Window over which ẑ must stay inside the band, s (≥ 0; 0 turns the band test off).
    pub window: T,
    /// Half-width of the band for ẑ, m.
    pub z_band: T,
    /// Largest σ of x3 and x4, m.
    pub sigma_sc_max: T,
    /// Largest σ of x5, rad/s (unless A·σ_ω·`horizon` ≤ `sigma_sc_max`).
    pub sigma_omega_max: T,
    /// Prediction horizon for the frequency's effect, s (about one landing).
    pub horizon: T,
}

/// Tracks how long ẑ has stayed inside its band.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ConsistencyMonitor<T> {
    anchor: Option<T>,
    elapsed: T,
}

impl<T: Real> Default for ConsistencyMonitor<T> {
    fn default() -> Self {
        Self::new()
    }
}

impl<T: Real> ConsistencyMonitor<T> {
    /// A monitor with no history.
    pub fn new() -> Self {
        Self {
            anchor: None,
            elapsed: T::zero(),
        }
    }

    /// Forgets the history.
    pub fn clear(&mut self) {
        *self = Self::new();
    }

    /// Seconds ẑ has stayed inside the band.
    pub fn elapsed(&self) -> T {
        self.elapsed
    }

    /// Feeds one period of length `dt` with the height estimate `z_hat` and the standard
    /// deviations of x3, x4, x5; returns `Ok(())` when consistent. A NaN σ counts as
    /// inconsistent (hence the negated comparisons).
    #[allow(clippy::neg_cmp_op_on_partial_ord, clippy::too_many_arguments)]
    pub fn update(
        &mut self,
        th: &TriggerConfig<T>,
        dt: T,
        z_hat: T,
        sigma_s: T,
        sigma_c: T,
        sigma_omega: T,
        amplitude: T,
    ) -> Result<(), NotConsistent> {
        match self.anchor {
            Some(a) if (z_hat - a).abs() <= th.z_band => self.elapsed += dt,
            _ => {
                self.anchor = Some(z_hat);
                self.elapsed = T::zero();
            }
        }
        if !(sigma_omega <= th.sigma_omega_max
            || amplitude * sigma_omega * th.horizon <= th.sigma_sc_max)
        {
            return Err(NotConsistent::FrequencyUncertain);
        }
        if !(sigma_s <= th.sigma_sc_max && sigma_c <= th.sigma_sc_max) {
            return Err(NotConsistent::PlatformUncertain);
        }
        if self.elapsed < th.window {
            return Err(NotConsistent::HeightVarying);
        }
        Ok(())
    }
}
