//! Shared truth simulator for the `ukf_*` tests.
//!
//! The UAV hovers at 2 m above the platform's mean height while drifting slowly
//! (z = 2 + 0.05·sin(0.4 t), so its true acceleration is known analytically); the platform
//! follows eq. (20): z_d = A sin(2π f t + φ0) with A = 0.1 m, f = 0.3 Hz. The accelerometer
//! reports the true acceleration at the middle of each step plus a constant bias
//! `accel_bias` (0 unless a test sets it) plus white noise of density `q_accel` (per-sample
//! σ = q_accel/√dt); the relative distance y = z − z_d has
//! white noise σ_y, may drop out or carry outliers.
#![allow(dead_code)]

use quadland_core::SigmaConfig;
use quadland_core::scalar::{Real, lit, to_f64};
use quadland_core::{HoverFit, HoverInitConfig, HoverInitializer};
use quadland_core::{NoiseDensities, PlatformUkf};
use rand::rngs::StdRng;
use rand::{RngExt, SeedableRng};
use rand_distr::{Distribution, StandardNormal};

/// Hover window capacity used by the tests: 12 s at 50 Hz.
pub const W: usize = 600;

#[derive(Debug, Clone, Copy)]
pub struct Scenario {
    pub dt: f64,
    pub amp: f64,
    pub freq: f64,
    pub phase0: f64,
    pub sigma_y: f64,
    pub q_accel: f64,
    /// Constant accelerometer bias, m/s² (measured = true + bias).
    pub accel_bias: f64,
    /// Age of each relative distance when delivered, s (the truth's latency).
    pub latency: f64,
    /// Latency the estimator is configured to compensate, s.
    pub comp_latency: f64,
    pub hover_secs: f64,
    pub run_secs: f64,
    pub dropout: f64,
    pub outlier_prob: f64,
    pub outlier_size: f64,
    pub seed: u64,
}

impl Scenario {
    /// The paper's platform (eq. 20), 50 Hz, σ_y = 1 cm, q_a = 0.02 m/s²/√Hz.
    pub fn paper(seed: u64) -> Self {
        Self {
            dt: 0.02,
            amp: 0.1,
            freq: 0.3,
            phase0: 0.7,
            sigma_y: 0.01,
            q_accel: 0.02,
            accel_bias: 0.0,
            latency: 0.0,
            comp_latency: 0.0,
            hover_secs: 12.0,
            run_secs: 30.0,
            dropout: 0.0,
            outlier_prob: 0.0,
            outlier_size: 1.0,
            seed,
        }
    }

    pub fn densities<T: Real>(&self) -> NoiseDensities<T> {
        NoiseDensities {
            accel: lit(self.q_accel),
            platform: lit(1e-3),
            platform_bandwidth: lit(0.0),
            omega: lit(1e-3),
            accel_bias: lit(1e-4),
        }
    }
}

#[derive(Debug, Clone, Copy)]
pub struct Step {
    /// Time at the end of the step (when y was measured), s.
    pub t: f64,
    /// Measured acceleration over the step, m/s².
    pub accel: f64,
    /// Measured relative distance, m (None = dropout).
    pub y: Option<f64>,
    pub outlier: bool,
    pub z: f64,
    pub z_dot: f64,
    pub zd: f64,
    pub zd_dot: f64,
    pub zd_ddot: f64,
}

pub fn generate(sc: &Scenario) -> Vec<Step> {
    let mut rng = StdRng::seed_from_u64(sc.seed);
    let n = ((sc.hover_secs + sc.run_secs) / sc.dt).round() as usize;
    let w = 2.0 * core::f64::consts::PI * sc.freq;
    let mut out = Vec::with_capacity(n);
    for k in 1..=n {
        let t = k as f64 * sc.dt;
        let tm = t - 0.5 * sc.dt;
        let a_true = -0.05 * 0.16 * (0.4 * tm).sin();
        let na: f64 = StandardNormal.sample(&mut rng);
        let accel = a_true + sc.accel_bias + na * sc.q_accel / sc.dt.sqrt();
        let z = 2.0 + 0.05 * (0.4 * t).sin();
        let z_dot = 0.05 * 0.4 * (0.4 * t).cos();
        let ph = w * t + sc.phase0;
        let (zd, zd_dot, zd_ddot) = (
            sc.amp * ph.sin(),
            sc.amp * w * ph.cos(),
            -sc.amp * w * w * ph.sin(),
        );
        let ny: f64 = StandardNormal.sample(&mut rng);
        let drop = rng.random::<f64>() < sc.dropout;
        let outlier = rng.random::<f64>() < sc.outlier_prob;
        let sign = if rng.random::<bool>() { 1.0 } else { -1.0 };
        // The relative distance delivered at t was taken at t − latency.
        let tl = t - sc.latency;
        let y_true = 2.0 + 0.05 * (0.4 * tl).sin() - sc.amp * (w * tl + sc.phase0).sin();
        let mut y = y_true + sc.sigma_y * ny;
        if outlier {
            y += sign * sc.outlier_size;
        }
        out.push(Step {
            t,
            accel,
            y: (!drop).then_some(y),
            outlier: outlier && !drop,
            z,
            z_dot,
            zd,
            zd_dot,
            zd_ddot,
        });
    }
    out
}

/// Fits the hover window (the first `hover_secs`).
pub fn hover_fit<T: Real>(sc: &Scenario, steps: &[Step]) -> HoverFit<T> {
    let mut cfg = HoverInitConfig::new(lit::<T>(sc.dt), lit(sc.q_accel));
    cfg.f_min = lit(0.1);
    cfg.latency = lit(sc.comp_latency);
    let mut init = HoverInitializer::<T, W>::new(cfg).expect("config");
    let nh = (sc.hover_secs / sc.dt).round() as usize;
    for s in &steps[..nh] {
        init.push(lit(s.accel), s.y.map(lit)).expect("push");
    }
    init.fit().expect("hover fit")
}

#[derive(Debug, Clone, Default)]
pub struct RunStats {
    /// (t since init, |ẑ_d − z_d|, σ̂_zd, |ẑ − z|, |ż̂_d − ż_d|)
    pub trace: Vec<(f64, f64, f64, f64, f64)>,
    /// (t since init, ẑ_d − z_d, b̂ − b, σ̂_b)
    pub bias: Vec<(f64, f64, f64, f64)>,
    pub outliers: usize,
    pub outliers_rejected: usize,
    pub nominal: usize,
    pub nominal_rejected: usize,
}

impl RunStats {
    /// Largest |ẑ_d − z_d| from `t0` s after init on.
    pub fn max_zd_err_after(&self, t0: f64) -> f64 {
        self.trace
            .iter()
            .filter(|r| r.0 >= t0)
            .map(|r| r.1)
            .fold(0.0, f64::max)
    }
    pub fn rms_zd_err_after(&self, t0: f64) -> f64 {
        let v: Vec<f64> = self
            .trace
            .iter()
            .filter(|r| r.0 >= t0)
            .map(|r| r.1 * r.1)
            .collect();
        (v.iter().sum::<f64>() / v.len() as f64).sqrt()
    }
    /// Largest σ̂_zd from `t0` on.
    pub fn max_sigma_after(&self, t0: f64) -> f64 {
        self.trace
            .iter()
            .filter(|r| r.0 >= t0)
            .map(|r| r.2)
            .fold(0.0, f64::max)
    }
    /// First time after which |ẑ_d − z_d| stays ≤ `bound`.
    pub fn settle_time(&self, bound: f64) -> f64 {
        let mut last_bad = 0.0;
        for r in &self.trace {
            if r.1 > bound {
                last_bad = r.0;
            }
        }
        last_bad
    }
}

/// Hover-window init, then the filter over the rest of the run.
pub fn run<T: Real>(sc: &Scenario, gate: Option<T>) -> RunStats {
    let steps = generate(sc);
    run_steps(sc, &steps, &steps, gate)
}

/// Hover-window init from `hover` (its first `hover_secs`), then the filter over the rest
/// of `steps`.
pub fn run_steps<T: Real>(
    sc: &Scenario,
    hover: &[Step],
    steps: &[Step],
    gate: Option<T>,
) -> RunStats {
    let fit = hover_fit::<T>(sc, hover);
    let mut ukf = PlatformUkf::<T>::from_noise_densities(
        fit.x0,
        fit.p0,
        sc.densities(),
        lit(sc.sigma_y * sc.sigma_y),
        SigmaConfig::default(),
        gate,
    )
    .and_then(|u| u.with_latency(lit(sc.comp_latency)))
    .expect("ukf");
    let nh = (sc.hover_secs / sc.dt).round() as usize;
    let t_init = steps[nh - 1].t;
    let mut st = RunStats::default();
    for s in &steps[nh..] {
        ukf.predict(lit(sc.dt), lit(s.accel)).expect("predict");
        if let Some(y) = s.y {
            let inn = ukf.update(lit(y)).expect("update");
            if s.outlier {
                st.outliers += 1;
                st.outliers_rejected += usize::from(!inn.accepted);
            } else {
                st.nominal += 1;
                st.nominal_rejected += usize::from(!inn.accepted);
            }
        }
        let e = ukf.estimate();
        st.bias.push((
            s.t - t_init,
            to_f64(e.zd) - s.zd,
            to_f64(e.accel_bias) - sc.accel_bias,
            to_f64(e.sigma_accel_bias),
        ));
        st.trace.push((
            s.t - t_init,
            (to_f64(e.zd) - s.zd).abs(),
            to_f64(e.sigma_zd),
            (to_f64(e.z) - s.z).abs(),
            (to_f64(e.zd_dot) - s.zd_dot).abs(),
        ));
    }
    st
}
