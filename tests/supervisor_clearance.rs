//! Issue 12: clearance can never be lost outside a landing. While hovering, estimating,
//! restarting, climbing or going around, the hold is on the measured relative distance
//! and a watchdog climbs away below `clearance_floor`. Checked in closed loop with the
//! simulator's plant and sensors under accelerometer bias ±0.3 m/s², 50 ms range latency,
//! 20 % dropouts plus bursts, at dt = 0.002, 0.01 and 0.02 s, for 120 s of hover with a
//! landing never requested and with one requested at t = 0.
//!
//! The asserted bound is the floor itself, on the TRUE clearance (from the plant), at every
//! step whose mode is not Landing/Touchdown/Off — except the climb of a go-around commanded
//! during a landing, which starts below the floor by construction, until it is back above
//! it (no contact is allowed there either: asserted below). No tolerance: the invariant is
//! that the vehicle never gets below the floor there.

mod supervisor_common;

use quadland::core::{LanderConfig, Mode, Reason};
use quadland_sim::SensorConfig;
use supervisor_common::{Sim, jonswap, sine};

fn faulty_sensors(bias: f64, dt: f64) -> SensorConfig {
    let mut s = SensorConfig::default();
    s.accel.bias = bias;
    // The accelerometer at least at the control rate.
    s.accel.rate_hz = (1.0 / dt).max(s.accel.rate_hz);
    s.distance.latency = 0.05;
    s.distance.dropout_prob = 0.2;
    s.distance.burst_prob = 0.01;
    s.distance.burst_len = 20;
    s
}

fn check(bias: f64, dt: f64, request: bool, seed: u64) {
    let cfg = LanderConfig::<f64>::default();
    let floor = cfg.clearance_floor;
    let mut sim = Sim::new(cfg, faulty_sensors(bias, dt), sine(0.1, 0.3, 0.0), dt, seed);
    if request {
        sim.lander.request_landing();
    }
    let n = (120.0 / dt).round() as usize;
    for _ in 0..n {
        sim.step();
        if matches!(sim.mode(), Mode::Off) {
            break;
        }
    }
    assert!(
        sim.min_clearance_outside_landing >= floor,
        "bias {bias}, dt {dt}, request {request}: true clearance {:.3} m < floor {floor} m outside a landing; changes {:?}",
        sim.min_clearance_outside_landing,
        sim.changes
    );
    if !request {
        assert!(
            sim.changes.iter().all(|(_, c)| c.to != Mode::Landing),
            "a landing started without a request"
        );
    }
    // No contact with the deck outside a landing.
    if let Some(c) = sim.plant.touchdown() {
        let landing_started = sim
            .changes
            .iter()
            .any(|(t, ch)| ch.reason == Reason::LandingStarted && *t <= c.t);
        assert!(
            landing_started,
            "contact at t = {:.2} s outside a landing",
            c.t
        );
    }
    println!(
        "bias {bias:+.1} dt {dt} request {request}: min clearance outside landing {:.3} m, final mode {:?}, changes {}",
        sim.min_clearance_outside_landing,
        sim.mode(),
        sim.changes.len()
    );
}

#[test]
fn clearance_held_without_request() {
    for dt in [0.002, 0.01, 0.02] {
        for bias in [-0.3, 0.3] {
            check(bias, dt, false, 7);
        }
    }
}

#[test]
fn clearance_held_with_request() {
    for dt in [0.002, 0.01, 0.02] {
        for bias in [-0.3, 0.3] {
            check(bias, dt, true, 11);
        }
    }
}

/// The watchdog itself: a hover hold commanded below the floor (a hover height under the
/// floor is what a drifting estimate produces) is left with `ClearanceLow` and a climb.
#[test]
fn watchdog_climbs_away_below_the_floor() {
    let cfg = LanderConfig::<f64> {
        clearance_floor: 1.5,
        ..LanderConfig::default()
    };
    let mut sensors = SensorConfig::default();
    sensors.accel.bias = 0.0;
    let mut sim = Sim::new(cfg, sensors, sine(0.1, 0.3, 0.0), 0.01, 3);
    // Start below the floor: the plant starts at 3 m; fake the range as 2 m lower for 1 s.
    let mut saw = false;
    for _ in 0..300 {
        let cmd = sim.step_with(|t, _, y| {
            if t < 1.0 {
                if let Some(v) = y.as_mut() {
                    *v -= 2.0;
                }
            }
        });
        if let Some(c) = cmd.change {
            if c.reason == Reason::ClearanceLow {
                assert_eq!(c.from, Mode::Hover);
                assert_eq!(c.to, Mode::Abort);
                saw = true;
            }
        }
    }
    assert!(saw, "no ClearanceLow; changes {:?}", sim.changes);
}

/// A control loop slower than the landing is validated for (50 Hz, `MAX_LANDING_DT`) does
/// not land: the request waits with `ControlRateTooSlow`, and the vehicle keeps its
/// clearance (the same floor, under the same faults, as above). Without this check the
/// paper's scenario at 10 Hz touched down at 0.83 m/s. A 50 Hz loop whose period jitters
/// by ±10 % about 20 ms still lands: the check is on the mean period.
#[test]
fn a_control_loop_slower_than_50_hz_declines_and_keeps_its_clearance() {
    use quadland::core::{MAX_LANDING_DT, Waiting};
    for (dt, bias) in [(0.1, 0.3), (0.05, -0.3), (0.025, 0.3)] {
        assert!(dt > MAX_LANDING_DT);
        check(bias, dt, true, 5);
        let cfg = LanderConfig::<f64>::default();
        let mut sim = Sim::new(cfg, faulty_sensors(bias, dt), sine(0.1, 0.3, 0.0), dt, 5);
        sim.lander.request_landing();
        sim.run_until(60.0, |_| false);
        assert_eq!(
            sim.mode(),
            Mode::Hover,
            "dt {dt}: changes {:?}",
            sim.changes
        );
        assert!(sim.changes.iter().all(|(_, c)| c.to != Mode::Landing));
        let waiting = sim.lander.diagnostics().and_then(|d| d.waiting);
        assert_eq!(waiting, Some(Waiting::ControlRateTooSlow), "dt {dt}");
        assert!(sim.plant.touchdown().is_none());
    }
}

/// The mean period decides, not one long tick: a 50 Hz loop with ±10 % jitter (periods
/// alternating 18 and 22 ms) lands softly on the paper's deck.
#[test]
fn a_jittery_50_hz_loop_lands() {
    let cfg = LanderConfig::<f64>::default();
    let mut sensors = SensorConfig::default();
    sensors.accel.rate_hz = 100.0;
    let mut sim = Sim::new(cfg, sensors, sine(0.1, 0.3, 0.0), 0.02, 2);
    sim.lander.request_landing();
    let mut t = 0.0;
    let mut k = 0u32;
    while t < 90.0 && sim.plant.touchdown().is_none() {
        let dt = if k % 2 == 0 { 0.018 } else { 0.022 };
        sim.dt = dt;
        // `Sim::t` is k·dt; keep the plant clock right by stepping the lander directly.
        let s = sim.plant.state();
        let zd = sim.platform.zd(t);
        let rd = sim
            .sensors
            .update(t, s.z - zd, sim.plant.acceleration())
            .unwrap();
        let cmd = sim.lander.step(dt, rd.accel, rd.rel_distance).unwrap();
        sim.plant.step(dt, cmd.thrust, &sim.platform, t).unwrap();
        t += dt;
        k += 1;
    }
    let c = sim
        .plant
        .touchdown()
        .expect("a 50 Hz loop with jitter lands");
    assert!(
        c.rel_velocity.abs() <= 0.15,
        "touchdown {:.3} m/s",
        c.rel_velocity
    );
}

/// Steep short seas under the hover at start-up: JONSWAP H_s = 1.8 m, T_p = 4.8 s (a
/// significant deck speed of about 1.5 m/s, beyond the default envelope), from 4 m as the
/// sea scenarios start, 44 ms of range latency, a bias of ±0.25 m/s², no landing
/// requested, six sea seeds: the hover observer runs boosted (2.4, 1.2, 0.6 rad/s over the
/// first 11.7 s) around this deck's 1.3 rad/s. Bound: the invariant itself (true clearance
/// ≥ `clearance_floor`, no contact) over the first 30 s. These six seas keep 0.65 m or more
/// with and without the bias projection of `HoverObserver`; the campaign run that met the
/// deck without it (sweep seed 5, H_s 1–2 m, T_p 4–7 s, run 294) had its own sea and
/// faults, and the projection is tested on the observer (`ukf_hover_observer.rs`).
#[test]
fn a_steep_sea_at_start_up_does_not_swing_the_hover_into_it() {
    let dt = 0.005;
    for seed in 1..=6u64 {
        let bias = if seed % 2 == 0 { 0.25 } else { -0.25 };
        let cfg = LanderConfig::<f64>::default();
        let floor = cfg.clearance_floor;
        let mut sensors = SensorConfig::default();
        sensors.accel.bias = bias;
        sensors.accel.rate_hz = 200.0;
        sensors.distance.latency = 0.044;
        let sea = jonswap(1.8, 4.8, seed);
        // From 4 m, as the sea scenarios start (above the crests they draw).
        let mut sim = Sim::new_at(cfg, sensors, sea, dt, seed, 4.0);
        for _ in 0..(30.0 / dt) as usize {
            sim.step();
        }
        println!(
            "seed {seed} bias {bias:+}: min clearance {:.3} m",
            sim.min_clearance_outside_landing
        );
        assert!(
            sim.min_clearance_outside_landing >= floor,
            "seed {seed} bias {bias}: true clearance {:.3} m < floor {floor} m; changes {:?}",
            sim.min_clearance_outside_landing,
            sim.changes
        );
        assert!(
            sim.plant.touchdown().is_none(),
            "seed {seed} bias {bias}: contact"
        );
    }
}
