//! Whole-loop tests of the supervisor (issue: "ARC tracking controller and the landing
//! supervisor"): the Lander against a small plant with sensor noise, on the paper's
//! platform (A = 0.1 m, f = 0.3 Hz, eq. 20).

mod common_plant;

use common_plant::{Plant, Platform, Sensors};
use quadland::core::lander::{Lander, Mode, Reason};
use quadland::core::lander_config::LanderConfig;

const DT: f64 = 0.01; // 100 Hz control
const RANGE_EVERY: usize = 2; // relative distance at 50 Hz (the paper's rate)

struct Run {
    plant: Plant,
    lander: Lander<f64>,
    sensors: Sensors,
    theta_ok: bool,
    modes: Vec<(f64, Mode, Reason)>,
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
        }
    }

    /// Runs `n` control periods; `drop_range(k)` says whether sample k's distance is lost.
    fn run(&mut self, n: usize, drop_range: impl Fn(f64) -> bool) {
        let mut accel = 0.0;
        for k in 0..n {
            let t = self.plant.t;
            let y = if k % RANGE_EVERY == 0 && !drop_range(t) {
                Some(self.sensors.range(self.plant.gap()))
            } else {
                None
            };
            let a = self.sensors.accel(accel);
            let cmd = self.lander.step(DT, a, y).unwrap();
            assert!(cmd.thrust.is_finite());
            let (lo, hi) = self.lander.arc().theta_bounds();
            let th = self.lander.arc().theta_hat();
            self.theta_ok &= th >= lo && th <= hi;
            if let Some(c) = cmd.change {
                self.modes.push((self.plant.t, c.to, c.reason));
            }
            accel = self.plant.step(DT, cmd.thrust, 4);
            if self.lander.mode() == Mode::Off {
                break;
            }
        }
    }
}

#[test]
fn lands_from_3m_on_the_paper_platform() {
    let mut r = Run::new(1, 3.0);
    r.lander.request_landing();
    r.run(6000, |_| false);
    println!("mode changes: {:?}", r.modes);
    let rec = *r.lander.landing().expect("landing started");
    let (t_contact, v_rel) = r.plant.contact.expect("plant touched down");
    let planned = rec.plan.touchdown;
    let duration = t_contact - rec.started_at;
    println!(
        "trigger at {:.2} s, planned {:.3} s, contact after {:.3} s, impact {:.4} m/s",
        rec.started_at, planned, duration, v_rel
    );
    assert!(r.theta_ok, "θ̂ left its bounds");
    // Touchdown speed bound from the issue (≤ 0.1 m/s relative).
    assert!(v_rel.abs() <= 0.1, "touchdown speed {v_rel}");
    // Landing duration within 10 % of the generator's own plan.
    assert!(
        (duration - planned).abs() <= 0.1 * planned,
        "{duration} vs plan {planned}"
    );
    // No contact before the planned touchdown: the earliest contact the tracking error
    // allows is bounded by the 10 % band above; here we require the stricter "not before
    // the plan minus two control periods".
    assert!(
        duration >= planned - 2.0 * DT,
        "early contact: {duration} < {planned}"
    );
    assert!(matches!(r.lander.mode(), Mode::Off | Mode::Touchdown));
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
