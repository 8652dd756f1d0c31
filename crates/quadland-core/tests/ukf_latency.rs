//! Range latency compensated: a relative distance taken 50 ms before it is delivered.
//!
//! Uncompensated, a 50 ms delay dates the deck A·ω·τ = 0.1·1.885·0.05 = 9.4 mm wrong at
//! its fastest (a phase error ωτ = 0.094 rad): ẑ_d is off by a sinusoid of that amplitude,
//! rms 6.7 mm, on top of the filter's ≈ 3 mm. Compensated, the error must be at the
//! no-latency level. Both comparisons use the same 10 seeds (the same noise): per seed,
//! the rms error from 5 s on; the mean over seeds of (compensated − no latency) must be
//! within 4 standard errors of 0 or below it (Student-t, 9 degrees of freedom: 0.3 %);
//! the uncompensated rms must be worse than the compensated one by more than 4 standard
//! errors of their mean difference (measurably worse), and its excess mean square
//! (raw² − comp², averaged over seeds) must be at least a quarter of the predicted
//! (6.7 mm)² (the phase error adds to the filter's own error, partly cancelling it on
//! some seeds; a quarter leaves room for that, and for a filter that absorbs some of it).
mod ukf_common;
use ukf_common::*;

const T_CONV: f64 = 5.0;

fn rms(latency: f64, comp: f64, seed: u64) -> f64 {
    let mut sc = Scenario::paper(400 + seed);
    sc.latency = latency;
    sc.comp_latency = comp;
    run::<f64>(&sc, Some(16.0)).rms_zd_err_after(T_CONV)
}

#[test]
fn fifty_ms_latency_is_compensated() {
    let (mut diffs, mut worse, mut excess, mut worst) =
        (Vec::new(), Vec::new(), Vec::new(), 0.0f64);
    for seed in 0..10 {
        let none = rms(0.0, 0.0, seed);
        let comp = rms(0.05, 0.05, seed);
        let raw = rms(0.05, 0.0, seed);
        eprintln!(
            "seed {seed}: rms ẑ_d error no latency {:.2} mm, compensated {:.2} mm, \
             uncompensated {:.2} mm",
            1e3 * none,
            1e3 * comp,
            1e3 * raw
        );
        diffs.push(comp - none);
        worse.push(raw - comp);
        excess.push(raw * raw - comp * comp);
        worst = worst.max(comp / none);
    }
    let mean_se = |v: &[f64]| {
        let n = v.len() as f64;
        let m = v.iter().sum::<f64>() / n;
        let sd = (v.iter().map(|d| (d - m).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
        (m, sd / n.sqrt())
    };
    let (m, se) = mean_se(&diffs);
    eprintln!(
        "compensated − none: mean {:.3} mm, se {:.3} mm, worst ratio {worst:.3}",
        1e3 * m,
        1e3 * se
    );
    assert!(
        m <= 4.0 * se,
        "compensated worse than no latency by {m} (se {se})"
    );
    let (mw, sew) = mean_se(&worse);
    eprintln!(
        "uncompensated − compensated: mean {:.3} mm, se {:.3} mm",
        1e3 * mw,
        1e3 * sew
    );
    assert!(
        mw > 4.0 * sew,
        "uncompensated not measurably worse: {mw} (se {sew})"
    );
    let (me, _) = mean_se(&excess);
    let predicted = (0.1f64 * 2.0 * core::f64::consts::PI * 0.3 * 0.05).powi(2) / 2.0;
    eprintln!(
        "excess mean square {:.1} mm², predicted {:.1} mm²",
        1e6 * me,
        1e6 * predicted
    );
    assert!(
        me >= predicted / 4.0,
        "excess {me} < predicted/4 {predicted}"
    );
}

#[test]
fn f32_latency_compensation_runs() {
    let mut sc = Scenario::paper(450);
    sc.latency = 0.05;
    sc.comp_latency = 0.05;
    let st32 = run::<f32>(&sc, Some(16.0));
    let st64 = run::<f64>(&sc, Some(16.0));
    let (a, b) = (st32.rms_zd_err_after(T_CONV), st64.rms_zd_err_after(T_CONV));
    eprintln!("f32 {a} f64 {b}");
    // f32 and f64 agree to well inside the filter's own σ̂_zd (≈ 5 mm): 1 mm.
    assert!((a - b).abs() < 1e-3);
}

#[test]
fn latency_is_validated() {
    use quadland_core::{NoiseDensities, PlatformUkf, PlatformVector, SigmaConfig};
    let x0 = PlatformVector::<f64>::new(2.0, 0.0, 0.0, 0.1, 1.9, 0.0);
    let p0 = quadland_core::PlatformMatrix::<f64>::identity() * 1e-3;
    let d = NoiseDensities {
        accel: 0.01,
        platform: 0.01,
        platform_bandwidth: 0.0,
        omega: 0.005,
        accel_bias: 1e-4,
    };
    let mut u =
        PlatformUkf::from_noise_densities(x0, p0, d, 1e-4, SigmaConfig::default(), None).unwrap();
    for bad in [-0.01, 0.051, f64::NAN] {
        assert_eq!(u.set_latency(bad).unwrap_err().field, "latency");
        assert_eq!(u.latency(), 0.0);
    }
    u.set_latency(0.03).unwrap();
    assert_eq!(u.latency(), 0.03);
}
