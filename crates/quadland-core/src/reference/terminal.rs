//! The terminal descent: the end of a landing flown on the **measured** relative state.
//!
//! The generator of §IV plans on the deck *predicted* over the whole landing (eqs. 16, 17).
//! On a random sea that prediction can be off by a decimetre in the last second, and a plan
//! that brakes at the last moment then meets the deck at √(2·a·δ). The terminal descent is
//! the safety net and the final approach: a reference in the relative coordinate
//! h = z − z_d, tracked on the relative-state observer
//! ([`crate::estimation::RelativeObserver`]), that never asks for a relative speed the
//! vehicle could not brake to `flare_speed` by `flare_height`:
//!
//! ```text
//! v_des(h) = −min(v_max, √(v_f² + 2·a_t·max(h − h_f, 0)))
//! ```
//!
//! a constant-deceleration profile (a_t = `decel`) that reaches v_f = `flare_speed` at
//! h_f = `flare_height` and then closes the last h_f at v_f (the flare). The reference
//! (h_r, ḣ_r) moves along it with bounded acceleration:
//!
//! - **closing faster than the profile** (ḣ_r < v_des(h_r): the deck came up sooner than
//!   predicted, or the approach handed over too fast): brake with the deceleration that
//!   reaches v_f at h_f, a_req = (ḣ_r² − v_f²)/(2·(h_r − h_f)), at least a_t and at most
//!   `brake` (the vehicle's thrust margin);
//! - **slower than the profile** (the deck fell away, or the approach ended above the
//!   flare point): accelerate down towards it at most `accel`;
//!
//! and below the deck (h_r < −2·h_f, a deck estimated low) it stops. The supervisor enters
//! it when the generator reaches the flare point, and at any time during the approach when
//! the measured relative state closes faster than v_des allows (see `lander`). Fixed size,
//! no heap, no panics.

use crate::reference::{Phase, Reference};
use crate::scalar::{Real, lit};

/// The terminal descent's limits.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TerminalProfile<T> {
    /// a_t: the profile's relative deceleration, m/s² (> 0).
    pub decel: T,
    /// Largest downward relative acceleration towards the profile, m/s² (> 0).
    pub accel: T,
    /// Largest deceleration when closing faster than the profile, m/s² (≥ `decel`).
    pub brake: T,
    /// h_f: where the profile reaches `flare_speed`, m (≥ 0).
    pub flare_height: T,
    /// v_f: the relative speed of the flare and of the contact, m/s (> 0).
    pub flare_speed: T,
    /// Largest relative descent speed, m/s (> 0).
    pub v_max: T,
}

impl<T: Real> TerminalProfile<T> {
    /// v_des(h) ≤ 0: the fastest relative descent at height `h` above the deck from which
    /// the profile still reaches `flare_speed` at `flare_height`.
    pub fn speed(&self, h: T) -> T {
        let d = (h - self.flare_height).max(T::zero());
        let v2 = self.flare_speed * self.flare_speed + lit::<T>(2.0) * self.decel * d;
        -(v2.sqrt().min(self.v_max))
    }

    /// `true` when a relative state (h, ḣ) closes faster than a deceleration of `decel`
    /// could brake to `flare_speed` by `flare_height`: the profile without its v_max cap
    /// (a coast at v_max over a rising deck closes faster than v_max and is still on plan).
    pub fn exceeded(&self, h: T, h_dot: T) -> bool {
        let d = (h - self.flare_height).max(T::zero());
        let v2 = self.flare_speed * self.flare_speed + lit::<T>(2.0) * self.decel * d;
        h_dot < -v2.sqrt()
    }
}

/// The terminal reference (h_r, ḣ_r) in relative coordinates (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TerminalDescent<T> {
    h: T,
    h_dot: T,
    /// The last step held (the relative distance was not measured).
    held: bool,
}

impl<T: Real> TerminalDescent<T> {
    /// Starts at the relative state (h, ḣ) (the observer's, so the switch is bumpless).
    pub fn new(h: T, h_dot: T) -> Self {
        Self {
            h,
            h_dot,
            held: false,
        }
    }

    /// `true` when the last step held ([`TerminalDescent::step_with`] with a floor).
    pub fn held(&self) -> bool {
        self.held
    }

    /// After a hold, restarts the reference at rest at the relative height `y` the
    /// observer has now that samples are back: the hold flew on an extrapolation, and
    /// the first samples move the observer by what it drifted (a vehicle that touched the
    /// deck during a 1.4 s burst was extrapolated 2 m up; the held reference, left there,
    /// commanded a climb of 1 m when the samples returned). Does nothing otherwise.
    pub fn resume(&mut self, y: T) {
        if self.held {
            self.h = y;
            self.h_dot = T::zero();
            self.held = false;
        }
    }

    /// Height of the reference above the deck, m.
    pub fn height(&self) -> T {
        self.h
    }

    /// Relative velocity of the reference, m/s.
    pub fn velocity(&self) -> T {
        self.h_dot
    }

    /// In the flare (h_r ≤ `flare_height`), keeps the reference within `max_error` of the
    /// relative height `y` the observer has now: after a dropout the observer's state can
    /// jump by centimetres when the samples resume, and a reference left far below it
    /// would command a thrust step (a reference 10 cm under a vehicle 5 cm up cut the
    /// thrust to zero and dropped it at 0.45 m/s in the campaign). Above the flare the
    /// reference is left alone: its lead over the vehicle is the braking.
    pub fn anchor(&mut self, p: &TerminalProfile<T>, y: T, max_error: T) {
        if self.h <= p.flare_height {
            self.h = self.h.max(y - max_error).min(y + max_error);
        }
    }

    /// `true` once the reference has reached the deck (h_r ≤ 0): contact may be declared.
    pub fn at_deck(&self) -> bool {
        self.h <= T::zero()
    }

    /// Advances the reference by `dt` (> 0, finite: the caller validates) and returns it in
    /// relative coordinates: z = h_r, ż = ḣ_r, z̈ = ḧ_r (the deck's acceleration is the
    /// caller's to add). Phase [`Phase::Terminal`] above the flare height, [`Phase::Flare`]
    /// below.
    pub fn step(&mut self, p: &TerminalProfile<T>, dt: T) -> Reference<T> {
        self.step_with(p, dt, None)
    }

    /// [`TerminalDescent::step`], or, with `hold = Some(h_min)` (the relative distance is
    /// not being measured), never descending: the reference brakes to ḣ_r = 0 (at most
    /// `brake`) if it is above `h_min`, and climbs to `h_min` if it is below (on the
    /// mirror of the profile, v = +min(v_max, √(2·a_t·(h_min − h))), accelerating at most
    /// `brake`). The caller grows `h_min` with the time without a sample, so that the
    /// margin covers what the deck can have done meanwhile.
    pub fn step_with(&mut self, p: &TerminalProfile<T>, dt: T, hold: Option<T>) -> Reference<T> {
        let (h, v) = (self.h, self.h_dot);
        let floor = -lit::<T>(2.0) * p.flare_height;
        self.held = hold.is_some();
        let a = if let Some(h_min) = hold {
            let below = (h_min - h).max(T::zero());
            let target = (lit::<T>(2.0) * p.decel * below).sqrt().min(p.v_max);
            ((target - v) / dt).max(-p.accel).min(p.brake)
        } else if h <= floor && v <= T::zero() {
            // Below the deck the reference stops (a deck estimated low is still reached).
            (-v / dt).min(p.brake)
        } else if p.exceeded(h, v) {
            let vf = p.flare_speed;
            let d = h - p.flare_height;
            let a_req = if d > T::zero() {
                (v * v - vf * vf) / (lit::<T>(2.0) * d)
            } else {
                (-vf - v) / dt
            };
            a_req.max(p.decel).min(p.brake)
        } else {
            let target = p.speed(h + v * dt);
            ((target - v) / dt).max(-p.accel).min(p.decel)
        };
        let v_next = v + a * dt;
        let mut h_next = h + (v + v_next) * lit::<T>(0.5) * dt;
        let mut v_out = v_next;
        if h_next < floor && v_next < T::zero() && h > floor {
            h_next = floor;
            v_out = T::zero();
        }
        self.h = h_next;
        self.h_dot = v_out;
        Reference {
            z: h_next,
            z_dot: v_out,
            z_ddot: a,
            phase: if h_next > p.flare_height {
                Phase::Terminal
            } else {
                Phase::Flare
            },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn profile() -> TerminalProfile<f64> {
        TerminalProfile {
            decel: 4.0,
            accel: 4.0,
            brake: 8.0,
            flare_height: 0.05,
            flare_speed: 0.06,
            v_max: 2.0,
        }
    }

    /// Runs the reference from (h, ḣ) to the deck; returns (speed at h = 0, largest
    /// deceleration used).
    fn run(h: f64, v: f64) -> (f64, f64) {
        let p = profile();
        let mut t = TerminalDescent::new(h, v);
        let dt = 0.002;
        let mut a_max: f64 = 0.0;
        for _ in 0..100_000 {
            let r = t.step(&p, dt);
            a_max = a_max.max(r.z_ddot);
            if t.at_deck() {
                return (r.z_dot, a_max);
            }
        }
        panic!("never reached the deck");
    }

    #[test]
    fn reaches_the_deck_at_flare_speed_from_rest_and_from_too_fast() {
        // From rest 0.5 m up, from the profile itself, and from 1.5 m/s at 0.2 m (faster
        // than the profile allows: braking harder than a_t): the contact speed is v_f to
        // the step's resolution (a·dt = 0.016 m/s at most).
        for (h, v) in [(0.5, 0.0), (0.5, profile().speed(0.5)), (0.2, -1.5)] {
            let (vc, a) = run(h, v);
            assert!((vc + 0.06).abs() < 0.02, "from ({h}, {v}): contact at {vc}");
            assert!(a <= 8.0 + 1e-9);
        }
    }

    #[test]
    fn a_state_beyond_the_brake_is_braked_at_the_brake() {
        // 2 m/s at 0.1 m needs (4 − 0.0036)/(2·0.05) = 40 m/s²: the reference brakes at the
        // brake limit and arrives faster than v_f (the case the supervisor's earlier
        // switch exists to prevent).
        let (vc, a) = run(0.1, -2.0);
        assert!((a - 8.0).abs() < 1e-9);
        assert!(vc < -0.5);
    }

    #[test]
    fn a_blind_reference_never_descends_and_climbs_to_its_floor() {
        // Blind at 0.1 m, closing at 1 m/s, with a floor at 0.3 m: the reference brakes at
        // the brake (never faster), turns, and settles at the floor without descending
        // below the height where it turned.
        let p = profile();
        let mut t = TerminalDescent::new(0.1, -1.0);
        let dt = 0.002;
        let mut lowest = f64::INFINITY;
        let mut descending_after_turn = false;
        let mut turned = false;
        for _ in 0..2000 {
            let r = t.step_with(&p, dt, Some(0.3));
            assert!(r.z_ddot <= p.brake + 1e-12 && r.z_ddot >= -p.accel - 1e-12);
            lowest = lowest.min(r.z);
            turned |= r.z_dot > 0.0;
            descending_after_turn |= turned && r.z < lowest - 1e-12;
        }
        // Braking 1 m/s at 8 m/s² takes 1/16 m: the turn is at 0.1 − 0.0625.
        assert!(
            (lowest - (0.1 - 1.0 / 16.0)).abs() < 2e-3,
            "lowest {lowest}"
        );
        assert!(!descending_after_turn);
        // The velocity follows the mirrored profile one step late: at the profile's speeds
        // (≤ 2 m/s) that is at most 2 m/s · dt = 4 mm of height past the floor.
        assert!(
            (t.height() - 0.3).abs() <= 2.0 * dt && t.velocity().abs() < 0.02,
            "settled at {} m, {} m/s",
            t.height(),
            t.velocity()
        );
        // Above its floor it only brakes to rest.
        let mut t = TerminalDescent::new(1.0, -0.5);
        for _ in 0..2000 {
            t.step_with(&p, dt, Some(0.3));
        }
        assert!((t.height() - (1.0 - 0.25 / 16.0)).abs() < 2e-3 && t.velocity().abs() < 1e-9);
    }

    #[test]
    fn profile_speed_is_capped_and_exceeded_is_strict() {
        let p = profile();
        assert!((p.speed(0.0) + 0.06).abs() < 1e-12);
        assert!((p.speed(100.0) + 2.0).abs() < 1e-12);
        assert!(!p.exceeded(0.0, -0.06));
        assert!(p.exceeded(0.0, -0.07));
    }
}
