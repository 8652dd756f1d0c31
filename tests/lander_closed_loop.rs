//! Whole-loop tests of the supervisor (issue: "ARC tracking controller and the landing
//! supervisor"): the Lander against a small plant with sensor noise, on the paper's
//! platform (A = 0.1 m, f = 0.3 Hz, eq. 20).

mod common_plant;

use common_plant::{Plant, Platform, Sensors};
use quadland::core::LanderConfig;
use quadland::core::{Lander, Mode, Reason};

const DT: f64 = 0.01; // 100 Hz control
const RANGE_EVERY: usize = 2; // relative distance at 50 Hz (the paper's rate)

struct Run {
    plant: Plant,
    lander: Lander<f64>,
    sensors: Sensors,
    theta_ok: bool,
    modes: Vec<(f64, Mode, Reason)>,
    accel: f64,
    k: usize,
}

impl Run {
    fn new(seed: u64, z0: f64) -> Self {
        let platform = Platform {
            amplitude: 0.1,
            freq_hz: 0.3,
            phase: 0.0,
        };
        let cfg = LanderConfig::<f64>::default();
        let plant = Plant::new(cfg.arc.mass, z0, platform);
        Self {
            plant,
            lander: Lander::new(cfg).unwrap(),
            sensors: Sensors::new(seed, 0.05, 0.01),
            theta_ok: true,
            modes: Vec::new(),
            accel: 0.0,
            k: 0,
        }
    }

    /// Runs `n` control periods; `drop_range(k)` says whether sample k's distance is lost.
    fn run(&mut self, n: usize, drop_range: impl Fn(f64) -> bool) {
        for _ in 0..n {
            let t = self.plant.t;
            self.k += 1;
            let y = if self.k % RANGE_EVERY == 0 && !drop_range(t) {
                Some(self.sensors.range(self.plant.gap()))
            } else {
                None
            };
            let a = self.sensors.accel(self.accel);
            let cmd = self.lander.step(DT, a, y).unwrap();
            assert!(cmd.thrust.is_finite());
            let (lo, hi) = self.lander.arc().theta_bounds();
            let th = self.lander.arc().theta_hat();
            self.theta_ok &= th >= lo && th <= hi;
            if let Some(c) = cmd.change {
                self.modes.push((self.plant.t, c.to, c.reason));
            }
            self.accel = self.plant.step(DT, cmd.thrust, 4);
            if self.lander.mode() == Mode::Off {
                break;
            }
        }
    }
}

#[test]
fn lands_from_3m_on_the_paper_platform() {
    // Several seeds: the bounds must hold for the noise, not for one lucky draw.
    for seed in 1..=6 {
        let mut r = Run::new(seed, 3.0);
        r.lander.request_landing();
        r.run(6000, |_| false);
        let rec = *r.lander.landing().expect("landing started");
        let (t_contact, v_rel) = r.plant.contact.expect("plant touched down");
        let duration = t_contact - rec.started_at;
        println!(
            "seed {seed}: trigger {:.2} s, generator touchdown (flare point) {:.3} s, planned contact {:.3} s, \
             contact after {:.3} s at {:.4} m/s, detected after {:.3} s, attempts {}",
            rec.started_at,
            rec.plan.touchdown,
            rec.planned_duration,
            duration,
            v_rel,
            rec.contact_at.map_or(f64::NAN, |t| t - rec.started_at),
            r.lander.attempts()
        );
        assert!(r.theta_ok, "θ̂ left its bounds");
        assert_eq!(r.lander.attempts(), 1, "went around: {:?}", r.modes);
        // The bound on the relative touchdown speed.
        assert!(v_rel.abs() <= 0.1, "seed {seed}: touchdown speed {v_rel}");
        // Landing duration (trigger to contact) within 10 % of the plan: the generator's
        // time to the flare point plus flare_height / flare_speed.
        let planned = rec.planned_duration;
        assert!(
            (duration - planned).abs() <= 0.1 * planned,
            "seed {seed}: {duration} vs {planned}"
        );
        // No contact before the planned touchdown: the generator's reference reaches the
        // flare point (flare_height above the estimated deck, zero relative velocity) at
        // plan.touchdown; the vehicle must still be airborne then.
        assert!(
            duration > rec.plan.touchdown,
            "seed {seed}: contact at {duration} before {}",
            rec.plan.touchdown
        );
        // The supervisor saw the contact (and ramped the motors down).
        assert!(rec.contact_at.is_some());
        assert_eq!(r.lander.mode(), Mode::Off);
    }
}

#[test]
fn measurement_loss_during_landing_aborts_and_climbs_away() {
    let mut r = Run::new(2, 3.0);
    r.lander.request_landing();
    // Run until the landing starts, then lose the distance sensor for good.
    let mut t_loss = None;
    for _ in 0..6000 {
        r.run(1, |_| false);
        if r.lander.mode() == Mode::Landing {
            t_loss = Some(r.plant.t + 0.3);
            break;
        }
    }
    let t_loss = t_loss.expect("landing started");
    r.run(1000, |t| t >= t_loss);
    println!("mode changes: {:?}", r.modes);
    let abort = r
        .modes
        .iter()
        .find(|(_, m, _)| *m == Mode::Abort)
        .expect("aborted");
    assert_eq!(abort.2, Reason::MeasurementTimeout);
    assert!(
        r.plant.contact.is_none(),
        "touched the platform during the go-around"
    );
    assert!(r.theta_ok);
    // It climbs toward the safe height (2 m) without the distance sensor.
    assert!(
        r.plant.z > 1.5,
        "height after 10 s of go-around: {}",
        r.plant.z
    );
    assert!(
        r.plant.min_clearance > 0.2,
        "min clearance {}",
        r.plant.min_clearance
    );
}

#[test]
fn a_platform_that_changes_its_motion_restarts_the_estimator_in_hover() {
    // Hover (no landing request) while the UKF converges, then the platform's frequency
    // jumps from 0.3 to 0.15 Hz: the filter's innovations grow, the mean NIS exceeds its
    // threshold and the supervisor re-initialises from a new hover window.
    let mut r = Run::new(3, 3.0);
    r.run(2000, |_| false); // 20 s
    assert!(
        r.lander.estimator_ready(),
        "UKF started after the hover window"
    );
    r.plant.platform.freq_hz = 0.15;
    r.plant.platform.amplitude = 0.3;
    let mut restarted = false;
    for _ in 0..1000 {
        r.run(1, |_| false);
        if !r.lander.estimator_ready() {
            restarted = true;
            break;
        }
    }
    assert!(
        restarted,
        "the estimator kept running on a platform it no longer models"
    );
    // And it comes back on the new platform.
    r.run(2000, |_| false);
    assert!(r.lander.estimator_ready());
    let est = r.lander.estimate();
    let w = 2.0 * std::f64::consts::PI * 0.15;
    println!("re-estimated ω = {:.4} rad/s (truth {w:.4})", est.omega);
    assert!((est.omega - w).abs() < 0.05 * w, "ω̂ = {} vs {w}", est.omega);
}
