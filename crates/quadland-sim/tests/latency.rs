//! The range latency measured in hover (`quadland_core::LatencyEstimator`), closed loop on
//! the simulator: a lander told the wrong latency measures the right one, flies it, and
//! lands softly; no landing starts before the measurement.
//!
//! The tolerance is the one the landing needs, `LATENCY_TOLERANCE` = 10 ms (over 200 seas
//! at 40 ms, flying 30–50 ms gave no hard contact, 20 ms gave 3). What the loop measures is
//! the range's age as it sees it: the sensor's latency plus the wait for the next control
//! tick, on average half a period (5 ms at the scenario's 100 Hz), so the flown latency is
//! compared with L + dt/2.

use quadland_core::{BLOCK_TIME, LATENCY_TOLERANCE, MIN_BLOCKS};
use quadland_sim::{Scenario, simulate};

/// The sea-campaign centre (H_s 0.5 m, T_p 8 s) with a range `true_l` late and the lander
/// told `told`.
fn run(true_l: f64, told: f64, seed: u64) -> quadland_sim::Summary {
    let mut s = Scenario::builtin("sea-campaign").unwrap();
    s.set("sensors.distance.latency", &true_l.to_string())
        .unwrap();
    s.set("sensors.distance.max_buffer", "64").unwrap();
    s.set("lander.estimator.range_latency", &told.to_string())
        .unwrap();
    s.set("duration", "70").unwrap();
    simulate(&s, seed, None).unwrap().summary
}

#[test]
fn a_lander_told_the_wrong_latency_measures_and_flies_the_right_one() {
    let dt = Scenario::builtin("sea-campaign").unwrap().control_dt;
    for (seed, true_l, told) in [(1, 0.04, 0.0), (2, 0.0, 0.04), (3, 0.025, 0.0)] {
        let s = run(true_l, told, seed);
        let seen = true_l + 0.5 * dt;
        assert!(
            (s.range_latency_flown - seen).abs() <= LATENCY_TOLERANCE,
            "seed {seed}, latency {true_l} told {told}: flew {} (measured {} ± {})",
            s.range_latency_flown,
            s.latency_measured,
            s.latency_sigma
        );
        assert!(s.landed, "seed {seed}: did not land ({})", s.final_waiting);
        assert!(
            s.touchdown_velocity.abs() <= 0.15,
            "seed {seed}: touched down at {} m/s",
            s.touchdown_velocity
        );
        assert_eq!(s.contacts_outside_landing, 0);
        // No landing before the measurement: MIN_BLOCKS blocks of 6 s after the request.
        let blocks = f64::from(MIN_BLOCKS) * BLOCK_TIME;
        assert!(
            s.trigger_time >= blocks,
            "seed {seed}: triggered at {} s, before {blocks} s of dither",
            s.trigger_time
        );
    }
}
