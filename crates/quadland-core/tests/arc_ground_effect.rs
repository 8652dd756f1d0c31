//! Fig. 4 of the paper (§VI-C): landing on fixed ground through the ground effect, with and
//! without adaptation of θ̂.

mod arc_common;

use arc_common::{BangCoastBang, Plant, rms};
use quadland_core::{ArcConfig, ArcController};

/// Rotor constant R of eq. (2) for the test plant, m. Chosen (large for a 0.5 kg vehicle)
/// so that k_G rises over the last ~0.3 m like in Fig. 4: k_G(0.3 m) = 1.13,
/// k_G(0.2 m) = 1.33, and the k_Gmax = 2 clamp below 0.14 m.
const R: f64 = 0.4;

struct Landing {
    /// RMS of w1 = z − z_r over the samples with z_r ≤ 0.3 m, until the reference is down.
    rms_last: f64,
    /// max |w1| over the same samples.
    max_last: f64,
    theta_hat_min: f64,
    theta_hat_max: f64,
    final_theta_hat: f64,
}

fn land(adapt: bool, rate_hz: f64) -> Landing {
    land_with(
        ArcConfig::<f64> {
            adapt,
            ..ArcConfig::default()
        },
        rate_hz,
    )
}

fn land_with(params: ArcConfig<f64>, rate_hz: f64) -> Landing {
    let mut ctl = ArcController::new(params).unwrap();
    let (lo, hi) = ctl.theta_bounds();
    let mut plant = Plant::over_ground(&params, R, 2.0);
    // 2 m to the ground: 1.5 m/s² down, coast at 0.8 m/s, 1 m/s² deceleration.
    let profile = BangCoastBang::new(2.0, 0.0, 1.5, 0.8, 1.0);
    let dt = 1.0 / rate_hz;
    let substeps = (1000.0 / rate_hz).ceil().max(1.0) as usize; // plant at >= 1 kHz
    let mut errs = Vec::new();
    let mut abs_errs: Vec<f64> = Vec::new();
    let (mut tmin, mut tmax) = (f64::INFINITY, f64::NEG_INFINITY);
    let n = ((profile.duration() + 0.5) * rate_hz) as usize;
    for k in 0..n {
        let t = k as f64 * dt;
        let r = profile.at(t);
        let out = ctl.step(dt, &r, plant.z(), plant.v()).unwrap();
        let th = ctl.theta_hat();
        assert!(th >= lo && th <= hi, "theta_hat {th} left [{lo}, {hi}]");
        tmin = tmin.min(th);
        tmax = tmax.max(th);
        if r.z <= 0.3 && t <= profile.duration() {
            errs.push(out.w1);
            abs_errs.push(out.w1.abs());
        }
        plant.advance(out.u, dt, substeps);
    }
    Landing {
        rms_last: rms(&errs),
        max_last: abs_errs.iter().cloned().fold(0.0, f64::max),
        theta_hat_min: tmin,
        theta_hat_max: tmax,
        final_theta_hat: ctl.theta_hat(),
    }
}

/// The paper's loop rate (50 Hz, §VI Fig. 2). Measured with the default gains: RMS of w1
/// over the last 0.3 m 6.7 cm without adaptation, 0.81 cm with it — ratio 8.3 (max |w1|
/// 10.7 cm vs 1.4 cm). We assert "adaptation reduces the RMS error by a factor ≥ 4": a
/// margin of 2 on a deterministic simulation, which still fails if the adaptation loses
/// most of its effect (the no-adaptation error is the structural offset
/// ≈ g·(θ_max − θ)/(K·k1) that only θ̂ → θ removes).
#[test]
fn adaptation_reduces_landing_error_at_50_hz() {
    let with = land(true, 50.0);
    let without = land(false, 50.0);
    let ratio = without.rms_last / with.rms_last;
    eprintln!(
        "50 Hz: rms with {:.4} m, without {:.4} m, ratio {:.2}; max with {:.4}, without {:.4}; \
         theta_hat in [{:.4}, {:.4}], final {:.4}",
        with.rms_last,
        without.rms_last,
        ratio,
        with.max_last,
        without.max_last,
        with.theta_hat_min,
        with.theta_hat_max,
        with.final_theta_hat
    );
    assert!(ratio >= 4.0, "adaptation ratio {ratio}");
    // Without adaptation θ̂ never moves.
    assert_eq!(without.theta_hat_min, without.theta_hat_max);
}

/// The same at 1 kHz (the fast end of the intended loop rates). Measured ratio 8.6
/// (0.77 cm vs 6.6 cm RMS); asserted ≥ 4 as at 50 Hz.
#[test]
fn adaptation_reduces_landing_error_at_1_khz() {
    let with = land(true, 1000.0);
    let without = land(false, 1000.0);
    let ratio = without.rms_last / with.rms_last;
    eprintln!(
        "1 kHz: rms with {:.4} m, without {:.4} m, ratio {:.2}; max with {:.4}, without {:.4}",
        with.rms_last, without.rms_last, ratio, with.max_last, without.max_last
    );
    assert!(ratio >= 4.0, "adaptation ratio {ratio}");
}

/// Robustness of the claim to the gains: γ ×{½, 2}, k2 ×{½, 2}, ε ×{½, 2} around the
/// defaults, at 50 Hz. Measured: ratios 2.96 (γ/2, 2·k2, ε/2) to 18.3; we assert ≥ 2
/// everywhere (margin 1.5 on the worst corner).
#[test]
fn adaptation_helps_across_gain_grid() {
    let base = ArcConfig::<f64>::default();
    let mut worst = f64::INFINITY;
    for gs in [0.5, 1.0, 2.0] {
        for ks in [0.5, 1.0, 2.0] {
            for es in [0.5, 1.0, 2.0] {
                let p = ArcConfig {
                    gamma: base.gamma * gs,
                    k2: base.k2 * ks,
                    epsilon: base.epsilon * es,
                    ..base
                };
                let with = land_with(p, 50.0);
                let without = land_with(ArcConfig { adapt: false, ..p }, 50.0);
                let ratio = without.rms_last / with.rms_last;
                eprintln!("gamma x{gs} k2 x{ks} eps x{es}: ratio {ratio:.2}");
                worst = worst.min(ratio);
            }
        }
    }
    eprintln!("worst ratio over the grid {worst:.2}");
    assert!(worst >= 2.0, "worst ratio {worst}");
}
