//! Issue 12: the trigger's look-ahead ([`quadland::core::LandingWindow`]) is wired into the
//! Lander. A landing starts only after the deck prediction has been validated `horizon`
//! ahead over a full residual window (so never before the UKF has run for
//! `min_observation` + ... seconds), and a deck outside the window's envelope is declined
//! with the window's reason.

mod supervisor_common;

use quadland::core::{LanderConfig, Mode, Reason, Waiting, WindowRefusal};
use quadland_sim::SensorConfig;
use supervisor_common::{Sim, sine};

const DT: f64 = 0.01;

/// The paper's deck (0.1 m, 0.3 Hz): the landing starts, and not before the UKF has run
/// for the window's minimum observation time; while it waits after the one-step tests,
/// the reason is the window's.
#[test]
fn paper_deck_lands_after_the_window_validates() {
    let cfg = LanderConfig::<f64>::default();
    let min_obs = cfg.window.min_observation;
    let mut s = Sim::new(cfg, SensorConfig::default(), sine(0.1, 0.3, 0.0), DT, 1);
    s.lander.request_landing();
    let mut ready_at = None;
    let mut saw_window_wait = false;
    let mut started_at = None;
    while s.t() < 60.0 && s.mode() != Mode::Off {
        let cmd = s.step();
        if ready_at.is_none() && s.lander.estimator_ready() {
            ready_at = Some(s.t());
        }
        if let Some(d) = s.lander.diagnostics() {
            saw_window_wait |= matches!(d.waiting, Some(Waiting::Window(_)));
        }
        if cmd
            .change
            .is_some_and(|c| c.reason == Reason::LandingStarted)
        {
            started_at = Some(s.t());
        }
    }
    let (ready, started) = (ready_at.unwrap(), started_at.expect("no landing started"));
    // The observation clock starts with the UKF; the window needs at least min_observation.
    assert!(
        started - ready >= min_obs,
        "landing started {:.2} s after the UKF started (< {min_obs} s)",
        started - ready
    );
    assert!(
        saw_window_wait,
        "the window never held the trigger: not wired"
    );
    assert_eq!(s.mode(), Mode::Off);
}

/// A 9 cm, 1 Hz deck: A·ω² = 3.55 m/s² exceeds the window's share ½·a_max = 2.75 m/s²
/// of the default limits at every instant, so the landing is declined, with that reason.
#[test]
fn deck_outside_the_envelope_is_declined_with_the_window_reason() {
    let mut s = Sim::new(
        LanderConfig::<f64>::default(),
        SensorConfig::default(),
        sine(0.09, 1.0, 0.0),
        DT,
        1,
    );
    s.lander.request_landing();
    let mut last = None;
    while s.t() < 60.0 {
        let cmd = s.step();
        assert!(
            cmd.mode != Mode::Landing,
            "a landing started on a deck outside the envelope"
        );
        if let Some(w) = s.lander.diagnostics().and_then(|d| d.waiting) {
            last = Some(w);
        }
    }
    assert_eq!(
        last,
        Some(Waiting::Window(WindowRefusal::DeckAccelerationTooHigh))
    );
}
