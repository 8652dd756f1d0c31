//! Scenarios, `--set` overrides, MCAP logs and the paper's closed-loop claims.

use quadland_sim::{Controller, Scenario, simulate, sweep};

#[test]
fn builtins_round_trip_through_toml() {
    for n in Scenario::builtin_names() {
        let s = Scenario::builtin(n).unwrap();
        let text = s.to_toml_string().unwrap();
        let back = Scenario::from_toml_str(&text).unwrap();
        assert_eq!(s, back, "{n}");
    }
}

#[test]
fn set_overrides_and_errors() {
    let mut s = Scenario::builtin("fig6-oscillating").unwrap();
    s.set("lander.limits.v_max", "1.0").unwrap();
    assert_eq!(s.lander.limits.v_max, 1.0);
    s.set("lander.arc.adapt", "false").unwrap();
    assert!(!s.lander.arc.adapt);
    s.set("controller", "divergence").unwrap();
    assert_eq!(s.controller, Controller::Divergence);
    let before = s.clone();
    let e = s.set("lander.limits.v_max", "-1").unwrap_err().to_string();
    assert!(
        e.contains("lander.limits.v_max") && e.contains("> 0"),
        "{e}"
    );
    let e = s.set("lander.limits.bogus", "1").unwrap_err().to_string();
    assert!(e.contains("lander.limits.bogus"), "{e}");
    let e = s.set("nope.x", "1").unwrap_err().to_string();
    assert!(e.contains("nope"), "{e}");
    let e = s.set("plant.u_max", "12").unwrap_err().to_string();
    assert!(
        e.contains("plant.u_max") && e.contains("lander.arc.u_max"),
        "{e}"
    );
    assert_eq!(s, before, "a failed set leaves the scenario unchanged");
}

#[test]
fn mcap_log_has_all_topics_metadata_and_attachment() {
    let mut s = Scenario::builtin("fig5-estimation").unwrap();
    s.duration = 2.0;
    let p = std::env::temp_dir().join(format!("quadland-cli-test-{}.mcap", std::process::id()));
    let r = simulate(&s, 7, Some(&p)).unwrap();
    assert_eq!(r.trace.len(), 200);
    let bytes = std::fs::read(&p).unwrap();
    let summary = mcap::Summary::read(&bytes).unwrap().unwrap();
    let topics: Vec<String> = summary.channels.values().map(|c| c.topic.clone()).collect();
    for t in [
        "/truth",
        "/sensors",
        "/estimate",
        "/reference",
        "/control",
        "/mode",
    ] {
        assert!(topics.iter().any(|x| x == t), "{t} missing: {topics:?}");
    }
    let info = quadland_sim::log::read_log_info(&p).unwrap();
    assert_eq!(info.metadata.get("seed").map(String::as_str), Some("7"));
    assert_eq!(
        info.metadata.get("scenario").map(String::as_str),
        Some("fig5-estimation")
    );
    let att = info
        .attachments
        .get(quadland_sim::log::SCENARIO_ATTACHMENT)
        .unwrap();
    let back = Scenario::from_toml_str(std::str::from_utf8(att).unwrap()).unwrap();
    assert_eq!(back, s);
    let topics = quadland_sim::log::read_log(&p).unwrap();
    assert_eq!(topics["/truth"].len(), 200);
    std::fs::remove_file(&p).unwrap();
}

#[test]
fn default_scenario_lands_within_3_s_gently() {
    let s = Scenario::builtin("fig6-oscillating").unwrap();
    let r = simulate(&s, s.seed, None).unwrap().summary;
    println!("{r:#?}");
    assert!(r.landed);
    assert!(r.landing_time <= 3.0, "landing time {}", r.landing_time);
    assert!(
        r.touchdown_velocity.abs() <= 0.1,
        "touchdown {}",
        r.touchdown_velocity
    );
    assert!(r.min_clearance > -0.01);
}

#[test]
fn proposed_lands_faster_than_divergence_baseline() {
    let d = Scenario::builtin("fig3-divergence").unwrap();
    let mut p = d.clone();
    p.controller = Controller::Proposed;
    let rd = simulate(&d, 1, None).unwrap().summary;
    let rp = simulate(&p, 1, None).unwrap().summary;
    println!(
        "proposed {:.3} s (v {:.3}), divergence {:.3} s (v {:.3})",
        rp.landing_time, rp.touchdown_velocity, rd.landing_time, rd.touchdown_velocity
    );
    assert!(rp.landed && rd.landed, "{rp:?} {rd:?}");
    assert!(rp.landing_time < rd.landing_time);
}

#[test]
fn adaptation_reduces_final_tracking_error() {
    let a = Scenario::builtin("fig4-ground-effect").unwrap();
    let mut n = a.clone();
    n.set("lander.arc.adapt", "false").unwrap();
    let ra = simulate(&a, 1, None).unwrap().summary;
    let rn = simulate(&n, 1, None).unwrap().summary;
    println!(
        "final tracking error: with {:.4} m, without {:.4} m (landed {} / {}; times {:.3} / {:.3})",
        ra.final_tracking_error,
        rn.final_tracking_error,
        ra.landed,
        rn.landed,
        ra.landing_time,
        rn.landing_time
    );
    assert!(ra.final_tracking_error < rn.final_tracking_error);
}

#[test]
fn small_sweep_is_reproducible_across_thread_counts() {
    let s = Scenario::builtin("fig6-oscillating").unwrap();
    let a = sweep(&s, 8, 3, Some(1), false).unwrap();
    let b = sweep(&s, 8, 3, Some(2), false).unwrap();
    let key = |r: &quadland_sim::SweepRow| r.csv_line();
    assert_eq!(
        a.iter().map(key).collect::<Vec<_>>(),
        b.iter().map(key).collect::<Vec<_>>()
    );
    print!("{}", quadland_sim::sweep::report(&a, s.controller));
}

#[test]
fn trace_codes_are_the_core_names() {
    use quadland_sim::{MODE_NAMES, MODES, PHASE_NAMES, PHASES, mode_code, phase_code};
    for (k, m) in MODES.iter().enumerate() {
        assert_eq!(MODE_NAMES[k], m.as_str());
        assert_eq!(mode_code(*m), k as f64);
    }
    for (k, p) in PHASES.iter().enumerate() {
        assert_eq!(PHASE_NAMES[k], p.as_str());
        assert_eq!(phase_code(*p), k as f64);
    }
}

#[test]
fn px4_baseline_descends_and_its_land_detector_fires() {
    let mut s = Scenario::builtin("fig3-divergence").unwrap();
    s.set("controller", "px4").unwrap();
    let r = simulate(&s, 1, None).unwrap().summary;
    println!("{r:#?}");
    assert!(r.landed, "{r:?}");
    assert_eq!(r.final_mode, "off");
    // 0.5 m/s from 3 m with the heave: about 6 s, the relative speed at contact is the
    // commanded 0.5 m/s plus what the deck adds (|ż_d| ≤ 0.19 m/s on eq. 20).
    assert!(
        r.landing_time > 4.0 && r.landing_time < 9.0,
        "{}",
        r.landing_time
    );
    let v = r.touchdown_velocity.abs();
    assert!(v > 0.5 - 0.19 - 0.1 && v < 0.5 + 0.19 + 0.1, "{v}");
}
