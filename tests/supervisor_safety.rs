//! Issue 12 (supervisor safety) and issue 16 (abort and retry in closed loop), on the
//! simulator's plant and sensors (default: 0.5 kg vehicle with ground effect, the paper's
//! 0.1 m, 0.3 Hz deck, 100 Hz range with 5 mm noise, 200 Hz accelerometer).
//!
//! Faults are injected into the sensor readings the Lander sees: a range outlier of 0.3 m
//! is ≈ 60σ of the range noise, so its NIS (≈ 10³) alone lifts the mean over the 32-sample
//! window far above the 1.953 threshold: one outlier is an "NIS jump".

mod supervisor_common;

use quadland::core::{LanderConfig, LandingWindowConfig, Mode, Phase, Reason};
use quadland_sim::SensorConfig;
use supervisor_common::{Sim, sine};

const DT: f64 = 0.01;

/// A height in the landing from which a go-around can still stop above the deck guard:
/// descending at v_max = 2 m/s, the stopping distance is v·0.1 s + v²/(2·7.8 m/s²) ≈ 0.46 m
/// (the Lander's `committed` rule), so an abort commanded at 1.2 m acts; at 0.5 m it would
/// not (contact wins there).
const ABORTABLE: f64 = 1.2;

fn sim(cfg: LanderConfig<f64>, seed: u64) -> Sim {
    let mut s = Sim::new(cfg, SensorConfig::default(), sine(0.1, 0.3, 0.0), DT, seed);
    s.lander.request_landing();
    s
}

/// Estimated relative distance of the last step (∞ before the first).
fn est_rel(s: &Sim) -> f64 {
    s.lander
        .diagnostics()
        .map_or(f64::INFINITY, |d| d.estimate.relative_distance())
}

/// Runs until Off or `seconds`; injects one range outlier (+0.3 m) at the first sample
/// taken in Landing with the estimated relative distance below `below`. Returns whether it
/// injected.
fn run_with_outlier(s: &mut Sim, seconds: f64, below: f64, mut once: bool) -> bool {
    let mut injected = false;
    for _ in 0..(seconds / DT) as usize {
        let arm = s.mode() == Mode::Landing && est_rel(s) < below && once;
        s.step_with(|_, _, y| {
            if arm {
                if let Some(v) = y.as_mut() {
                    *v += 0.3;
                    injected = true;
                }
            }
        });
        if injected {
            once = false;
        }
        if s.mode() == Mode::Off {
            break;
        }
    }
    injected
}

fn aborts(s: &Sim) -> Vec<Reason> {
    s.changes
        .iter()
        .filter(|(_, c)| c.to == Mode::Abort)
        .map(|(_, c)| c.reason)
        .collect()
}

/// The plant's first contact was soft: at most 0.15 m/s relative, the class
/// boundary for a soft contact.
fn assert_soft_touchdown(s: &Sim, what: &str) {
    let v = s.plant.touchdown().map(|c| c.rel_velocity.abs());
    assert!(v.is_some_and(|v| v <= 0.15), "{what}: touchdown {v:?}");
}

/// One go-around for `reason`, the climb completed, and the second attempt landed softly.
fn assert_retry_landed_softly(s: &Sim, reason: Reason) {
    assert_eq!(aborts(s), vec![reason]);
    let climbed = s
        .changes
        .iter()
        .any(|(_, c)| c.reason == Reason::ClimbComplete);
    assert!(climbed, "changes {:?}", s.changes);
    assert_eq!(s.mode(), Mode::Off, "changes {:?}", s.changes);
    assert_eq!(s.lander.attempts(), 2);
    assert_soft_touchdown(s, "second attempt");
}

/// 12a: an NIS jump within `deck_guard_height` never commands a go-around; the same jump
/// higher up does (so the injection is strong enough to abort: the test can fail).
#[test]
fn nis_jump_near_the_deck_does_not_abort() {
    let cfg = LanderConfig::<f64>::default();
    let mut s = sim(cfg, 1);
    assert!(run_with_outlier(
        &mut s,
        40.0,
        0.8 * cfg.deck_guard_height,
        true
    ));
    assert!(aborts(&s).is_empty(), "aborts {:?}", aborts(&s));
    assert_eq!(s.mode(), Mode::Off);

    let mut s = sim(cfg, 1);
    assert!(run_with_outlier(&mut s, 40.0, ABORTABLE, true));
    assert_eq!(aborts(&s).first(), Some(&Reason::NisInconsistent));
}

/// 12a: a touchdown's accelerometer spike (here 3 g for 30 ms at the plant's contact, and
/// a range outlier in the same period) never takes the vehicle off the deck it is on.
#[test]
fn contact_spike_does_not_abort() {
    let mut s = sim(LanderConfig::default(), 2);
    let mut spiked = 0;
    for _ in 0..(40.0 / DT) as usize {
        let on_deck = s.plant.touchdown().is_some();
        let spike = on_deck && spiked < 3;
        s.step_with(|_, a, y| {
            if spike {
                *a += 3.0 * 9.81;
                if let Some(v) = y.as_mut() {
                    *v += 0.3;
                }
            }
        });
        if spike {
            spiked += 1;
        }
        if s.mode() == Mode::Off {
            break;
        }
    }
    assert_eq!(spiked, 3, "never touched down; changes {:?}", s.changes);
    assert!(aborts(&s).is_empty(), "aborts {:?}", aborts(&s));
    assert_eq!(s.mode(), Mode::Off);
}

/// 12b: θ̂ on go-around is its initial value: the ARC output of the abort step used
/// exactly `initial_theta_hat`, though θ̂ had moved during the landing.
#[test]
fn go_around_resets_theta() {
    let cfg = LanderConfig::<f64>::default();
    let theta0 = cfg.arc.initial_theta_hat();
    let mut s = sim(cfg, 1);
    let mut moved = false;
    let mut at_abort = None;
    let mut armed = true;
    for _ in 0..(40.0 / DT) as usize {
        let arm = s.mode() == Mode::Landing && est_rel(&s) < ABORTABLE && armed;
        let cmd = s.step_with(|_, _, y| {
            if arm {
                if let Some(v) = y.as_mut() {
                    *v += 0.3;
                }
            }
        });
        if arm {
            armed = false;
        }
        if s.mode() == Mode::Landing {
            moved |= (s.lander.arc().theta_hat() - theta0).abs() > 1e-9;
        }
        if cmd.change.is_some_and(|c| c.to == Mode::Abort) {
            at_abort = s
                .lander
                .diagnostics()
                .and_then(|d| d.control)
                .map(|c| c.theta_hat);
            break;
        }
    }
    assert!(
        moved,
        "θ̂ never moved during the landing: the test would be vacuous"
    );
    assert_eq!(at_abort, Some(theta0));
}

/// 12b: the feasibility rule's hysteresis, and its safety. On a 9 cm, 1 Hz deck (A·ω² =
/// 3.55 m/s², on the rule's line for a_max = 5.5) the estimate crosses the line back and
/// forth; a refusal aborts only when it persists `infeasible_persist` (0.2 s), and never
/// once the vehicle is committed to the deck (there the landing settles onto the deck
/// instead). Over 48 runs (deck phases around the cycle, four noise seeds) the default aborts
/// fewer landings for infeasibility than no hysteresis does, and every run, with or
/// without it, ends safe: landed softly (≤ 0.15 m/s), or still airborne with no contact.
/// Before the committed rule (at `386e3c4`), 2 of these 24 runs met the deck hard: at
/// 0.77 m/s after a go-around 3.5 cm above the rising deck (no hysteresis), and at
/// 0.72 m/s while coasting through a refusal just above it (the default; the coast keeps
/// the last acceleration, −4 m/s² after an Ω1 re-plan). "No run aborts" is not
/// a property of the design (an estimate above the line for 0.2 s is a refusal the rule
/// must honour): the 3 runs this test had before passed by their phases.
#[test]
fn feasibility_flicker_is_filtered_by_the_persistence() {
    let run = |persist: f64, phase: f64, seed: u64| {
        // This deck sits at the generator's feasibility line, above the landing window's
        // envelope (A·ω² = 3.55 m/s² > ½·a_max): the window's acceleration share is opened
        // to a_max so that the generator's rule, not the window, is what is tested.
        let cfg = LanderConfig::<f64> {
            infeasible_persist: persist,
            window: LandingWindowConfig {
                max_accel_fraction: 1.0,
                ..LandingWindowConfig::default()
            },
            ..LanderConfig::default()
        };
        let mut s = Sim::new(
            cfg,
            SensorConfig::default(),
            sine(0.09, 1.0, phase),
            DT,
            seed,
        );
        s.lander.request_landing();
        s.run_until(60.0, |s| s.mode() == Mode::Off);
        let infeasible = aborts(&s)
            .iter()
            .filter(|r| matches!(r, Reason::Infeasible(_)))
            .count();
        if s.mode() == Mode::Off {
            assert_soft_touchdown(&s, "landed");
        } else {
            // Still airborne after 60 s (hovering, climbing out or on a later attempt): no
            // contact at all.
            assert!(
                s.plant.touchdown().is_none() && s.mode() != Mode::Touchdown,
                "phase {phase}, seed {seed}: {:?}, {:?}",
                s.mode(),
                s.plant.touchdown()
            );
        }

        infeasible
    };
    let (mut without, mut with) = (0, 0);
    for k in 0..48u32 {
        let phase = core::f64::consts::TAU * f64::from(k) / 48.0;
        let seed = 1 + u64::from(k % 4);
        without += run(0.0, phase, seed);
        with += run(
            LanderConfig::<f64>::default().infeasible_persist,
            phase,
            seed,
        );
    }
    assert!(
        without > 0,
        "no flicker without hysteresis: the test would be vacuous"
    );
    assert!(
        with < without,
        "{with} aborts with the hysteresis, {without} without"
    );
}

/// 16: go-around, climb, re-estimation, and a second landing that lands.
#[test]
fn nis_abort_then_second_landing_lands() {
    let cfg = LanderConfig::<f64>::default();
    let mut s = sim(cfg, 3);
    assert!(run_with_outlier(&mut s, 90.0, ABORTABLE, true));
    assert_retry_landed_softly(&s, Reason::NisInconsistent);
}

/// 16: `max_attempts` exhausted: the request is dropped and the vehicle hovers at the safe
/// height (a safe, reported state: Hover, no request pending, no contact).
#[test]
fn attempts_exhausted_ends_hovering() {
    let cfg = LanderConfig::<f64> {
        max_attempts: 1,
        ..LanderConfig::default()
    };
    let mut s = sim(cfg, 3);
    assert!(run_with_outlier(&mut s, 60.0, ABORTABLE, true));
    assert_eq!(aborts(&s), vec![Reason::NisInconsistent]);
    assert_eq!(s.mode(), Mode::Hover);
    assert!(!s.lander.landing_requested());
    assert_eq!(s.lander.attempts(), 1);
    assert!(s.plant.touchdown().is_none());
    // Holding the safe height (measured): within 0.1 m, the hold's heave wobble and noise.
    let y = s.clearance();
    assert!((y - cfg.safe_height).abs() < 0.2, "clearance {y}");
    // After the climb (which starts from the landing, below the floor by construction),
    // the clearance never went below the floor again.
    let climbed = s
        .changes
        .iter()
        .find(|(_, c)| c.reason == Reason::ClimbComplete)
        .map(|(t, _)| *t)
        .expect("climb completed");
    let min_after = s
        .log
        .iter()
        .filter(|(t, _, _)| *t >= climbed)
        .map(|(_, _, c)| *c)
        .fold(f64::INFINITY, f64::min);
    assert!(
        min_after >= cfg.clearance_floor,
        "min clearance after the climb {min_after}"
    );
}

/// 16: each abort reason from the landing — measurement timeout (range lost for longer
/// than `measurement_timeout`, from 2 m, where the go-around can still stop above the
/// deck) — climbs, and the retry lands.
#[test]
fn timeout_abort_then_lands() {
    let cfg = LanderConfig::<f64>::default();
    let mut s = sim(cfg, 4);
    let mut lost_from = None;
    for _ in 0..(90.0 / DT) as usize {
        let t = s.t();
        if lost_from.is_none() && s.mode() == Mode::Landing && est_rel(&s) < 2.0 {
            lost_from = Some(t);
        }
        let lost = lost_from.is_some_and(|t0| t - t0 < 1.0);
        s.step_with(|_, _, y| {
            if lost {
                *y = None;
            }
        });
        if s.mode() == Mode::Off {
            break;
        }
    }
    assert_eq!(aborts(&s), vec![Reason::MeasurementTimeout]);
    assert_eq!(s.mode(), Mode::Off, "changes {:?}", s.changes);
    assert_eq!(s.lander.attempts(), 2);
}

/// 16: no abort reason acts in Touchdown: range lost and outliers after contact still end
/// Off, with no go-around.
#[test]
fn faults_during_touchdown_do_not_abort() {
    let mut s = sim(LanderConfig::default(), 6);
    let mut faulted = 0;
    for k in 0..(40.0 / DT) as usize {
        let td = s.mode() == Mode::Touchdown;
        s.step_with(|_, a, y| {
            if td {
                *a += 20.0;
                *y = if k % 2 == 0 { Some(0.5) } else { None };
            }
        });
        if td {
            faulted += 1;
        }
        if s.mode() == Mode::Off {
            break;
        }
    }
    assert!(faulted > 10, "touchdown lasted {faulted} steps");
    assert!(aborts(&s).is_empty(), "aborts {:?}", aborts(&s));
    assert_eq!(s.mode(), Mode::Off);
}

/// 16 / 12a: range lost within the deck guard during the final approach: no timeout
/// go-around; the landing completes.
#[test]
fn range_lost_in_the_final_approach_does_not_abort() {
    let cfg = LanderConfig::<f64>::default();
    let mut s = sim(cfg, 4);
    let mut lost_from = None;
    for _ in 0..(40.0 / DT) as usize {
        let t = s.t();
        if lost_from.is_none() && s.mode() == Mode::Landing && est_rel(&s) < cfg.deck_guard_height {
            lost_from = Some(t);
        }
        let lost = lost_from.is_some();
        s.step_with(|_, _, y| {
            if lost {
                *y = None;
            }
        });
        if s.mode() == Mode::Off {
            break;
        }
    }
    assert!(lost_from.is_some());
    assert!(aborts(&s).is_empty(), "aborts {:?}", aborts(&s));
    assert_eq!(s.mode(), Mode::Off, "changes {:?}", s.changes);
}

/// 16: contact during an abort. With the deck guard off (`deck_guard_height = 0`), an NIS
/// jump at the moment the plant touches the deck commands a go-around from the deck: the
/// abort starts in contact. The go-around must carry on: no touchdown declared after the
/// abort, the vehicle lifts off, the climb completes, and after it the clearance never
/// falls below the floor again.
#[test]
fn contact_during_an_abort_climbs_away() {
    let cfg = LanderConfig::<f64> {
        deck_guard_height: 0.0,
        max_attempts: 1,
        ..LanderConfig::default()
    };
    for seed in 1..=3 {
        let mut s = sim(cfg, seed);
        let mut injected = false;
        for _ in 0..(60.0 / DT) as usize {
            let arm = !injected && s.plant.touchdown().is_some();
            s.step_with(|_, _, y| {
                if arm {
                    if let Some(v) = y.as_mut() {
                        *v += 0.3;
                    }
                }
            });
            injected |= arm;
        }
        assert!(injected, "seed {seed}: never touched down");
        let (t_abort, _) = *s
            .changes
            .iter()
            .find(|(_, c)| c.to == Mode::Abort)
            .unwrap_or_else(|| panic!("seed {seed}: no abort; {:?}", s.changes));
        // In contact when the abort was commanded.
        let clr_at_abort = s
            .log
            .iter()
            .find(|(t, _, _)| *t >= t_abort)
            .map(|(_, _, c)| *c)
            .unwrap();
        assert!(
            clr_at_abort < 1e-3,
            "seed {seed}: clearance {clr_at_abort} at the abort"
        );
        let after: Vec<Mode> = s
            .changes
            .iter()
            .filter(|(t, _)| *t >= t_abort)
            .map(|(_, c)| c.to)
            .collect();
        assert!(!after.contains(&Mode::Touchdown), "seed {seed}: {after:?}");
        let climbed = s
            .changes
            .iter()
            .find(|(_, c)| c.reason == Reason::ClimbComplete)
            .map(|(t, _)| *t)
            .expect("climb completed");
        let min_after = s
            .log
            .iter()
            .filter(|(t, _, _)| *t >= climbed)
            .map(|(_, _, c)| *c)
            .fold(f64::INFINITY, f64::min);
        assert!(min_after >= cfg.clearance_floor, "seed {seed}: {min_after}");
        assert_eq!(s.mode(), Mode::Hover);
    }
}

/// Runs until Off or `seconds`, corrupting the UKF's covariance (feature `fault-injection`:
/// its next predict fails as a real loss of positive definiteness does) once, at the first
/// step where `when` holds. Returns whether it injected.
fn run_with_fault(s: &mut Sim, seconds: f64, mut when: impl FnMut(&Sim) -> bool) -> bool {
    let mut injected = false;
    for _ in 0..(seconds / DT) as usize {
        if !injected && when(s) {
            injected = s.lander.inject_estimator_fault();
        }
        s.step();
        if s.mode() == Mode::Off {
            break;
        }
    }
    injected
}

/// 16: an estimator numerical fault in the landing, where a go-around can still stop above
/// the deck guard: the go-around names `EstimatorFault`, the estimator starts again from
/// a new hover window, and the retry lands softly.
#[test]
fn estimator_fault_abort_then_lands() {
    let mut s = sim(LanderConfig::default(), 3);
    let injected = run_with_fault(&mut s, 120.0, |s| {
        s.mode() == Mode::Landing && est_rel(s) < ABORTABLE
    });
    assert!(injected);
    assert_retry_landed_softly(&s, Reason::EstimatorFault);
}

/// 16 / 12a: the same fault inside the deck guard (committed), in the final deceleration
/// and in the flare: no go-around from a deck the vehicle is about to meet; the filter
/// recovers with its mean kept (P back to the start covariance), so the deck prediction
/// stays continuous and the contact is soft.
#[test]
fn estimator_fault_when_committed_does_not_abort() {
    let cfg = LanderConfig::<f64>::default();
    let in_flare = |s: &Sim| {
        s.lander
            .diagnostics()
            .is_some_and(|d| d.reference.phase == Phase::Flare)
    };
    let near = |s: &Sim| s.mode() == Mode::Landing && est_rel(s) < cfg.deck_guard_height;
    for (what, when) in [
        ("within the deck guard", &near as &dyn Fn(&Sim) -> bool),
        ("in the flare", &in_flare),
    ] {
        let mut s = sim(cfg, 3);
        let injected = run_with_fault(&mut s, 60.0, |s| s.mode() == Mode::Landing && when(s));
        assert!(injected, "{what}");
        assert!(aborts(&s).is_empty(), "{what}: aborts {:?}", aborts(&s));
        assert_eq!(s.mode(), Mode::Off, "{what}: changes {:?}", s.changes);
        assert_soft_touchdown(&s, what);
    }
}

/// 16: the fault in hover: no mode change, the estimator starts again from a new hover
/// window (the hold flies on the hover observer throughout), the clearance stays above
/// the floor, and the landing that follows lands softly.
#[test]
fn estimator_fault_in_hover_re_estimates_and_lands() {
    let cfg = LanderConfig::<f64>::default();
    let mut s = Sim::new(cfg, SensorConfig::default(), sine(0.1, 0.3, 0.0), DT, 3);
    // Hover with the UKF running, then a fault, then the request.
    let mut injected_at = None;
    for _ in 0..(120.0 / DT) as usize {
        if injected_at.is_none() && s.lander.estimator_ready() {
            assert!(s.lander.inject_estimator_fault());
            injected_at = Some(s.t());
        }
        s.step();
        if injected_at.is_some() && !s.lander.landing_requested() && s.lander.attempts() == 0 {
            assert!(
                !s.lander.estimator_ready(),
                "the fault restarts the estimator"
            );
            s.lander.request_landing();
        }
        if s.mode() == Mode::Off {
            break;
        }
    }
    assert!(injected_at.is_some());
    assert!(aborts(&s).is_empty(), "aborts {:?}", aborts(&s));
    assert!(
        s.min_clearance_outside_landing >= cfg.clearance_floor,
        "min clearance outside a landing {}",
        s.min_clearance_outside_landing
    );
    assert_eq!(s.mode(), Mode::Off, "changes {:?}", s.changes);
    assert_soft_touchdown(&s, "after the re-estimation");
}

/// 16: the fault during touchdown (on the deck, thrust ramping down) changes nothing: Off,
/// no go-around.
#[test]
fn estimator_fault_in_touchdown_does_not_abort() {
    let mut s = sim(LanderConfig::default(), 3);
    let injected = run_with_fault(&mut s, 60.0, |s| s.mode() == Mode::Touchdown);
    assert!(injected);
    assert!(aborts(&s).is_empty(), "aborts {:?}", aborts(&s));
    assert_eq!(s.mode(), Mode::Off, "changes {:?}", s.changes);
}
