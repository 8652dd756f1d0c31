//! The reduced campaign: the safety invariants of the real-seas work, measured on a few
//! hundred randomized runs around the `sea-campaign` scenario (random JONSWAP seas,
//! accelerometer bias, range latency, dropouts and bursts, vehicle spread, 50–500 Hz
//! control), plus the campaign machinery itself (around-not-instead, reproducibility,
//! classification).

use quadland_sim::sweep::{Envelope, Outcome, run_case, sweep_case};
use quadland_sim::{PlatformSpec, Scenario, SimError, Summary, sweep, sweep_range};

/// The campaign scenario made cheaper for a test: 45 s per run (the request at 5 s leaves
/// 40 s, more than the hover window and a landing need) and 32 components per sea.
fn reduced() -> Scenario {
    let mut s = Scenario::builtin("sea-campaign").unwrap();
    s.set("duration", "45").unwrap();
    s.set("platform.n_components", "32").unwrap();
    s
}

/// The reduced campaign's 200 runs (seed 1), run once and shared by the tests that read
/// it (the first to ask runs it; the others wait for it).
fn reduced_rows() -> &'static [quadland_sim::SweepRow] {
    static ROWS: std::sync::OnceLock<Vec<quadland_sim::SweepRow>> = std::sync::OnceLock::new();
    ROWS.get_or_init(|| {
        let base = reduced();
        let rows = sweep(&base, 200, 1, None, false).unwrap();
        print!("{}", quadland_sim::sweep::report(&rows, base.controller));
        rows
    })
}

/// The CLEARANCE invariant, whatever the sea and the sensors do:
/// - no contact at all outside a landing (hovering, estimating, restarting, climbing);
/// - no NaN anywhere (and no run the simulator refused);
/// - every run that did not land ends hovering or climbing (go-around), clear of the deck,
///   with the lander's reason.
#[test]
fn reduced_campaign_clearance_invariant() {
    let rows = reduced_rows();
    let outside: Vec<(usize, u32)> = rows
        .iter()
        .filter(|r| r.summary.contacts_outside_landing > 0)
        .map(|r| (r.index, r.summary.contacts_outside_landing))
        .collect();
    let non_finite = rows
        .iter()
        .filter(|r| r.outcome == Outcome::NonFinite)
        .count();
    let mut unsafe_ends = Vec::new();
    for r in rows {
        // A run the simulation cut off while it was still landing (`unfinished`) is not
        // an end state; it must still be clear of the deck.
        if r.summary.contacts == 0 {
            let s = &r.summary;
            let mode_ok = matches!(s.final_mode.as_str(), "hover" | "abort")
                || r.outcome == Outcome::Unfinished;
            if !(mode_ok && !r.reason.is_empty() && s.final_clearance > 0.0) {
                unsafe_ends.push((r.index, s.final_mode.clone(), r.reason.clone()));
            }
        }
    }
    assert!(
        outside.is_empty(),
        "runs with contact outside a landing (index, contacts): {outside:?}"
    );
    assert_eq!(non_finite, 0, "non-finite runs");
    assert!(
        unsafe_ends.is_empty(),
        "runs that did not land and did not end safe: {unsafe_ends:?}"
    );
}

/// No hard contact (> 0.3 m/s relative) in a landing either. This reduced campaign (200
/// runs, seed 1) is a regression net, not the proof: the sea scenarios' settings (the
/// narrow-band deck β = 0.05, the flare 5 cm at 4 cm/s, the terminal descent, the σ test
/// at 15 cm) were developed on the first runs of seed 1. The proof is the 10 000-run
/// campaign (docs/campaign-10k.md: 0 hard at `15a37a8`, but 6 at `e3a4b19`, whose first
/// 1 000 runs had none).
#[test]
fn reduced_campaign_no_hard_contact() {
    let rows = reduced_rows();
    let hard = rows.iter().filter(|r| r.outcome == Outcome::Hard).count();
    assert_eq!(hard, 0, "hard contacts");
}

#[test]
fn sweep_randomises_around_the_scenario_never_instead() {
    // JONSWAP stays JONSWAP, with its H_s/T_p/γ inside the [sweep] ranges.
    let base = Scenario::builtin("sea-campaign").unwrap();
    for i in 0..20 {
        let (sc, _, inp) = sweep_case(&base, i, 3);
        let PlatformSpec::Jonswap {
            hs,
            tp,
            gamma,
            n_components,
            ..
        } = sc.platform
        else {
            panic!("run {i}: the sea was swapped for {:?}", sc.platform);
        };
        assert_eq!(n_components, 64);
        assert!(
            (0.1..=2.0).contains(&hs) && (4.0..=15.0).contains(&tp) && (1.0..=7.0).contains(&gamma)
        );
        assert_eq!((hs, tp, gamma), (inp.hs, inp.tp, inp.gamma));
        assert!(inp.accel_bias.abs() <= 0.3 && (0.0..=0.05).contains(&inp.latency));
        assert!((50.0..=500.0).contains(&inp.control_rate_hz));
        assert!((sc.control_dt - 1.0 / inp.control_rate_hz).abs() < 1e-15);
        sc.validate().unwrap();
    }
    // ship-heave (the example) keeps its sea kind too.
    let ship = Scenario::builtin("ship-heave").unwrap();
    let (sc, _, _) = sweep_case(&ship, 0, 1);
    assert!(matches!(sc.platform, PlatformSpec::Jonswap { .. }));
    // A two-sea scenario keeps both seas; the wind sea scales with the swell's H_s.
    let two = Scenario::builtin("sea-swell-wind").unwrap();
    let (sc, _, inp) = sweep_case(&two, 5, 1);
    let PlatformSpec::SwellAndWindSea {
        swell, wind_sea, ..
    } = sc.platform
    else {
        panic!("two-sea scenario swapped");
    };
    assert!((10.0..=15.0).contains(&swell.tp) && swell.hs == inp.hs);
    assert!((wind_sea.hs / swell.hs - 0.3 / 0.4).abs() < 1e-12 && wind_sea.tp == 5.0);
    // The paper's sine stays one sine (scaled), a still deck stays still.
    let paper = Scenario::builtin("fig6-oscillating").unwrap();
    let (sc, _, _) = sweep_case(&paper, 2, 1);
    assert!(
        matches!(&sc.platform, PlatformSpec::Sinusoids { components } if components.len() == 1)
    );
    let still = Scenario::builtin("fig4-ground-effect").unwrap();
    let (sc, _, _) = sweep_case(&still, 2, 1);
    assert_eq!(sc.platform, still.platform);
}

#[test]
fn run_inputs_depend_only_on_seed_and_index() {
    let base = reduced();
    // Debug text: the inputs hold NaN for the fields a sea scenario does not use.
    let key = |i: usize, seed: u64| format!("{:?}", sweep_case(&base, i, seed));
    assert_eq!(key(17, 9), key(17, 9));
    assert_ne!(key(18, 9), key(17, 9));
    assert_ne!(key(17, 10), key(17, 9));
    // The same run inside sweeps of different sizes and thread counts.
    let mut short = base.clone();
    short.set("duration", "6").unwrap();
    let r4 = sweep(&short, 4, 9, Some(1), false).unwrap();
    let r6 = sweep(&short, 6, 9, Some(2), false).unwrap();
    for (x, y) in r4.iter().zip(&r6) {
        assert_eq!(x.csv_line(), y.csv_line());
    }
    assert_eq!(r6[3].csv_line(), run_case(&short, 3, 9).unwrap().csv_line());
}

/// What a distributed campaign relies on: any split of 0..n into ranges, run anywhere,
/// concatenates to the rows of the whole sweep.
#[test]
fn ranges_of_a_campaign_concatenate_to_the_whole() {
    let mut short = reduced();
    short.set("duration", "6").unwrap();
    let whole = sweep(&short, 7, 9, Some(2), false).unwrap();
    let none = || {};
    let mut parts = Vec::new();
    for r in [0..3, 3..4, 4..7] {
        parts.extend(sweep_range(&short, r, 9, Some(1), &none, None).unwrap());
    }
    let lines = |rows: &[quadland_sim::SweepRow]| -> Vec<String> {
        rows.iter().map(|r| r.csv_line()).collect()
    };
    assert_eq!(lines(&whole), lines(&parts));
    assert_eq!(
        parts.iter().map(|r| r.index).collect::<Vec<_>>(),
        (0..7).collect::<Vec<_>>()
    );
}

/// A set stop flag ends the campaign with `Interrupted` (no partial rows), and `done` counts
/// finished runs only.
#[test]
fn a_stopped_campaign_is_interrupted() {
    use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
    let short = reduced();
    let stop = AtomicBool::new(true);
    let done = AtomicUsize::new(0);
    let tick = || {
        done.fetch_add(1, Ordering::Relaxed);
    };
    let r = sweep_range(&short, 0..50, 1, Some(2), &tick, Some(&stop));
    assert!(matches!(r, Err(SimError::Interrupted)), "{r:?}");
    assert_eq!(done.load(Ordering::Relaxed), 0);
}

/// A run whose drawn scenario cannot be set up fails the campaign naming its index: a
/// latency drawn above what the sensor's buffer holds passes the campaign's checks.
#[test]
fn a_run_that_cannot_be_set_up_is_named() {
    let mut s = reduced();
    s.set("sweep.latency", "[0.0, 20.0]").unwrap();
    let none = || {};
    match sweep_range(&s, 0..8, 1, Some(1), &none, None) {
        Err(SimError::Run { index, source }) => {
            assert!(index < 8);
            assert!(source.to_string().contains("latency"), "{source}");
        }
        r => panic!("expected a run error, got {:?}", r.map(|v| v.len())),
    }
}

#[test]
fn outcome_and_envelope_classes() {
    let mut s = Summary::empty();
    s.final_mode = "hover".into();
    assert_eq!(Outcome::classify(&s), Outcome::Declined);
    s.final_mode = "abort".into();
    assert_eq!(Outcome::classify(&s), Outcome::Aborted);
    s.final_mode = "landing".into();
    assert_eq!(Outcome::classify(&s), Outcome::Unfinished);
    s.contacts = 1;
    for (v, o) in [
        (0.15, Outcome::Soft),
        (0.1501, Outcome::Firm),
        (0.3, Outcome::Firm),
        (0.3001, Outcome::Hard),
        (f64::NAN, Outcome::Hard),
    ] {
        s.worst_contact_speed = v;
        assert_eq!(Outcome::classify(&s), o, "{v}");
    }
    s.worst_contact_speed = 0.05;
    s.contacts_outside_landing = 1;
    assert_eq!(
        Outcome::classify(&s),
        Outcome::Hard,
        "a gentle contact while hovering is hard"
    );
    s.non_finite = true;
    assert_eq!(Outcome::classify(&s), Outcome::NonFinite);
    // v_max = 2, a_max = 5.5: half is 1 m/s and 2.75 m/s².
    assert_eq!(Envelope::classify(1.0, 2.75, 2.0, 5.5), Envelope::Inside);
    assert_eq!(Envelope::classify(1.01, 0.0, 2.0, 5.5), Envelope::UpToTwice);
    assert_eq!(Envelope::classify(0.0, 5.5, 2.0, 5.5), Envelope::UpToTwice);
    assert_eq!(Envelope::classify(0.0, 5.51, 2.0, 5.5), Envelope::Outside);
}
