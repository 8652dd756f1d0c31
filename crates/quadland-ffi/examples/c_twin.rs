//! The Rust twin of the C programs' landing (`c/flight.h`): the same plant (`c/plant.h`, transcribed
//! operation for operation), the same inputs, flown through the Rust API
//! (`quadland_core::Lander<f32>`) instead of the C ABI. It prints the same trace;
//! `scripts/c-host.sh` requires the two to be identical byte for byte.
//!
//! ```sh
//! cargo run -p quadland-ffi --example c_twin
//! ```

use quadland_core::{Lander, LanderConfig, Mode};
use quadland_ffi::{QuadlandMode, QuadlandReason};

const DT: f32 = 0.01;
const MASS: f32 = 0.5;
const G: f32 = 9.81;
const DECK_A: f32 = 0.1;
const DECK_W: f32 = 1.884_955_6;
// The same digits as c/plant.h: both languages round the same literal to the same f32.
#[allow(clippy::excessive_precision)]
const ROT_C: f32 = 0.999_822_35;
const ROT_S: f32 = 0.018_848_44;
const RANGE_NOISE: f32 = 0.02;
const ACCEL_NOISE: f32 = 0.1;
const Z0: f32 = 3.0;
const REQUEST_STEP: u32 = 500;
const MAX_STEPS: u32 = 6000;

struct Plant {
    z: f32,
    v: f32,
    a: f32,
    s: f32,
    c: f32,
    rng: u32,
}

impl Plant {
    fn new() -> Self {
        Self {
            z: Z0,
            v: 0.0,
            a: 0.0,
            s: 0.0,
            c: 1.0,
            rng: 12345,
        }
    }

    fn noise(&mut self, width: f32) -> f32 {
        self.rng = self.rng.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
        let u = (self.rng >> 8) as f32 * (1.0 / 16_777_216.0);
        (u - 0.5) * width
    }

    fn zd(&self) -> f32 {
        DECK_A * self.s
    }

    fn zd_dot(&self) -> f32 {
        DECK_A * DECK_W * self.c
    }

    fn step(&mut self, u: f32) {
        self.a = u / MASS - G;
        self.v += self.a * DT;
        self.z += self.v * DT;
        let s = ROT_C * self.s + ROT_S * self.c;
        let c = ROT_C * self.c - ROT_S * self.s;
        self.s = s;
        self.c = c;
    }
}

fn mode_code(m: Mode) -> i32 {
    QuadlandMode::from(m) as i32
}

fn main() {
    let mut lander = match Lander::<f32>::new(LanderConfig {
        // As `flight_run` sets it: the hover fit one pass a step.
        fit_passes_per_step: 1,
        ..LanderConfig::default()
    }) {
        Ok(l) => l,
        Err(e) => {
            eprintln!("init: {e}");
            std::process::exit(1);
        }
    };
    let mut p = Plant::new();
    for k in 0..MAX_STEPS {
        if k == REQUEST_STEP {
            lander.request_landing();
        }
        let y = (p.z - p.zd()) + p.noise(RANGE_NOISE);
        let a = p.a + p.noise(ACCEL_NOISE);
        let cmd = match lander.step(DT, a, Some(y)) {
            Ok(c) => c,
            Err(e) => {
                eprintln!("step {k}: {e}");
                std::process::exit(1);
            }
        };
        println!("{k} {} {:08x}", mode_code(cmd.mode), cmd.thrust.to_bits());
        if let Some(c) = cmd.change {
            println!(
                "change {k} {}->{} {} {}",
                mode_code(c.from),
                mode_code(c.to),
                QuadlandReason::from(c.reason) as i32,
                c.reason.as_str()
            );
        }
        p.step(cmd.thrust);
        if p.z - p.zd() <= 0.0 {
            let v = p.v - p.zd_dot();
            println!("contact {k} {:08x}", v.to_bits());
            eprintln!("contact at step {k}, relative speed {v:.4} m/s");
            std::process::exit(if v.abs() <= 0.15 { 0 } else { 1 });
        }
    }
    println!("no contact");
    std::process::exit(1);
}
