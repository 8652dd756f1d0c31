//! The truth platform: exact derivatives, the JONSWAP sampling, serde, validation.

use quadland_sim::SimError;
use quadland_sim::platform::{JonswapSpectrum, Platform, PlatformSpec, Sinusoid};

fn three_sines() -> Platform {
    let spec = PlatformSpec::Sinusoids {
        components: vec![
            Sinusoid {
                amplitude: 0.1,
                freq_hz: 0.3,
                phase: 0.0,
            },
            Sinusoid {
                amplitude: 0.05,
                freq_hz: 0.71,
                phase: 1.2,
            },
            Sinusoid {
                amplitude: -0.02,
                freq_hz: 1.9,
                phase: -2.5,
            },
        ],
    };
    Platform::new(&spec, 0).unwrap()
}

#[test]
fn derivatives_match_finite_differences() {
    let p = three_sines();
    let h = 1e-5;
    for i in 0..200 {
        let t = i as f64 * 0.137;
        let fd1 = (p.zd(t + h) - p.zd(t - h)) / (2.0 * h);
        let fd2 = (p.zd_dot(t + h) - p.zd_dot(t - h)) / (2.0 * h);
        assert!((fd1 - p.zd_dot(t)).abs() < 1e-8, "t = {t}");
        assert!((fd2 - p.zd_ddot(t)).abs() < 1e-7, "t = {t}");
        let m = p.motion(t);
        assert!((m.zd - p.zd(t)).abs() < 1e-15);
        assert!((m.zd_dot - p.zd_dot(t)).abs() < 1e-14);
        assert!((m.zd_ddot - p.zd_ddot(t)).abs() < 1e-13);
    }
    let b = p.peak_bounds();
    assert!((b.zd - 0.17).abs() < 1e-15);
}

#[test]
fn paper_eq20_and_still() {
    let p = Platform::new(&PlatformSpec::default(), 0).unwrap();
    let w = 2.0 * std::f64::consts::PI * 0.3;
    for t in [0.0, 0.4, 1.7] {
        assert!((p.zd(t) - 0.1 * (w * t).sin()).abs() < 1e-15);
    }
    let still = Platform::new(&PlatformSpec::Still, 0).unwrap();
    let m = still.motion(12.3);
    assert_eq!((m.zd, m.zd_dot, m.zd_ddot), (0.0, 0.0, 0.0));
    assert_eq!(still.variance(), 0.0);
}

fn jonswap(seed: Option<u64>) -> PlatformSpec {
    PlatformSpec::Jonswap {
        hs: 2.0,
        tp: 8.0,
        gamma: 3.3,
        n_components: 256,
        f_min: None,
        f_max: None,
        seed,
    }
}

/// The Pierson–Moskowitz spectrum (γ = 1) has a closed form whose integral is exactly
/// (H_s/4)²: S(f) = (5/16)·H_s²·f_p⁴·f⁻⁵·exp(−(5/4)(f_p/f)⁴). The code normalises its shape
/// by a Simpson integral over [0.2, 60]·f_p; the neglected tail above 60·f_p is
/// (1/4)·60⁻⁴·(5/4) ≈ 2.4e-8 of m0 and Simpson's error on 20 000 panels is far smaller, so
/// the two agree to 1e-6 at every frequency, not only in their integral.
#[test]
fn pierson_moskowitz_matches_its_closed_form() {
    let (hs, tp) = (2.0_f64, 8.0_f64);
    let fp = 1.0 / tp;
    let spectrum = JonswapSpectrum::new(hs, tp, 1.0);
    let pm =
        |f: f64| 5.0 / 16.0 * hs * hs * fp.powi(4) * f.powi(-5) * (-1.25 * (fp / f).powi(4)).exp();
    for k in [0.6, 0.8, 0.95, 1.0, 1.05, 1.2, 1.5, 2.0, 3.0, 4.0] {
        let f = k * fp;
        let (got, want) = (spectrum.density(f), pm(f));
        assert!(
            (got / want - 1.0).abs() < 1e-6,
            "f = {k}·f_p: {got} vs {want}"
        );
    }
}

/// JONSWAP in DNV-RP-C205's closed form: S_J(f) = A_γ·S_PM(f)·γ^r,
/// r = exp(−(f − f_p)²/(2σ²f_p²)), σ = 0.07 below f_p and 0.09 above, with the normalising
/// factor A_γ = 1 − 0.287·ln γ. That factor is an approximation of the exact normaliser
/// (the code's): its error grows with γ, to ≈ 1.8 % at γ = 7; the band is 2.5 %. The shape
/// itself (σ switching at f_p, the γ^r peak) must agree exactly: the ratio of the two at
/// any f is the same constant (checked to 1e-9 across frequencies on both sides of f_p).
#[test]
fn jonswap_matches_the_dnv_closed_form() {
    let (hs, tp) = (1.5_f64, 10.0_f64);
    let fp = 1.0 / tp;
    for gamma in [2.0_f64, 3.3, 5.0, 7.0] {
        let spectrum = JonswapSpectrum::new(hs, tp, gamma);
        let closed = |f: f64| {
            let sigma = if f <= fp { 0.07 } else { 0.09 };
            let r = (-(f - fp).powi(2) / (2.0 * sigma * sigma * fp * fp)).exp();
            let pm =
                5.0 / 16.0 * hs * hs * fp.powi(4) * f.powi(-5) * (-1.25 * (fp / f).powi(4)).exp();
            (1.0 - 0.287 * gamma.ln()) * pm * gamma.powf(r)
        };
        let ratio0 = spectrum.density(fp) / closed(fp);
        assert!((ratio0 - 1.0).abs() < 0.025, "γ = {gamma}: ratio {ratio0}");
        for k in [0.7, 0.9, 0.97, 1.03, 1.1, 1.3, 2.0, 3.5] {
            let ratio = spectrum.density(k * fp) / closed(k * fp);
            assert!(
                (ratio / ratio0 - 1.0).abs() < 1e-9,
                "γ = {gamma}, f = {k}·f_p: {ratio} vs {ratio0}"
            );
        }
    }
}

/// Swell plus wind sea: two independent seas, so the variance adds: Σ A_i²/2 is within the
/// band-truncation and Riemann-sum error (3 %, see below) of (H_s,1² + H_s,2²)/16, and the
/// components sit in the two bands [0.5, 4]·f_p.
#[test]
fn swell_and_wind_sea_variances_add() {
    use quadland_sim::platform::SeaState;
    let spec = PlatformSpec::SwellAndWindSea {
        swell: SeaState {
            hs: 0.4,
            tp: 12.0,
            gamma: 5.0,
        },
        wind_sea: SeaState {
            hs: 0.3,
            tp: 5.0,
            gamma: 3.3,
        },
        n_components: 256,
        seed: None,
    };
    let p = Platform::new(&spec, 3).unwrap();
    assert_eq!(p.components().len(), 512);
    let m0 = (0.4_f64.powi(2) + 0.3_f64.powi(2)) / 16.0;
    assert!(
        (p.variance() / m0 - 1.0).abs() < 0.03,
        "{} vs {m0}",
        p.variance()
    );
    let (swell, wind) = p.components().split_at(256);
    assert!(
        swell
            .iter()
            .all(|c| c.freq_hz >= 0.5 / 12.0 && c.freq_hz <= 4.0 / 12.0)
    );
    assert!(
        wind.iter()
            .all(|c| c.freq_hz >= 0.5 / 5.0 && c.freq_hz <= 4.0 / 5.0)
    );
    let bad = PlatformSpec::SwellAndWindSea {
        swell: SeaState {
            hs: 0.4,
            tp: 12.0,
            gamma: 0.5,
        },
        wind_sea: SeaState {
            hs: 0.3,
            tp: 5.0,
            gamma: 3.3,
        },
        n_components: 16,
        seed: None,
    };
    assert_eq!(bad.validate().unwrap_err().field, "platform.swell.gamma");
}

/// The sampled sea has deterministic amplitudes A_i = √(2 S(f_i) Δf) and random phases, so
/// its time-averaged variance is Σ A_i²/2 exactly: a Riemann sum (at jittered points) of
/// ∫ S df over the band [0.5 f_p, 4 f_p]. The band misses ≈ 0.5 % of m0 = (H_s/4)² (the
/// f⁻⁵ tail above 4 f_p holds ≈ (5/4)·4⁻⁴ of it, the region below 0.5 f_p ≈ e⁻²⁰), and the
/// jittered Riemann sum of 256 bins over a smooth spectrum is within a fraction of a
/// percent: 3 % is a generous band. A finite time record of length T adds cross terms
/// A_i A_j cos(…) that average out like 1/(π T |f_i − f_j|); over an hour (T·Δf ≈ 6 for
/// the neighbours, and random signs across ~n pairs) they stay well below 5 %.
#[test]
fn jonswap_variance_is_hs_over_4_squared() {
    let m0 = (2.0_f64 / 4.0).powi(2);
    for seed in [1, 2, 3] {
        let p = Platform::new(&jonswap(None), seed).unwrap();
        assert_eq!(p.components().len(), 256);
        let var = p.variance();
        assert!((var / m0 - 1.0).abs() < 0.03, "seed {seed}: {var} vs {m0}");
        let (dt, n) = (0.25, 14_400); // one hour
        let mean_sq: f64 = (0..n).map(|i| p.zd(i as f64 * dt).powi(2)).sum::<f64>() / n as f64;
        eprintln!(
            "seed {seed}: sum A^2/2 / m0 = {:.4}, hour average / sum = {:.4}",
            var / m0,
            mean_sq / var
        );
        assert!(
            (mean_sq / var - 1.0).abs() < 0.05,
            "seed {seed}: {mean_sq} vs {var}"
        );
    }
}

#[test]
fn jonswap_is_seeded() {
    let a = Platform::new(&jonswap(None), 7).unwrap();
    let b = Platform::new(&jonswap(None), 7).unwrap();
    let c = Platform::new(&jonswap(None), 8).unwrap();
    assert_eq!(a, b);
    assert_ne!(a, c);
    // A seed in the spec wins over the run seed.
    let d = Platform::new(&jonswap(Some(7)), 99).unwrap();
    assert_eq!(a, d);
    // Frequencies stay inside the band, one per bin, in order.
    let fp = 1.0 / 8.0;
    let f: Vec<f64> = a.components().iter().map(|c| c.freq_hz).collect();
    assert!(f.windows(2).all(|w| w[0] < w[1]));
    assert!(f[0] >= 0.5 * fp && f[255] <= 4.0 * fp);
}

#[test]
fn spec_from_toml() {
    #[derive(serde::Deserialize)]
    struct Scenario {
        platform: PlatformSpec,
    }
    let s: Scenario = toml::from_str(
        "[platform]\nkind = \"sinusoids\"\ncomponents = [{ amplitude = 0.1, freq_hz = 0.3 }]\n",
    )
    .unwrap();
    assert_eq!(s.platform, PlatformSpec::paper_eq20());
    let s: Scenario =
        toml::from_str("[platform]\nkind = \"jonswap\"\nhs = 2.0\ntp = 8.0\n").unwrap();
    assert_eq!(s.platform, jonswap(None).with_n(128));
    let s: Scenario = toml::from_str("[platform]\nkind = \"still\"\n").unwrap();
    assert_eq!(s.platform, PlatformSpec::Still);
    assert!(toml::from_str::<Scenario>("[platform]\nkind = \"waves\"\n").is_err());
    // And back.
    let text = toml::to_string(&Scenario2 {
        platform: jonswap(Some(3)),
    })
    .unwrap();
    assert!(text.contains("kind = \"jonswap\""), "{text}");

    #[derive(serde::Serialize)]
    struct Scenario2 {
        platform: PlatformSpec,
    }
}

trait WithN {
    fn with_n(self, n: usize) -> Self;
}

impl WithN for PlatformSpec {
    fn with_n(self, n: usize) -> Self {
        match self {
            PlatformSpec::Jonswap {
                hs,
                tp,
                gamma,
                f_min,
                f_max,
                seed,
                ..
            } => PlatformSpec::Jonswap {
                hs,
                tp,
                gamma,
                n_components: n,
                f_min,
                f_max,
                seed,
            },
            other => other,
        }
    }
}

#[test]
fn validate_names_field() {
    let field = |spec: PlatformSpec| match Platform::new(&spec, 0) {
        Err(SimError::Config(e)) => e.field,
        other => panic!("expected a config error, got {other:?}"),
    };
    let j = |hs: f64, gamma: f64, n: usize, f_min: Option<f64>, f_max: Option<f64>| {
        PlatformSpec::Jonswap {
            hs,
            tp: 8.0,
            gamma,
            n_components: n,
            f_min,
            f_max,
            seed: None,
        }
    };
    assert_eq!(field(j(0.0, 3.3, 64, None, None)), "platform.hs");
    assert_eq!(field(j(1.0, 0.9, 64, None, None)), "platform.gamma");
    assert_eq!(field(j(1.0, 3.3, 0, None, None)), "platform.n_components");
    assert_eq!(
        field(j(1.0, 3.3, 64, Some(0.3), Some(0.2))),
        "platform.f_max"
    );
    assert_eq!(field(j(1.0, 3.3, 64, Some(-0.1), None)), "platform.f_min");
    assert_eq!(
        field(PlatformSpec::Sinusoids { components: vec![] }),
        "platform.components"
    );
    let nan = Sinusoid {
        amplitude: f64::NAN,
        freq_hz: 0.3,
        phase: 0.0,
    };
    assert_eq!(
        field(PlatformSpec::Sinusoids {
            components: vec![nan]
        }),
        "platform.components.amplitude"
    );
}
