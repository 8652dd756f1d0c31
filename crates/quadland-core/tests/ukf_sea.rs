//! A real sea: the UKF on narrow-band random heave (JONSWAP, H_s = 0.6 m, T_p = 8 s,
//! γ = 3.3), synthesised as a sum of 400 sines with random phases and amplitudes
//! √(2 S(ω_k) Δω). The deck noise q_p is derived from the spectrum for the landing
//! horizon H = 2 s (see `NoiseDensities`): q_p² = 2∫S(ω)(1 − cos((ω − ω_p)H)) dω / H
//! (0.059 m/√s here).
//!
//! What is asserted, with the reason for each bound:
//! * The 2 s-ahead prediction of z_d (`PlatformUkf::predict_platform`), sampled every
//!   10 s (≈ the envelope's correlation time 2/Δω, so treated as independent) over 8 seeds
//!   × 12: the mean of (e/σ)² must lie in the 99 % band of χ²(N)/N. This is the claim the
//!   trigger needs: the σ it is given at the landing horizon is honest.
//! * One-step innovations: the mean NIS over each seed's 6000 steps must not exceed
//!   1 + 4·√(2/N) (the filter is not over-confident; 4σ of the mean of N χ²(1) values).
//!   It is expected **below** 1, and is (≈ 0.64): the random walk on (s, c) is rougher
//!   than the sea, whose envelope increments grow as h² (not h) at lags ≪ 2/Δω, so at one
//!   20 ms step the model over-states the deck's change. That is the price of matching the
//!   random walk to the 2 s horizon; not asserted as a two-sided band for that reason.
//! * Not asserted, a known limitation: σ of the predicted deck *velocity* is too small by
//!   ≈ 1.4 (mean (e/σ)² ≈ 1.9), because the spectrum's high-frequency tail weighs ω² more
//!   in velocity than q_p (matched on height) carries. A velocity-matched q_p would be
//!   2∫ω²S(1 − cos((ω − ω_p)H))dω/(ω_p²H).
mod ukf_common;
use quadland_core::{HoverInitConfig, HoverInitializer, NoiseDensities, PlatformUkf};
use quadland_core::{SigmaConfig, hover_bin_length};
use rand::rngs::StdRng;
use rand::{RngExt, SeedableRng};
use rand_distr::{Distribution, StandardNormal};
use std::f64::consts::PI;

const HS: f64 = 0.6;
const TP: f64 = 8.0;
const GAMMA: f64 = 3.3;
const DT: f64 = 0.02;
const SIGMA_Y: f64 = 0.01;
const Q_A: f64 = 0.01;
const H: f64 = 2.0;
const WINDOW: f64 = 30.0;

/// JONSWAP shape (unnormalised): ω⁻⁵ exp(−1.25 (ω_p/ω)⁴) γ^r.
fn jonswap(w: f64) -> f64 {
    let wp = 2.0 * PI / TP;
    let sigma = if w <= wp { 0.07 } else { 0.09 };
    let r = (-(w - wp).powi(2) / (2.0 * sigma * sigma * wp * wp)).exp();
    w.powi(-5) * (-1.25 * (wp / w).powi(4)).exp() * GAMMA.powf(r)
}

struct Sea {
    comps: Vec<(f64, f64, f64)>, // (amplitude, ω, phase)
}

impl Sea {
    fn new(seed: u64) -> Self {
        let mut rng = StdRng::seed_from_u64(seed);
        let (w0, w1, n) = (0.3, 3.0, 400);
        let dw = (w1 - w0) / n as f64;
        let raw: Vec<(f64, f64)> = (0..n)
            .map(|k| {
                let w = w0 + dw * (k as f64 + rng.random::<f64>());
                (w, jonswap(w) * dw)
            })
            .collect();
        let m0_raw: f64 = raw.iter().map(|r| r.1).sum();
        let m0 = (HS / 4.0).powi(2);
        let comps = raw
            .iter()
            .map(|&(w, sdw)| {
                (
                    (2.0 * sdw * m0 / m0_raw).sqrt(),
                    w,
                    2.0 * PI * rng.random::<f64>(),
                )
            })
            .collect();
        Self { comps }
    }
    fn zd(&self, t: f64) -> (f64,) {
        (self
            .comps
            .iter()
            .map(|&(a, w, p)| a * (w * t + p).sin())
            .sum(),)
    }
}

/// q_p² = 2∫S(1 − cos((ω − ω_p)H))dω/H with S normalised to m0, by quadrature.
fn q_platform() -> f64 {
    let wp = 2.0 * PI / TP;
    let (w0, w1, n) = (0.2, 4.0, 40_000);
    let dw = (w1 - w0) / n as f64;
    let (mut m0, mut inc) = (0.0, 0.0);
    for k in 0..n {
        let w = w0 + dw * (k as f64 + 0.5);
        let s = jonswap(w) * dw;
        m0 += s;
        inc += s * (1.0 - ((w - wp) * H).cos());
    }
    let scale = (HS / 4.0).powi(2) / m0;
    (2.0 * inc * scale / H).sqrt()
}

struct Result {
    nis: Vec<f64>,
    pred: Vec<(f64, f64)>, // (e_zd, σ_zd) of 2 s predictions
}

fn run(seed: u64, qp: f64) -> Result {
    let sea = Sea::new(seed);
    let mut rng = StdRng::seed_from_u64(seed + 1_000);
    let n_total = ((WINDOW + 150.0) / DT) as usize;
    let mut meas = Vec::with_capacity(n_total);
    for k in 1..=n_total {
        let t = k as f64 * DT;
        let na: f64 = StandardNormal.sample(&mut rng);
        let ny: f64 = StandardNormal.sample(&mut rng);
        meas.push((t, Q_A / DT.sqrt() * na, 2.0 - sea.zd(t).0 + SIGMA_Y * ny));
    }
    let mut cfg = HoverInitConfig::new(hover_bin_length(WINDOW), Q_A);
    cfg.f_min = 1.0 / WINDOW;
    let mut init = HoverInitializer::<f64, 256>::new(cfg).unwrap();
    let nh = ((WINDOW + 1.0) / DT) as usize; // the span counts from the first bin's end
    for &(_, a, y) in &meas[..nh] {
        init.push_timed(DT, a, Some(y)).unwrap();
    }
    let fit = init.fit().expect("hover fit on the sea");
    let dens = NoiseDensities {
        accel: Q_A,
        platform: qp,
        platform_bandwidth: 0.0,
        omega: 0.005,
        accel_bias: 1e-4,
    };
    let mut ukf = PlatformUkf::from_noise_densities(
        fit.x0,
        fit.p0,
        dens,
        SIGMA_Y * SIGMA_Y,
        SigmaConfig::default(),
        Some(16.0),
    )
    .unwrap();
    let mut out = Result {
        nis: Vec::new(),
        pred: Vec::new(),
    };
    for (i, &(t, a, y)) in meas[nh..].iter().enumerate() {
        ukf.predict(DT, a).unwrap();
        let inn = ukf.update(y).unwrap();
        if t < WINDOW + 30.0 {
            continue; // burn-in
        }
        out.nis.push(inn.nis);
        if i % (10.0 / DT) as usize == 0 && t + H <= WINDOW + 150.0 {
            let (st, sz, _) = ukf.predict_platform(H).unwrap();
            out.pred.push((st.zd() - sea.zd(t + H).0, sz));
        }
    }
    out
}

#[test]
fn narrow_band_sea_is_tracked_consistently() {
    let qp = q_platform();
    eprintln!("q_p from the spectrum for H = {H} s: {qp:.4} m/√s");
    assert!((qp - 0.0587).abs() < 5e-4, "q_p {qp}");
    let mut pred_all = Vec::new();
    for seed in 0..8 {
        let r = run(seed, qp);
        let n = r.nis.len() as f64;
        let m = r.nis.iter().sum::<f64>() / n;
        let hi = 1.0 + 4.0 * (2.0 / n).sqrt();
        eprintln!("seed {seed}: mean NIS {m:.3} over {n} (≤ {hi:.3})");
        assert!(m <= hi, "seed {seed}: over-confident, mean NIS {m}");
        pred_all.extend(r.pred);
    }
    let n = pred_all.len() as f64;
    assert_eq!(n, 96.0);
    let msz = pred_all.iter().map(|p| (p.0 / p.1).powi(2)).sum::<f64>() / n;
    let rms_e = (pred_all.iter().map(|p| p.0 * p.0).sum::<f64>() / n).sqrt();
    let rms_s = (pred_all.iter().map(|p| p.1 * p.1).sum::<f64>() / n).sqrt();
    // 99 % band of χ²(N)/N by Wilson–Hilferty (z = 2.5758).
    let wh = |z: f64| {
        let a = 2.0 / (9.0 * n);
        (1.0 - a + z * a.sqrt()).powi(3)
    };
    let (lo, hi) = (wh(-2.5758), wh(2.5758));
    eprintln!(
        "2 s predictions: {n} samples, mean (e/σ)² {msz:.3} in [{lo:.3}, {hi:.3}]; \
         rms error {rms_e:.4} m, rms σ {rms_s:.4} m (deck σ {:.3} m)",
        HS / 4.0
    );
    assert!(
        (lo..=hi).contains(&msz),
        "2 s prediction σ inconsistent: {msz}"
    );
}

/// At horizon 0 the prediction is the estimate: σ_zd = √P33 exactly (the UT of a linear
/// map is exact); the mean is the rotated mean at any horizon; the σ grows with the
/// horizon; a negative or NaN horizon is refused.
#[test]
fn predict_platform_at_zero_horizon_is_the_estimate() {
    use quadland_core::{PlatformMatrix, PlatformVector};
    let x0 = PlatformVector::<f64>::new(2.0, 0.0, 0.05, 0.08, 1.9, 0.0);
    let p0 = PlatformMatrix::<f64>::from_diagonal(&PlatformVector::<f64>::new(
        1e-4, 1e-4, 1e-5, 2e-5, 1e-4, 1e-4,
    ));
    let d = NoiseDensities {
        accel: 0.01,
        platform: 0.01,
        platform_bandwidth: 0.0,
        omega: 0.005,
        accel_bias: 1e-4,
    };
    let u =
        PlatformUkf::from_noise_densities(x0, p0, d, 1e-4, SigmaConfig::default(), None).unwrap();
    let (st, sz, sv) = u.predict_platform(0.0).unwrap();
    let e = u.estimate();
    assert!((sz - e.sigma_zd).abs() < 1e-15);
    // σ of c·ω: with a diagonal P the sigma points lie on its axes, where c·ω is linear in
    // each, so the UT equals the first-order σ of `MotionEstimate` (it misses the cross
    // term P44·P55, like any 2n + 1 point set).
    let lin = e.sigma_zd_dot;
    assert!((sv - lin).abs() < 1e-12 * lin, "{sv} vs {lin}");
    assert_eq!(st, u.platform_state());
    let mut last = sz;
    for h in [0.5, 1.0, 2.0, 3.0] {
        let (st, sz, _) = u.predict_platform(h).unwrap();
        assert_eq!(st, u.platform_state().advanced(h));
        assert!(sz > last);
        last = sz;
    }
    assert!(u.predict_platform(-1.0).is_err());
    assert!(u.predict_platform(f64::NAN).is_err());
}
