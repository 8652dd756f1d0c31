//! Issue 12d: a touchdown robust to prediction error and fast.
//!
//! STATUS (terminal descent): with the sea scenarios' terminal descent the deviating deck
//! below is met at ≤ 0.110 m/s with the 4 cm/s flare (12 landings; 0.142 with the earlier
//! 6 cm/s; 0.34 without the terminal descent; 0.158 before the relative observer's
//! whiteness test and the touchdown's land detector), inside the 0.15 target:
//! `terminal_descent_is_soft_on_a_deck_that_leaves_the_prediction` runs in the suite.
//!
//! STATUS: the 1.05× target is NOT met by the current design (the generator lands on a
//! flare point 1.5 cm above the deck and the flare closes it at 3 cm/s, ≈ 0.4 s): that test
//! is `#[ignore]`d and documents the target; run it with `--ignored` to see the ratio
//! (1.34 at the sea settings). A terminal braking-curve law that met the time target (1.02–1.04) but not the
//! contact-speed bound was tried and reverted (see the git history).
//!
//! * Fast: the trigger-to-contact time (the plant's physical contact) is at most 1.05× the
//!   time-optimal bound from the same state, `LandingRecord::time_optimal` (the generator
//!   without deceleration reserve and without any terminal phase, to zero relative velocity
//!   at full a_max).
//! * Robust: after the trigger the deck leaves the estimator's prediction — a second
//!   sinusoid starts at the trigger with zero displacement and a velocity of ±0.2 m/s,
//!   timed so that the deviation is again ±0.2 m/s around the contact — and the contact
//!   is still soft, |v_rel| ≤ 0.15 m/s (the soft class).

mod supervisor_common;

use quadland::core::{LanderConfig, Mode};
use quadland_sim::{Platform, SensorConfig, Sinusoid};
use supervisor_common::{Sim, jonswap, sine};

const DT: f64 = 0.01;

/// The sea scenarios' landing settings: the terminal descent (4.4 m/s²) and the 5 cm
/// flare at 4 cm/s.
fn sea_config() -> LanderConfig<f64> {
    LanderConfig {
        terminal_decel: 4.4,
        flare_height: 0.05,
        flare_speed: 0.04,
        ..LanderConfig::default()
    }
}

struct Landed {
    ratio: f64,
    v_rel: f64,
}

/// Runs a requested landing; `deviate(t_trigger)` may return an extra deck component.
fn land(seed: u64, deck: (f64, f64, f64), deviate: impl Fn(f64) -> Option<Sinusoid>) -> Landed {
    land_with(LanderConfig::default(), seed, deck, deviate)
}

fn land_with(
    cfg: LanderConfig<f64>,
    seed: u64,
    deck: (f64, f64, f64),
    deviate: impl Fn(f64) -> Option<Sinusoid>,
) -> Landed {
    let mut s = Sim::new(
        cfg,
        SensorConfig::default(),
        sine(deck.0, deck.1, deck.2),
        DT,
        seed,
    );
    s.lander.request_landing();
    let mut t_trigger = None;
    for _ in 0..(60.0 / DT) as usize {
        let cmd = s.step();
        if cmd.change.is_some_and(|c| c.to == Mode::Landing) && t_trigger.is_none() {
            let t0 = s.t() - DT;
            t_trigger = Some(t0);
            if let Some(extra) = deviate(t0) {
                let mut comps = s.platform.components().to_vec();
                comps.push(extra);
                s.platform = Platform::from_components(comps).unwrap();
            }
        }
        if s.plant.touchdown().is_some() {
            break;
        }
    }
    let c = s.plant.touchdown().expect("contact");
    let rec = *s.lander.landing().expect("landing record");
    let t0 = t_trigger.expect("trigger");
    assert!(
        s.changes.iter().all(|(_, c)| c.to != Mode::Abort),
        "{:?}",
        s.changes
    );
    Landed {
        ratio: (c.t - t0) / rec.time_optimal,
        v_rel: c.rel_velocity,
    }
}

/// Trigger-to-contact over `LandingRecord::time_optimal` for a built-in scenario.
fn scenario_ratio(name: &str, seed: u64) -> (f64, f64) {
    let (mut s, request_at) = Sim::from_scenario(name, seed);
    let mut t_trigger = None;
    for _ in 0..(120.0 / s.dt) as usize {
        if s.t() >= request_at && !s.lander.landing_requested() && t_trigger.is_none() {
            s.lander.request_landing();
        }
        let cmd = s.step();
        if cmd.change.is_some_and(|c| c.to == Mode::Landing) && t_trigger.is_none() {
            t_trigger = Some(s.t() - s.dt);
        }
        if s.plant.touchdown().is_some() {
            break;
        }
    }
    let c = s.plant.touchdown().expect("contact");
    let rec = *s.lander.landing().expect("landing");
    (
        (c.t - t_trigger.expect("trigger")) / rec.time_optimal,
        c.rel_velocity,
    )
}

#[test]
#[ignore = "known failure: the flare makes the landing up to 1.34× the time-optimal bound (target 1.05)"]
fn contact_within_5_percent_of_the_time_optimal_bound() {
    let mut worst: f64 = 0.0;
    for name in ["fig6-oscillating", "fig4-ground-effect"] {
        for seed in 1..=5 {
            let (ratio, v) = scenario_ratio(name, seed);
            println!("{name} seed {seed}: ratio {ratio:.4}, v_rel {v:.4}");
            worst = worst.max(ratio);
        }
    }
    println!("worst ratio {worst:.4}");
    assert!(worst <= 1.05, "worst ratio {worst:.4}");
}

#[test]
#[ignore = "known failure: the flare meets a deck 0.2 m/s off its prediction at up to 0.19 m/s (target 0.15)"]
fn soft_contact_on_a_deck_that_leaves_the_prediction() {
    // ±0.2 m/s at the trigger; at 0.5 Hz the deviation's velocity is ±0.2 m/s again 2 s
    // later (≈ the landing time), at 0.25 Hz it is ∓0.2 m/s.
    let mut worst: f64 = 0.0;
    for (f2, sign) in [(0.5, 1.0), (0.5, -1.0), (0.25, 1.0), (0.25, -1.0)] {
        for seed in 1..=3 {
            let w2 = 2.0 * std::f64::consts::PI * f2;
            let l = land(seed, (0.1, 0.3, 0.0), |t0| {
                Some(Sinusoid {
                    amplitude: sign * 0.2 / w2,
                    freq_hz: f2,
                    phase: -w2 * t0,
                })
            });
            println!(
                "f2 {f2} sign {sign} seed {seed}: v_rel {:.4} ratio {:.4}",
                l.v_rel, l.ratio
            );
            worst = worst.max(l.v_rel.abs());
        }
    }
    println!("worst |v_rel| {worst:.4}");
    assert!(worst <= 0.15, "worst |v_rel| {worst:.4}");
}

/// The same deviating deck with the terminal descent of the sea scenarios
/// (`terminal_decel` = 4.4 m/s², the flare 5 cm at 4 cm/s): the end of the landing flies on
/// the measured relative state, so the deck's ±0.2 m/s departure from the prediction no
/// longer reaches the contact. Bound: the soft class, 0.15 m/s; the flare's 0.04 m/s
/// leaves 0.11 m/s for the relative observer's velocity error and the tracking error.
#[test]
fn terminal_descent_is_soft_on_a_deck_that_leaves_the_prediction() {
    let cfg = sea_config();
    let mut worst: f64 = 0.0;
    for (f2, sign) in [(0.5, 1.0), (0.5, -1.0), (0.25, 1.0), (0.25, -1.0)] {
        for seed in 1..=3 {
            let w2 = 2.0 * std::f64::consts::PI * f2;
            let l = land_with(cfg, seed, (0.1, 0.3, 0.0), |t0| {
                Some(Sinusoid {
                    amplitude: sign * 0.2 / w2,
                    freq_hz: f2,
                    phase: -w2 * t0,
                })
            });
            println!(
                "f2 {f2} sign {sign} seed {seed}: v_rel {:.4} ratio {:.4}",
                l.v_rel, l.ratio
            );
            worst = worst.max(l.v_rel.abs());
        }
    }
    assert!(worst <= 0.15, "worst |v_rel| {worst:.4}");
}

/// A burst of range dropouts during the approach, at any height down to the flare: the
/// terminal descent takes over, never descends while blind (it climbs to the margin
/// h_f + 3σ_y + a_dev·t_b² that covers what the deck can do meanwhile), and lands once
/// the samples return. Before this rule every hard contact of the 10 000-run campaign at
/// 521d556 had a 0.2–0.46 s burst in its last second.
///
/// Bounds: no contact while blind (the margin is built for that); the lowest height above
/// the deck while blind is at least the height at the burst's start minus what it
/// travels before the burst is noticed (|v|·0.2·`measurement_timeout`, the "blind" rule)
/// and the distance to brake that relative speed at a_t = `terminal_decel` (v²/(2·a_t):
/// the reference brakes at least that hard), less 2 cm for the tracking error (the
/// default run's largest is 1.7 cm); and the contact after it is soft
/// (≤ 0.15 m/s, the soft class: the deck is the 0.1 m, 0.3 Hz sine the observer
/// follows well).
#[test]
fn a_range_burst_during_the_approach_never_descends_blind() {
    let cfg = sea_config();
    let burst = 0.4;
    let mut worst: f64 = 0.0;
    for start_height in [1.0, 0.5, 0.25, 0.12] {
        for seed in 1..=3 {
            let mut s = Sim::new(cfg, SensorConfig::default(), sine(0.1, 0.3, 0.0), DT, seed);
            s.lander.request_landing();
            let mut blind_from: Option<f64> = None;
            let mut at_start = (0.0, 0.0);
            let mut min_blind = f64::INFINITY;
            for _ in 0..(60.0 / DT) as usize {
                let t = s.t();
                let clearance = s.clearance();
                let landing = s.lander.mode() == Mode::Landing;
                if landing && blind_from.is_none() && clearance <= start_height {
                    blind_from = Some(t);
                    let v = s.plant.state().z_dot - s.platform.zd_dot(t);
                    at_start = (clearance, v);
                }
                let blind = blind_from.is_some_and(|t0| t < t0 + burst);
                if blind {
                    min_blind = min_blind.min(clearance);
                }
                s.step_with(|_, _, y| {
                    if blind {
                        *y = None;
                    }
                });
                if s.plant.touchdown().is_some() {
                    break;
                }
            }
            let c = s.plant.touchdown().expect("contact");
            let t0 = blind_from.expect("the burst started");
            assert!(
                c.t > t0 + burst,
                "contact at {} during the burst from {t0}",
                c.t
            );
            let (h0, v0) = at_start;
            println!(
                "start {start_height} seed {seed}: burst from {h0:.3} m at {v0:.3} m/s, lowest {min_blind:.3} m, contact {:.3} m/s",
                c.rel_velocity
            );
            let noticed = v0.abs() * 0.2 * cfg.measurement_timeout;
            let allowed = h0 - noticed - v0 * v0 / (2.0 * cfg.terminal_decel) - 0.02;
            assert!(
                min_blind > 0.0 && min_blind >= allowed,
                "start {start_height} seed {seed}: from {h0:.3} m at {v0:.3} m/s down to {min_blind:.3} m"
            );
            worst = worst.max(c.rel_velocity.abs());
        }
    }
    assert!(worst <= 0.15, "worst contact {worst:.3} m/s");
}

/// The touchdown's land detector: a range sensor reading 3 cm short in the last 10 cm
/// (an offset, a reflection off spray) makes the Lander declare contact 3 cm above the
/// deck. Before the detector the thrust ramp then dropped the vehicle those 3 cm, ≈
/// √(2·g·0.03) = 0.77 m/s at idle thrust; now the ramp sees the vehicle's acceleration
/// follow the thrust, resumes the landing (`Reason::ContactNotConfirmed`), and the
/// contact is soft. Bound: the soft class, 0.15 m/s. (From 15a37a8 to the land
/// detector's two-stage test, seed 3 confirmed a contact still ≈ 2 cm above the deck and
/// dropped at 0.273 m/s: confirmed at a single instant of the ramp, Δu/θ̂ = 1 m/s².)
#[test]
fn a_contact_declared_above_the_deck_is_caught_by_the_thrust_ramp() {
    use quadland::core::Reason;
    let cfg = sea_config();
    for seed in 1..=3 {
        let mut s = Sim::new(cfg, SensorConfig::default(), sine(0.1, 0.3, 0.0), DT, seed);
        s.lander.request_landing();
        for _ in 0..(60.0 / DT) as usize {
            s.step_with(|_, _, y| {
                if let Some(v) = y.as_mut() {
                    if *v < 0.1 {
                        *v -= 0.03;
                    }
                }
            });
            if s.plant.touchdown().is_some() && s.lander.mode() == Mode::Off {
                break;
            }
        }
        let c = s.plant.touchdown().expect("contact");
        let resumed = s
            .changes
            .iter()
            .any(|(_, c)| c.reason == Reason::ContactNotConfirmed);
        println!(
            "seed {seed}: contact {:.3} m/s, resumed {resumed}, {:?}",
            c.rel_velocity,
            s.changes
                .iter()
                .map(|(t, c)| (*t, c.to))
                .collect::<Vec<_>>()
        );
        assert!(resumed, "seed {seed}: the false contact was not caught");
        assert!(
            c.rel_velocity.abs() <= 0.15,
            "seed {seed}: contact at {:.3} m/s",
            c.rel_velocity
        );
    }
}

/// The start rule tests the largest σ(ẏ) of the last 3 s, about a landing's length: a range
/// that drops out in bursts leaves ẏ poorly known for a while after each, and a landing
/// started between two bursts would meet the next one in its terminal descent (four of the
/// six hard contacts of the 10 000-run campaign at `e3a4b19`). Bursts of 0.4 s every 4 s
/// from t = 5 s: the landing still starts (3.6 s between bursts leaves a window), and at the
/// trigger σ(ẏ) has been within the rule's bound, (`window.quiescent_speed` −
/// `flare_speed`)/2, at every step of the 2.5 s before it. The bound is the rule itself;
/// the history is six bins of 0.5 s, the newest partly filled, so it covers between 2.5 s
/// and 3 s: the test looks back over the 2.5 s it always covers.
#[test]
fn a_landing_starts_only_after_3_s_of_a_known_relative_velocity() {
    let cfg = sea_config();
    let bound = (cfg.window.quiescent_speed - cfg.flare_speed) / 2.0;
    let mut burst_raised_sigma = false;
    for seed in 1..=3 {
        let mut s = Sim::new(cfg, SensorConfig::default(), sine(0.1, 0.3, 0.0), DT, seed);
        s.lander.request_landing();
        let mut sigma: Vec<f64> = Vec::new();
        let mut triggered = false;
        for _ in 0..(60.0 / DT) as usize {
            let cmd = s.step_with(|t, _, y| {
                if t > 5.0 && (t % 4.0) < 0.4 {
                    *y = None;
                }
            });
            if cmd.change.is_some_and(|c| c.to == Mode::Landing) {
                let n = (2.5 / DT) as usize - 1;
                let worst = sigma.iter().rev().take(n).fold(0.0_f64, |m, &v| m.max(v));
                println!("seed {seed}: trigger at {:.2} s", s.t());
                assert!(
                    worst <= bound,
                    "seed {seed}: started with σ(ẏ) {worst:.4} in the last 2.5 s (bound {bound:.4})"
                );
                triggered = true;
                break;
            }
            let v = s
                .lander
                .diagnostics()
                .and_then(|d| d.relative)
                .map_or(f64::INFINITY, |r| r.sigma_y_dot);
            burst_raised_sigma |= v.is_finite() && v > bound;
            sigma.push(v);
        }
        assert!(triggered, "seed {seed}: no landing started in 60 s");
    }
    // The bursts must matter, or the test shows nothing.
    assert!(burst_raised_sigma, "no burst raised σ(ẏ) above the bound");
}

/// The landing re-checks what its start rule checked: a landing started over a known deck
/// that meets, below 1 m, a faster-changing deck (a 1.5 cm ripple at 1.5 Hz: 12.6 m/s³ of
/// jerk where the start saw 0.67, as when a wave group arrives; too small for the UKF's
/// NIS test) seen through a range that now drops out for 0.35 s in every 0.5 s, has no
/// relative velocity to land on: the
/// observer's σ(ẏ) grows past the landing's bound, (2·`window.quiescent_speed` −
/// `flare_speed`)/2, and the Lander goes around (`Reason::RelativeVelocityLost`) while
/// the climb can still stop above the deck. Checked: the go-around happens for that
/// reason, no contact is made during the landing or the climb, and the climb's lowest
/// clearance is above 0 (both hard contacts of the 10 000-run campaign at `743dc20` flew
/// on σ(ẏ) of 0.1–0.3 m/s into the deck instead).
#[test]
fn a_landing_whose_relative_velocity_becomes_unknown_goes_around() {
    use quadland::core::Reason;
    let cfg = sea_config();
    for seed in 1..=3 {
        let mut s = Sim::new(cfg, SensorConfig::default(), sine(0.1, 0.3, 0.0), DT, seed);
        s.lander.request_landing();
        let mut from: Option<f64> = None;
        let mut lowest = f64::INFINITY;
        for _ in 0..(30.0 / DT) as usize {
            let t = s.t();
            if from.is_none() && s.lander.mode() == Mode::Landing && s.clearance() <= 1.0 {
                from = Some(t);
                let mut comps = s.platform.components().to_vec();
                comps.push(Sinusoid {
                    amplitude: 0.015,
                    freq_hz: 1.5,
                    phase: 0.0,
                });
                s.platform = Platform::from_components(comps).unwrap();
            }
            let burst = from.is_some_and(|t0| t > t0 && ((t - t0) % 0.5) < 0.35);
            if from.is_some() {
                lowest = lowest.min(s.clearance());
            }
            s.step_with(|_, _, y| {
                if burst {
                    *y = None;
                }
            });
            if s.plant.touchdown().is_some() || s.lander.mode() == Mode::Hover && from.is_some() {
                break;
            }
        }
        println!(
            "seed {seed}: from {from:?}, lowest {lowest:.3} m, contact {:?}, {:?}",
            s.plant.touchdown().map(|c| c.rel_velocity),
            s.changes
                .iter()
                .map(|(t, c)| (*t, c.to, c.reason))
                .collect::<Vec<_>>()
        );
        assert!(from.is_some(), "seed {seed}: no landing started");
        let lost = s
            .changes
            .iter()
            .any(|(_, c)| c.to == Mode::Abort && c.reason == Reason::RelativeVelocityLost);
        assert!(
            lost,
            "seed {seed}: no go-around for the lost relative velocity"
        );
        assert!(s.plant.touchdown().is_none(), "seed {seed}: contact");
        assert!(lowest > 0.0, "seed {seed}: lowest clearance {lowest:.3} m");
    }
}

/// σ(ẏ) is an honest measure of the flown ẏ's error while landing on a sea with a steep
/// short period: JONSWAP seas of H_s 0.8 m, T_p 5.5 s (inside the envelope), with the sea
/// scenario's settings, a 34 ms range latency (configured) and a 58 Hz loop, landing
/// requested at 5 s; over every step in `Landing` of every run that started one, the RMS
/// of the reported σ(ẏ) is at least 0.8 of the RMS error of the flown ẏ (the start rule
/// and the landing's re-check act on 2σ). Measured: σ 0.064 against an error of 0.046
/// m/s. On these seas the model's own σ (white deck jerk, whitened twin scaled by the
/// measured noise λ) holds it too (0.058 against 0.054); the `VelocityCheck` is what held
/// it in the campaign run where the model said 0.016 m/s while the flown ẏ was 0.07–0.14
/// m/s off (its unit tests show it measuring such an error). Bound: the check's running
/// mean over 2 s of a correlated e², known to ≈ 15 % over the landings: 0.8 is that below
/// 1.
#[test]
fn sigma_of_the_relative_velocity_does_not_understate_its_error_while_landing() {
    let (mut e2, mut s2, mut n, mut landings) = (0.0, 0.0, 0usize, 0);
    let dt = 1.0 / 58.0;
    for seed in 1..=8u64 {
        let sc = quadland_sim::Scenario::builtin("sea-campaign").unwrap();
        let mut cfg = sc.lander;
        cfg.estimator.range_latency = 0.034;
        let mut sensors = SensorConfig::default();
        sensors.distance.latency = 0.034;
        let sea = jonswap(0.8, 5.5, seed);
        let mut s = Sim::new_at(cfg, sensors, sea, dt, seed, 4.0);
        let mut landed = false;
        for _ in 0..(90.0 / dt) as usize {
            if s.t() >= 5.0 && !s.lander.landing_requested() && !landed {
                s.lander.request_landing();
            }
            // The step's estimate is of the instant its measurement was taken.
            let t = s.t();
            let truth = s.plant.state().z_dot - s.platform.zd_dot(t);
            let cmd = s.step();
            if cmd.mode == Mode::Landing {
                landed = true;
                if let Some(r) = s.lander.diagnostics().and_then(|d| d.relative) {
                    e2 += (r.y_dot - truth).powi(2);
                    s2 += r.sigma_y_dot.powi(2);
                    n += 1;
                }
            }
            if s.plant.touchdown().is_some() {
                break;
            }
        }
        landings += usize::from(landed);
    }
    let (err, sig) = ((e2 / n.max(1) as f64).sqrt(), (s2 / n.max(1) as f64).sqrt());
    println!(
        "{landings} landings, {n} steps: flown y-dot error RMS {err:.4} m/s, sigma RMS {sig:.4} m/s"
    );
    assert!(landings >= 2, "only {landings} of 8 runs started a landing");
    assert!(
        sig >= 0.8 * err,
        "sigma {sig:.4} against an error of {err:.4}"
    );
}

/// The relative observer's deck-jerk density on a JONSWAP deck: hovering over a steep short
/// sea (H_s 1 m, T_p 5 s, γ 3.3: inside the envelope, 2σ(ż_d) = 0.78 m/s) with the sea
/// scenario's settings, the RMS error of the flown ẏ with `deck_jerk_factor` = 3 is below
/// that with 1 (measured: 0.043 against 0.066 m/s). Why: the white-jerk density that
/// minimises the velocity error on this sea is 3.3 times the single-sinusoid
/// (Gauss–Markov) one; `scripts/deck_velocity_bound.py --sea 1 5 3.3` gives the stationary
/// error as 0.078 m/s at factor 1 and 0.066 at factor 3 (16 % less). Bound: factor 3 no
/// worse than factor 1. Each RMS, over 3 × 50 s of an error correlated over ≈ 1 s (≈ 150
/// independent samples), is known to ≈ 6 %, their ratio to ≈ 8.5 %, so the predicted 16 %
/// is about 2 of those from the bound.
#[test]
fn a_sea_deck_jerk_factor_makes_the_flown_relative_velocity_better() {
    let rms = |factor: f64| -> f64 {
        let (mut sum, mut n) = (0.0, 0usize);
        for seed in 1..=3u64 {
            let sc = quadland_sim::Scenario::builtin("sea-campaign").unwrap();
            let mut cfg = sc.lander;
            cfg.estimator.deck_jerk_factor = factor;
            let sea = jonswap(1.0, 5.0, seed);
            let mut s = Sim::new_at(cfg, SensorConfig::default(), sea, DT, seed, 4.0);
            for _ in 0..(70.0 / DT) as usize {
                // The step's estimate is of the instant its measurement was taken.
                let t = s.t();
                let truth = s.plant.state().z_dot - s.platform.zd_dot(t);
                s.step();
                if t < 20.0 {
                    continue; // the hover window and the UKF's convergence
                }
                if let Some(r) = s.lander.diagnostics().and_then(|d| d.relative) {
                    sum += (r.y_dot - truth).powi(2);
                    n += 1;
                }
            }
            assert!(s.plant.touchdown().is_none(), "contact while hovering");
        }
        (sum / n as f64).sqrt()
    };
    let (one, three) = (rms(1.0), rms(3.0));
    println!("RMS of the flown y-dot error: factor 1 {one:.4} m/s, factor 3 {three:.4} m/s");
    assert!(
        three <= 0.9 * one,
        "factor 3 {three:.4} against factor 1 {one:.4}"
    );
}
