//! Sensors: seeded reproducibility, noise level, dropouts, bursts, latency, rates, bias.

use quadland_sim::SimError;
use quadland_sim::sensors::{
    AccelConfig, Accelerometer, DistanceSensor, DistanceSensorConfig, SensorConfig, Sensors,
};

const DT: f64 = 0.02; // the paper's 50 Hz loop

fn distance(
    p: DistanceSensorConfig,
    seed: u64,
    n: usize,
    truth: impl Fn(usize) -> f64,
) -> Vec<Option<f64>> {
    let mut s = DistanceSensor::new(p, seed).unwrap();
    (0..n)
        .map(|k| s.update(k as f64 * DT, truth(k)).unwrap())
        .collect()
}

fn at_50hz() -> DistanceSensorConfig {
    DistanceSensorConfig {
        rate_hz: 50.0,
        ..DistanceSensorConfig::default()
    }
}

#[test]
fn seeded_runs_replay() {
    let p = SensorConfig {
        distance: DistanceSensorConfig {
            dropout_prob: 0.1,
            latency: 0.03,
            ..at_50hz()
        },
        accel: AccelConfig {
            bias: 0.1,
            ..AccelConfig::default()
        },
    };
    let run = |seed| {
        let mut s = Sensors::new(&p, seed).unwrap();
        (0..500)
            .map(|k| s.update(k as f64 * DT, 1.0, -0.5).unwrap())
            .collect::<Vec<_>>()
    };
    assert_eq!(run(5), run(5));
    assert_ne!(run(5), run(6));
    // The accelerometer's noise does not depend on the distance sensor's settings.
    let accel_only = |dist: DistanceSensorConfig| {
        let mut s = Sensors::new(
            &SensorConfig {
                distance: dist,
                ..p
            },
            5,
        )
        .unwrap();
        (0..100)
            .map(|k| s.update(k as f64 * DT, 1.0, -0.5).unwrap().accel)
            .collect::<Vec<_>>()
    };
    assert_eq!(
        accel_only(p.distance),
        accel_only(DistanceSensorConfig::default())
    );
}

/// With the mean known (the truth), N·s²/σ² ~ χ²_N: mean N, standard deviation √(2N).
/// A ±5√(2N) band is a < 1e-6 false-alarm rate (and the test is deterministic anyway).
#[test]
fn noise_std_within_chi_square_band() {
    let n = 20_000;
    let sigma = 0.01;
    let ys = distance(
        DistanceSensorConfig {
            noise_std: sigma,
            ..at_50hz()
        },
        11,
        n,
        |k| k as f64 * 1e-3,
    );
    let chi2: f64 = ys
        .iter()
        .enumerate()
        .map(|(k, y)| ((y.unwrap() - k as f64 * 1e-3) / sigma).powi(2))
        .sum();
    let nf = n as f64;
    assert!(
        (chi2 - nf).abs() < 5.0 * (2.0 * nf).sqrt(),
        "chi2 = {chi2}, N = {n}"
    );

    // Accelerometer at the call rate: noise and bias.
    let (sigma, bias) = (0.05, 0.2);
    let mut acc = Accelerometer::new(
        AccelConfig {
            rate_hz: 50.0,
            noise_std: sigma,
            bias,
        },
        11,
    )
    .unwrap();
    let e: Vec<f64> = (0..n)
        .map(|k| acc.update(k as f64 * DT, 1.0).unwrap() - 1.0 - bias)
        .collect();
    let chi2: f64 = e.iter().map(|x| (x / sigma).powi(2)).sum();
    assert!(
        (chi2 - nf).abs() < 5.0 * (2.0 * nf).sqrt(),
        "accel chi2 = {chi2}"
    );
    let mean = e.iter().sum::<f64>() / nf;
    assert!(mean.abs() < 5.0 * sigma / nf.sqrt(), "bias off by {mean}");
}

/// Dropped samples ~ Binomial(N, p): mean Np, standard deviation √(Np(1−p)); ±5σ band.
#[test]
fn dropout_fraction_within_binomial_band() {
    let (n, p) = (20_000, 0.2);
    let ys = distance(
        DistanceSensorConfig {
            dropout_prob: p,
            ..at_50hz()
        },
        3,
        n,
        |_| 1.0,
    );
    let dropped = ys.iter().filter(|y| y.is_none()).count() as f64;
    let (mean, sd) = (n as f64 * p, (n as f64 * p * (1.0 - p)).sqrt());
    assert!(
        (dropped - mean).abs() < 5.0 * sd,
        "dropped {dropped}, expected {mean} ± {sd}"
    );
}

/// A burst starts with probability q at each sample outside a burst and loses L samples:
/// the lost fraction is L·q/(1 + (L−1)·q) and every run of losses is a multiple of L.
#[test]
fn bursts_have_their_length_and_rate() {
    let (n, q, len) = (50_000, 0.01, 5);
    let p = DistanceSensorConfig {
        burst_prob: q,
        burst_len: len,
        ..at_50hz()
    };
    let ys = distance(p, 9, n, |_| 1.0);
    let mut runs = Vec::new();
    let mut run = 0;
    for y in &ys {
        if y.is_none() {
            run += 1;
        } else if run > 0 {
            runs.push(run);
            run = 0;
        }
    }
    assert!(
        !runs.is_empty() && runs.iter().all(|r| r % len == 0),
        "{runs:?}"
    );
    let lost = ys.iter().filter(|y| y.is_none()).count() as f64 / n as f64;
    let l = len as f64;
    let want = l * q / (1.0 + (l - 1.0) * q);
    assert!(
        (lost / want - 1.0).abs() < 0.2,
        "lost {lost}, expected {want}"
    );
}

#[test]
fn dropouts_keep_the_noise_of_the_other_samples() {
    let base = DistanceSensorConfig {
        noise_std: 0.01,
        ..at_50hz()
    };
    let clean = distance(base, 4, 1000, |_| 0.0);
    let lossy = distance(
        DistanceSensorConfig {
            dropout_prob: 0.3,
            ..base
        },
        4,
        1000,
        |_| 0.0,
    );
    for (a, b) in clean.iter().zip(&lossy) {
        if let Some(b) = b {
            assert_eq!(Some(*b), *a);
        }
    }
}

#[test]
fn latency_is_exact() {
    let truth = |k: usize| 2.0 + 0.01 * k as f64;
    // 3 periods of 20 ms.
    let ys = distance(
        DistanceSensorConfig {
            noise_std: 0.0,
            latency: 0.06,
            ..at_50hz()
        },
        1,
        100,
        truth,
    );
    assert!(ys[..3].iter().all(Option::is_none));
    for (k, y) in ys.iter().enumerate().skip(3) {
        assert_eq!(*y, Some(truth(k - 3)), "k = {k}");
    }
    // 50 ms is not a multiple of the period: delivered at the first call at or after it.
    let ys = distance(
        DistanceSensorConfig {
            noise_std: 0.0,
            latency: 0.05,
            ..at_50hz()
        },
        1,
        100,
        truth,
    );
    assert!(ys[..3].iter().all(Option::is_none));
    assert_eq!(ys[3], Some(truth(0)));
    // The sample time is reported.
    let mut s = DistanceSensor::new(
        DistanceSensorConfig {
            latency: 0.06,
            ..at_50hz()
        },
        1,
    )
    .unwrap();
    for k in 0..10 {
        s.update(k as f64 * DT, 1.0).unwrap();
    }
    assert!((s.last_sample_time().unwrap() - 6.0 * DT).abs() < 1e-12);
    assert_eq!(s.stats().sampled, 10);
    assert_eq!(s.stats().delivered, 7);
}

#[test]
fn rates_and_hold() {
    // A 25 Hz sensor read by a 50 Hz loop: a sample every other period.
    let ys = distance(
        DistanceSensorConfig {
            rate_hz: 25.0,
            ..at_50hz()
        },
        1,
        100,
        |_| 1.0,
    );
    for (k, y) in ys.iter().enumerate() {
        assert_eq!(y.is_some(), k % 2 == 0, "k = {k}");
    }
    // A 10 Hz accelerometer read at 100 Hz: held for 10 calls.
    let mut acc = Accelerometer::new(
        AccelConfig {
            rate_hz: 10.0,
            ..AccelConfig::default()
        },
        2,
    )
    .unwrap();
    let out: Vec<f64> = (0..100)
        .map(|k| acc.update(k as f64 * 0.01, k as f64).unwrap())
        .collect();
    for chunk in out.chunks(10) {
        assert!(chunk.iter().all(|a| *a == chunk[0]));
    }
    assert!(out.windows(2).filter(|w| w[0] != w[1]).count() == 9);
    // A 100 Hz sensor read at 50 Hz delivers once per call (sampled at the call instants).
    let ys = distance(DistanceSensorConfig::default(), 1, 50, |_| 1.0);
    assert!(ys.iter().all(Option::is_some));
}

#[test]
fn bad_input_and_validation() {
    let mut s = DistanceSensor::new(at_50hz(), 1).unwrap();
    assert!(matches!(s.update(0.0, f64::NAN), Err(SimError::Input(_))));
    assert!(matches!(
        s.update(f64::INFINITY, 1.0),
        Err(SimError::Input(_))
    ));
    assert_eq!(s.stats().sampled, 0);
    let field = |p: DistanceSensorConfig| match DistanceSensor::new(p, 0) {
        Err(SimError::Config(e)) => e.field,
        other => panic!("expected a config error, got {other:?}"),
    };
    let d = DistanceSensorConfig::default();
    assert_eq!(
        field(DistanceSensorConfig {
            dropout_prob: 1.5,
            ..d
        }),
        "sensors.distance.dropout_prob"
    );
    assert_eq!(
        field(DistanceSensorConfig { rate_hz: 0.0, ..d }),
        "sensors.distance.rate_hz"
    );
    assert_eq!(
        field(DistanceSensorConfig { burst_len: 0, ..d }),
        "sensors.distance.burst_len"
    );
    assert_eq!(
        field(DistanceSensorConfig {
            latency: 1.0,
            max_buffer: 50,
            ..d
        }),
        "sensors.distance.max_buffer"
    );
    let e = Accelerometer::new(
        AccelConfig {
            noise_std: -1.0,
            ..AccelConfig::default()
        },
        0,
    )
    .unwrap_err();
    assert!(e.to_string().contains("sensors.accel.noise_std"), "{e}");
}

#[test]
fn params_from_toml() {
    let p: SensorConfig =
        toml::from_str("[distance]\nlatency = 0.02\ndropout_prob = 0.05\n[accel]\nbias = 0.1\n")
            .unwrap();
    assert_eq!(p.distance.latency, 0.02);
    assert_eq!(p.distance.rate_hz, 100.0);
    assert_eq!(p.accel.bias, 0.1);
    assert!(p.validate().is_ok());
}

/// The accelerometer reports the mean acceleration since its previous sample (an IMU's
/// delta-velocity), so a short impulse between two samples (a touchdown's) is measured:
/// 4 m/s² for one 2.5 ms control period of a 10 ms sample interval reads as 1 m/s².
#[test]
fn accelerometer_measures_the_mean_since_its_last_sample() {
    let cfg = AccelConfig {
        rate_hz: 100.0,
        noise_std: 0.0,
        bias: 0.0,
    };
    let mut acc = Accelerometer::new(cfg, 1).unwrap();
    assert_eq!(acc.update(0.0, 0.0).unwrap(), 0.0);
    // The accelerations of the periods ending at 2.5, 5, 7.5 and 10 ms.
    for (t, a) in [(0.0025, 4.0), (0.005, 0.0), (0.0075, 0.0)] {
        acc.update(t, a).unwrap();
    }
    let out = acc.update(0.01, 0.0).unwrap();
    assert!((out - 1.0).abs() < 1e-12, "{out}");
}
