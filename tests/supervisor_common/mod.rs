//! Closed-loop harness for the supervisor tests: the simulator's plant (eq. 1–2, ground
//! effect, contact), platform and sensors (noise, bias, latency, dropouts, bursts), with
//! the core's `Lander` stepped exactly as firmware would (one `step` per control period),
//! recording every mode change and the true clearance per step.
#![allow(dead_code)]

use quadland::core::{Command, Lander, LanderConfig, Mode, ModeChange};
use quadland_sim::{Plant, PlantConfig, Platform, PlatformSpec, SensorConfig, Sensors, Sinusoid};

pub struct Sim {
    pub plant: Plant,
    pub platform: Platform,
    pub sensors: Sensors,
    pub lander: Lander<f64>,
    pub dt: f64,
    pub k: usize,
    /// (t, change) of every mode change.
    pub changes: Vec<(f64, ModeChange)>,
    /// Lowest true clearance z − z_d seen while the mode was not Landing/Touchdown/Off.
    pub min_clearance_outside_landing: f64,
    /// The last command.
    pub last: Option<Command<f64>>,
    /// (t, mode before the step, true clearance) of every step.
    pub log: Vec<(f64, Mode, f64)>,
    /// In a go-around from a landing that has not yet climbed back above the floor.
    pub climbing_out: bool,
}

/// A JONSWAP sea of `hs` (m) and `tp` (s), γ = 3.3, 64 components, its phases seeded.
#[allow(dead_code)] // not every test binary uses it
pub fn jonswap(hs: f64, tp: f64, seed: u64) -> PlatformSpec {
    PlatformSpec::Jonswap {
        hs,
        tp,
        gamma: 3.3,
        n_components: 64,
        f_min: None,
        f_max: None,
        seed: Some(seed),
    }
}

pub fn sine(amplitude: f64, freq_hz: f64, phase: f64) -> PlatformSpec {
    PlatformSpec::Sinusoids {
        components: vec![Sinusoid {
            amplitude,
            freq_hz,
            phase,
        }],
    }
}

impl Sim {
    pub fn new(
        cfg: LanderConfig<f64>,
        sensors: SensorConfig,
        platform: PlatformSpec,
        dt: f64,
        seed: u64,
    ) -> Self {
        Self::new_at(cfg, sensors, platform, dt, seed, PlantConfig::default().z0)
    }

    /// [`Sim::new`] with the vehicle starting at height `z0`, m.
    pub fn new_at(
        cfg: LanderConfig<f64>,
        sensors: SensorConfig,
        platform: PlatformSpec,
        dt: f64,
        seed: u64,
        z0: f64,
    ) -> Self {
        let plant = Plant::new(PlantConfig {
            mass: cfg.arc.mass,
            u_min: cfg.arc.u_min,
            u_max: cfg.arc.u_max,
            z0,
            ..PlantConfig::default()
        })
        .unwrap();
        Self {
            plant,
            platform: Platform::new(&platform, seed).unwrap(),
            sensors: Sensors::new(&sensors, seed).unwrap(),
            lander: Lander::new(cfg).unwrap(),
            dt,
            k: 0,
            changes: Vec::new(),
            min_clearance_outside_landing: f64::INFINITY,
            last: None,
            log: Vec::new(),
            climbing_out: false,
        }
    }

    /// A built-in scenario of the simulator (its plant, platform, sensors, lander config,
    /// control period), for `seed`, with the landing requested at the scenario's time
    /// (returned).
    pub fn from_scenario(name: &str, seed: u64) -> (Self, f64) {
        let sc = quadland_sim::Scenario::builtin(name).unwrap();
        let plant = Plant::new(sc.plant).unwrap();
        let sim = Self {
            plant,
            platform: Platform::new(&sc.platform, seed).unwrap(),
            sensors: Sensors::new(&sc.sensors, seed).unwrap(),
            lander: Lander::new(sc.lander).unwrap(),
            dt: sc.control_dt,
            k: 0,
            changes: Vec::new(),
            min_clearance_outside_landing: f64::INFINITY,
            last: None,
            log: Vec::new(),
            climbing_out: false,
        };
        (sim, sc.land_request_at)
    }

    pub fn t(&self) -> f64 {
        self.k as f64 * self.dt
    }

    /// True clearance z − z_d, m.
    pub fn clearance(&self) -> f64 {
        self.plant.state().z - self.platform.zd(self.t())
    }

    /// One control period with the sensors' readings; `edit` may alter them (to inject
    /// faults) before the Lander sees them.
    pub fn step_with(
        &mut self,
        edit: impl FnOnce(f64, &mut f64, &mut Option<f64>),
    ) -> Command<f64> {
        let t = self.t();
        let s = self.plant.state();
        let zd = self.platform.zd(t);
        let mut rd = self
            .sensors
            .update(t, s.z - zd, self.plant.acceleration())
            .unwrap();
        edit(t, &mut rd.accel, &mut rd.rel_distance);
        let mode_before = self.lander.mode();
        self.log.push((t, mode_before, s.z - zd));
        // A go-around commanded during a landing starts below the floor by construction: its
        // climb counts as "outside a landing" once it is back above the floor (it must not
        // touch the deck before: the tests check the contacts separately).
        let clearance = s.z - zd;
        if self.climbing_out && clearance >= self.lander.config().clearance_floor {
            self.climbing_out = false;
        }
        if !matches!(mode_before, Mode::Landing | Mode::Touchdown | Mode::Off) && !self.climbing_out
        {
            self.min_clearance_outside_landing = self.min_clearance_outside_landing.min(clearance);
        }
        let cmd = self
            .lander
            .step(self.dt, rd.accel, rd.rel_distance)
            .unwrap();
        assert!(cmd.thrust.is_finite());
        if let Some(c) = cmd.change {
            self.changes.push((t, c));
            if c.from == Mode::Landing && c.to == Mode::Abort {
                self.climbing_out = clearance < self.lander.config().clearance_floor;
            }
        }
        self.plant
            .step(self.dt, cmd.thrust, &self.platform, t)
            .unwrap();
        self.k += 1;
        self.last = Some(cmd);
        cmd
    }

    pub fn step(&mut self) -> Command<f64> {
        self.step_with(|_, _, _| {})
    }

    /// Runs for `seconds`, or until `stop(self)` is true; returns whether it stopped.
    pub fn run_until(&mut self, seconds: f64, mut stop: impl FnMut(&Self) -> bool) -> bool {
        let n = (seconds / self.dt).round() as usize;
        for _ in 0..n {
            self.step();
            if stop(self) {
                return true;
            }
        }
        false
    }

    pub fn mode(&self) -> Mode {
        self.lander.mode()
    }

    /// The reasons of the changes into `to`.
    pub fn reasons_into(&self, to: Mode) -> Vec<String> {
        self.changes
            .iter()
            .filter(|(_, c)| c.to == to)
            .map(|(t, c)| format!("t={t:.2} {:?}", c.reason))
            .collect()
    }
}
