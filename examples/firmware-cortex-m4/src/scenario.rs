//! The closed loop: `Lander<f32>` (default configuration) against [`crate::plant`], from a
//! 3 m hover to motors off. Deterministic: sensor noise from a fixed-seed xorshift32.

use crate::plant::{Plant, PlantConfig, Platform};
use core::mem::MaybeUninit;
use quadland_core::LanderConfig;
use quadland_core::{Lander, Mode, Reason};

/// Control period, s (100 Hz).
pub const DT: f32 = 0.01;
/// The relative distance arrives every this many periods (50 Hz, the paper's rate).
pub const RANGE_EVERY: u32 = 2;
/// Give up after this many periods (90 s).
pub const MAX_STEPS: u32 = 9000;
/// Initial height, m.
pub const START_HEIGHT: f32 = 3.0;
/// Success: impact relative speed at most this, m/s.
pub const MAX_IMPACT_SPEED: f32 = 0.1;
/// Relative-distance noise (uniform, this standard deviation), m.
pub const RANGE_NOISE: f32 = 0.01;
/// Accelerometer noise (uniform, this standard deviation), m/s².
pub const ACCEL_NOISE: f32 = 0.05;

/// What the run produced.
#[derive(Debug, Clone, Copy)]
pub struct Outcome {
    /// Reached Off, the plant touched the deck, and the impact speed is ≤ [`MAX_IMPACT_SPEED`].
    pub landed: bool,
    /// Mode at the end.
    pub final_mode: Mode,
    /// Landing attempts (Lander::attempts).
    pub attempts: u8,
    /// Go-arounds (entries into Abort).
    pub go_arounds: u32,
    /// Trigger time of the last landing, s (NaN if none).
    pub trigger_time: f32,
    /// The generator's planned duration at that trigger, s.
    pub planned_duration: f32,
    /// Detected contact − trigger, s (NaN if no contact).
    pub landing_duration: f32,
    /// Time of the plant's first contact, s (NaN if none).
    pub impact_time: f32,
    /// Relative speed at the plant's first contact, m/s (NaN if none).
    pub impact_speed: f32,
    /// Smallest z − z_d over the control samples before the first contact, m.
    pub min_clearance: f32,
    /// Smallest z − z_d over the samples in Abort (go-around), m (+Inf if none).
    pub abort_min_clearance: f32,
    /// Separate plant contacts (1 = no bounce).
    pub contacts: u32,
    /// Lander::step errors (must be 0).
    pub step_errors: u32,
    /// Control periods run.
    pub steps: u32,
    /// Time at the end, s.
    pub final_time: f32,
    /// Σ thrust over the run (a fingerprint of the whole trajectory for the comparison).
    pub thrust_sum: f32,
}

impl Outcome {
    /// Nothing run yet: no landing, no contact, no error.
    pub fn not_run() -> Self {
        Outcome {
            landed: false,
            final_mode: Mode::Hover,
            attempts: 0,
            go_arounds: 0,
            trigger_time: f32::NAN,
            planned_duration: f32::NAN,
            landing_duration: f32::NAN,
            impact_time: f32::NAN,
            impact_speed: f32::NAN,
            min_clearance: f32::INFINITY,
            abort_min_clearance: f32::INFINITY,
            contacts: 0,
            step_errors: 0,
            steps: 0,
            final_time: 0.0,
            thrust_sum: 0.0,
        }
    }

    /// The Lander could not be built (its configuration was refused): one step error.
    pub fn not_built() -> Self {
        Self {
            step_errors: 1,
            ..Self::not_run()
        }
    }
}

/// xorshift32: deterministic pseudo-noise.
struct XorShift32(u32);

impl XorShift32 {
    fn next(&mut self) -> u32 {
        let mut x = self.0;
        x ^= x << 13;
        x ^= x >> 17;
        x ^= x << 5;
        self.0 = x;
        x
    }

    /// Uniform noise with standard deviation `sigma` (half-width √3·σ).
    fn noise(&mut self, sigma: f32) -> f32 {
        let u = (self.next() >> 8) as f32 * (1.0 / 16_777_216.0); // [0, 1)
        (2.0 * u - 1.0) * 1.732_050_8 * sigma
    }
}

/// Builds the `Lander<f32>` (default configuration) into `slot`: a firmware keeps it in
/// a static, not on the control task's stack. `None` if the configuration is refused.
#[inline(never)]
pub fn make_lander(slot: &mut MaybeUninit<Lander<f32>>) -> Option<&mut Lander<f32>> {
    // The hover fit one pass over the window a step: no step of the control task blocks
    // for the whole fit (≈ 4.9 M instructions on the Cortex-M4F at the default window).
    let config = LanderConfig {
        fit_passes_per_step: 1,
        ..LanderConfig::default()
    };
    Lander::<f32>::new_in(slot, config).ok()
}

/// Runs the scenario on a freshly built `lander` (see [`make_lander`]).
#[inline(never)]
pub fn run(lander: &mut Lander<f32>) -> Outcome {
    let platform = Platform {
        amplitude: 0.1,
        freq_hz: 0.3,
    };
    let mut o = Outcome::not_run();
    lander.request_landing();
    let mut plant = Plant::new(PlantConfig::default(), START_HEIGHT);
    let mut rng = XorShift32(0x2545_f491);
    let mut thrust = plant.params.mass * crate::plant::GRAVITY;
    let mut k = 0u32;
    while k < MAX_STEPS {
        let t = k as f32 * DT;
        let clearance = plant.z - platform.zd(t);
        if plant.first_contact.is_none() {
            o.min_clearance = o.min_clearance.min(clearance);
        }
        let y = if k % RANGE_EVERY == 0 {
            Some(clearance + rng.noise(RANGE_NOISE))
        } else {
            None
        };
        let a = plant.accel + rng.noise(ACCEL_NOISE);
        match lander.step(DT, a, y) {
            Ok(cmd) => {
                thrust = cmd.thrust;
                o.final_mode = cmd.mode;
                if let Some(c) = cmd.change {
                    if matches!(
                        c.reason,
                        Reason::NisInconsistent
                            | Reason::MeasurementTimeout
                            | Reason::Infeasible(_)
                            | Reason::EstimatorFault
                    ) {
                        o.go_arounds = o.go_arounds.saturating_add(1);
                    }
                }
                if cmd.mode == Mode::Abort {
                    o.abort_min_clearance = o.abort_min_clearance.min(clearance);
                }
            }
            Err(_) => o.step_errors = o.step_errors.saturating_add(1),
        }
        o.thrust_sum += thrust;
        k += 1;
        if o.final_mode == Mode::Off {
            break;
        }
        plant.step(t, DT, thrust, &platform);
    }
    o.steps = k;
    o.final_time = k as f32 * DT;
    o.attempts = lander.attempts();
    o.contacts = plant.contacts;
    if let Some(l) = lander.landing() {
        o.trigger_time = l.started_at;
        o.planned_duration = l.planned_duration;
        if let Some(c) = l.contact_at {
            o.landing_duration = c - l.started_at;
        }
    }
    if let Some(c) = plant.first_contact {
        o.impact_time = c.t;
        o.impact_speed = c.rel_speed;
    }
    o.landed = o.final_mode == Mode::Off
        && plant.first_contact.is_some()
        && o.impact_speed <= MAX_IMPACT_SPEED;
    o
}
