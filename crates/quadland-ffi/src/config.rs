//! The configuration as C structs: [`QuadlandConfig`] mirrors
//! [`quadland_core::LanderConfig<f32>`] field for field (units, defaults and bounds are the
//! core's; see its documentation). Optional core fields become a flag and a value.
//!
//! The conversions name every field on both sides (no `..Default::default()`), so a field
//! added to the core breaks this crate's build until the C struct has it too.

use quadland_core::{
    ArcConfig, EstimatorConfig, GeneratorConfig, LanderConfig, LandingWindowConfig, NoiseDensities,
    SigmaConfig, TriggerConfig,
};

/// The tracking controller (paper §III): [`quadland_core::ArcConfig`].
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct QuadlandArcConfig {
    /// Vehicle mass m, kg.
    pub mass: f32,
    /// Largest ground-effect gain k_G the controller copes with.
    pub k_g_max: f32,
    /// k1 of w2 = ẇ1 + k1·w1 (eq. 5), 1/s.
    pub k1: f32,
    /// k2 of u_s1 = −k2·ŵ2 (eq. 10), N·s/m.
    pub k2: f32,
    /// Adaptation gain γ of eq. (9).
    pub gamma: f32,
    /// ε of eq. (11), W.
    pub epsilon: f32,
    /// Lower thrust limit, N.
    pub u_min: f32,
    /// Upper thrust limit, N.
    pub u_max: f32,
    /// `true`: start θ̂ at `theta_hat_init`; `false`: at θ_max = m.
    pub theta_hat_init_set: bool,
    /// Initial θ̂, kg (used when `theta_hat_init_set`).
    pub theta_hat_init: f32,
    /// `true`: adapt θ̂ by eq. (9).
    pub adapt: bool,
    /// Relative uncertainty δ of `mass`, in [0, 0.9).
    pub mass_uncertainty: f32,
}

/// The reference generator's limits (paper §IV): [`quadland_core::GeneratorConfig`].
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct QuadlandGeneratorConfig {
    /// Speed bound v_max, m/s.
    pub v_max: f32,
    /// Largest downward acceleration (negative), m/s².
    pub a_min: f32,
    /// Largest upward acceleration a_max, m/s².
    pub a_max: f32,
    /// Feasibility margin on a_max against A·ω².
    pub accel_margin: f32,
    /// Touchdown tolerance, m.
    pub touchdown_tolerance: f32,
    /// Largest relative touchdown speed planned, m/s.
    pub max_touchdown_speed: f32,
    /// Deceleration reserve r, in [0, 0.5).
    pub decel_reserve: f32,
}

/// Process-noise densities of the motion model: [`quadland_core::NoiseDensities`].
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct QuadlandNoiseDensities {
    /// Accelerometer white-noise density q_a.
    pub accel: f32,
    /// Platform process-noise density q_p.
    pub platform: f32,
    /// Bandwidth of the platform noise, rad/s (0: white).
    pub platform_bandwidth: f32,
    /// Frequency random-walk density.
    pub omega: f32,
    /// Accelerometer-bias random-walk density.
    pub accel_bias: f32,
}

/// Unscented-transform parameters: [`quadland_core::SigmaConfig`].
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct QuadlandSigmaConfig {
    /// Spread α.
    pub alpha: f32,
    /// Prior knowledge β.
    pub beta: f32,
    /// Secondary scaling κ.
    pub kappa: f32,
}

/// The motion estimator (paper §V): [`quadland_core::EstimatorConfig`].
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct QuadlandEstimatorConfig {
    /// Process-noise densities.
    pub noise: QuadlandNoiseDensities,
    /// Standard deviation of the relative-distance measurement, m.
    pub range_sigma: f32,
    /// Sigma-point parameters.
    pub sigma: QuadlandSigmaConfig,
    /// `true`: reject samples whose NIS exceeds `gate`.
    pub gate_enabled: bool,
    /// NIS gate (used when `gate_enabled`).
    pub gate: f32,
    /// Range latency the estimators start from, s, in [0, 0.05].
    pub range_latency: f32,
    /// Amplitude of the hover's latency-measuring dither, m/s², in [0, 3].
    pub latency_dither: f32,
    /// Floor of the relative observer's deck-jerk density.
    pub deck_jerk: f32,
    /// k_J of the deck-jerk density k_J·Â·ω̂^2.5.
    pub deck_jerk_factor: f32,
}

/// The landing trigger (paper §VI-D): [`quadland_core::TriggerConfig`].
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct QuadlandTriggerConfig {
    /// Window over which ẑ must stay inside the band, s.
    pub window: f32,
    /// Half-width of the band for ẑ, m.
    pub z_band: f32,
    /// Largest σ of x3 and x4, m.
    pub sigma_sc_max: f32,
    /// Largest σ of x5, rad/s.
    pub sigma_omega_max: f32,
    /// Prediction horizon for the frequency's effect, s.
    pub horizon: f32,
}

/// The trigger's look-ahead check: [`quadland_core::LandingWindowConfig`].
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct QuadlandLandingWindowConfig {
    /// Interval between recorded predictions, s.
    pub sample_period: f32,
    /// How far ahead predictions are validated, s.
    pub horizon: f32,
    /// Residuals the test needs.
    pub window: u32,
    /// Probability of refusing a correct model.
    pub false_refusal_probability: f32,
    /// Tolerated prediction error, m.
    pub tolerated_error: f32,
    /// Minimum time since the estimator (re)started, s.
    pub min_observation: f32,
    /// Minimum observation in deck periods.
    pub min_periods: f32,
    /// Largest predicted |ż_d| over the landing, fraction of v_max.
    pub max_speed_fraction: f32,
    /// Largest predicted |z̈_d| over the landing, fraction of a_max.
    pub max_accel_fraction: f32,
    /// Largest predicted |ż_d| at touchdown, m/s (the soft bound).
    pub quiescent_speed: f32,
}

/// The whole landing loop's configuration: [`quadland_core::LanderConfig<f32>`]. Start
/// from `quadland_config_default()` and change what differs; `quadland_lander_init`
/// validates it.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct QuadlandConfig {
    /// The tracking controller.
    pub arc: QuadlandArcConfig,
    /// The reference generator's limits.
    pub limits: QuadlandGeneratorConfig,
    /// The motion estimator.
    pub estimator: QuadlandEstimatorConfig,
    /// The landing trigger.
    pub trigger: QuadlandTriggerConfig,
    /// The trigger's look-ahead check.
    pub window: QuadlandLandingWindowConfig,
    /// Hover data collected before the UKF starts, s.
    pub init_window: f32,
    /// Bandwidth of the hover observer, rad/s.
    pub hover_bandwidth: f32,
    /// Largest accelerometer bias the hover observer estimates, m/s².
    pub hover_max_bias: f32,
    /// Abort when the mean NIS exceeds this.
    pub nis_abort_threshold: f32,
    /// Abort a landing after this long without a relative distance, s.
    pub measurement_timeout: f32,
    /// The generator lands this far above the platform, m (0: straight to the deck).
    pub flare_height: f32,
    /// The last `flare_height` is closed at this relative speed, m/s.
    pub flare_speed: f32,
    /// > 0: the terminal descent on the measured relative state, m/s².
    pub terminal_decel: f32,
    /// Contact: relative distance below this, m.
    pub contact_distance: f32,
    /// Contact: relative speed below this, m/s.
    pub contact_speed: f32,
    /// Contact: for this long, s.
    pub contact_time: f32,
    /// Committed below this height above the deck, m (0: off).
    pub deck_guard_height: f32,
    /// An infeasible plan aborts after persisting this long, s.
    pub infeasible_persist: f32,
    /// The clearance watchdog's floor, m.
    pub clearance_floor: f32,
    /// The watchdog's look-ahead, s.
    pub watchdog_lead: f32,
    /// Thrust ramp to idle after contact, s.
    pub touchdown_ramp: f32,
    /// Thrust after the ramp, N.
    pub idle_thrust: f32,
    /// Go-around target height above the deck, m.
    pub safe_height: f32,
    /// Go-around climb speed, m/s.
    pub climb_speed: f32,
    /// Go-around climb acceleration, m/s².
    pub climb_accel: f32,
    /// Landing attempts before the request is dropped.
    pub max_attempts: u8,
    /// Passes over the hover window per step while it is fitted (0 = the whole fit in
    /// the step the window fills; 1 bounds every step of a small controller).
    pub fit_passes_per_step: u16,
}

impl From<&LanderConfig<f32>> for QuadlandConfig {
    fn from(c: &LanderConfig<f32>) -> Self {
        let a = &c.arc;
        let l = &c.limits;
        let e = &c.estimator;
        let t = &c.trigger;
        let w = &c.window;
        Self {
            arc: QuadlandArcConfig {
                mass: a.mass,
                k_g_max: a.k_g_max,
                k1: a.k1,
                k2: a.k2,
                gamma: a.gamma,
                epsilon: a.epsilon,
                u_min: a.u_min,
                u_max: a.u_max,
                theta_hat_init_set: a.theta_hat_init.is_some(),
                theta_hat_init: a.theta_hat_init.unwrap_or(a.mass),
                adapt: a.adapt,
                mass_uncertainty: a.mass_uncertainty,
            },
            limits: QuadlandGeneratorConfig {
                v_max: l.v_max,
                a_min: l.a_min,
                a_max: l.a_max,
                accel_margin: l.accel_margin,
                touchdown_tolerance: l.touchdown_tolerance,
                max_touchdown_speed: l.max_touchdown_speed,
                decel_reserve: l.decel_reserve,
            },
            estimator: QuadlandEstimatorConfig {
                noise: QuadlandNoiseDensities {
                    accel: e.noise.accel,
                    platform: e.noise.platform,
                    platform_bandwidth: e.noise.platform_bandwidth,
                    omega: e.noise.omega,
                    accel_bias: e.noise.accel_bias,
                },
                range_sigma: e.range_sigma,
                sigma: QuadlandSigmaConfig {
                    alpha: e.sigma.alpha,
                    beta: e.sigma.beta,
                    kappa: e.sigma.kappa,
                },
                gate_enabled: e.gate.is_some(),
                gate: e.gate.unwrap_or(0.0),
                range_latency: e.range_latency,
                latency_dither: e.latency_dither,
                deck_jerk: e.deck_jerk,
                deck_jerk_factor: e.deck_jerk_factor,
            },
            trigger: QuadlandTriggerConfig {
                window: t.window,
                z_band: t.z_band,
                sigma_sc_max: t.sigma_sc_max,
                sigma_omega_max: t.sigma_omega_max,
                horizon: t.horizon,
            },
            window: QuadlandLandingWindowConfig {
                sample_period: w.sample_period,
                horizon: w.horizon,
                window: u32::try_from(w.window).unwrap_or(u32::MAX),
                false_refusal_probability: w.false_refusal_probability,
                tolerated_error: w.tolerated_error,
                min_observation: w.min_observation,
                min_periods: w.min_periods,
                max_speed_fraction: w.max_speed_fraction,
                max_accel_fraction: w.max_accel_fraction,
                quiescent_speed: w.quiescent_speed,
            },
            init_window: c.init_window,
            hover_bandwidth: c.hover_bandwidth,
            hover_max_bias: c.hover_max_bias,
            nis_abort_threshold: c.nis_abort_threshold,
            measurement_timeout: c.measurement_timeout,
            flare_height: c.flare_height,
            flare_speed: c.flare_speed,
            terminal_decel: c.terminal_decel,
            contact_distance: c.contact_distance,
            contact_speed: c.contact_speed,
            contact_time: c.contact_time,
            deck_guard_height: c.deck_guard_height,
            infeasible_persist: c.infeasible_persist,
            clearance_floor: c.clearance_floor,
            watchdog_lead: c.watchdog_lead,
            touchdown_ramp: c.touchdown_ramp,
            idle_thrust: c.idle_thrust,
            safe_height: c.safe_height,
            climb_speed: c.climb_speed,
            climb_accel: c.climb_accel,
            max_attempts: c.max_attempts,
            fit_passes_per_step: c.fit_passes_per_step,
        }
    }
}

impl From<&QuadlandConfig> for LanderConfig<f32> {
    fn from(c: &QuadlandConfig) -> Self {
        let a = &c.arc;
        let l = &c.limits;
        let e = &c.estimator;
        let t = &c.trigger;
        let w = &c.window;
        Self {
            arc: ArcConfig {
                mass: a.mass,
                k_g_max: a.k_g_max,
                k1: a.k1,
                k2: a.k2,
                gamma: a.gamma,
                epsilon: a.epsilon,
                u_min: a.u_min,
                u_max: a.u_max,
                theta_hat_init: a.theta_hat_init_set.then_some(a.theta_hat_init),
                adapt: a.adapt,
                mass_uncertainty: a.mass_uncertainty,
            },
            limits: GeneratorConfig {
                v_max: l.v_max,
                a_min: l.a_min,
                a_max: l.a_max,
                accel_margin: l.accel_margin,
                touchdown_tolerance: l.touchdown_tolerance,
                max_touchdown_speed: l.max_touchdown_speed,
                decel_reserve: l.decel_reserve,
            },
            estimator: EstimatorConfig {
                noise: NoiseDensities {
                    accel: e.noise.accel,
                    platform: e.noise.platform,
                    platform_bandwidth: e.noise.platform_bandwidth,
                    omega: e.noise.omega,
                    accel_bias: e.noise.accel_bias,
                },
                range_sigma: e.range_sigma,
                sigma: SigmaConfig {
                    alpha: e.sigma.alpha,
                    beta: e.sigma.beta,
                    kappa: e.sigma.kappa,
                },
                gate: e.gate_enabled.then_some(e.gate),
                range_latency: e.range_latency,
                latency_dither: e.latency_dither,
                deck_jerk: e.deck_jerk,
                deck_jerk_factor: e.deck_jerk_factor,
            },
            trigger: TriggerConfig {
                window: t.window,
                z_band: t.z_band,
                sigma_sc_max: t.sigma_sc_max,
                sigma_omega_max: t.sigma_omega_max,
                horizon: t.horizon,
            },
            window: LandingWindowConfig {
                sample_period: w.sample_period,
                horizon: w.horizon,
                // u32 → usize is lossless on 32- and 64-bit targets; the core bounds it.
                window: usize::try_from(w.window).unwrap_or(usize::MAX),
                false_refusal_probability: w.false_refusal_probability,
                tolerated_error: w.tolerated_error,
                min_observation: w.min_observation,
                min_periods: w.min_periods,
                max_speed_fraction: w.max_speed_fraction,
                max_accel_fraction: w.max_accel_fraction,
                quiescent_speed: w.quiescent_speed,
            },
            init_window: c.init_window,
            hover_bandwidth: c.hover_bandwidth,
            hover_max_bias: c.hover_max_bias,
            nis_abort_threshold: c.nis_abort_threshold,
            measurement_timeout: c.measurement_timeout,
            flare_height: c.flare_height,
            flare_speed: c.flare_speed,
            terminal_decel: c.terminal_decel,
            contact_distance: c.contact_distance,
            contact_speed: c.contact_speed,
            contact_time: c.contact_time,
            deck_guard_height: c.deck_guard_height,
            infeasible_persist: c.infeasible_persist,
            clearance_floor: c.clearance_floor,
            watchdog_lead: c.watchdog_lead,
            touchdown_ramp: c.touchdown_ramp,
            idle_thrust: c.idle_thrust,
            safe_height: c.safe_height,
            climb_speed: c.climb_speed,
            climb_accel: c.climb_accel,
            max_attempts: c.max_attempts,
            fit_passes_per_step: c.fit_passes_per_step,
        }
    }
}
