//! The velocity check: the flown ẏ measured against the range itself, a moment later.
//!
//! The [`crate::estimation::RelativeObserver`]'s σ(ẏ) comes from its own model (white deck
//! jerk, with a whitened twin). On a random sea that model is wrong in a way its
//! innovations hardly show: the deck's jerk is mostly in the spectral tail above the
//! peak. In a campaign run (H_s 1.07 m, T_p 4.3 s) the model said σ(ẏ) = 0.016–0.07 m/s
//! while the flown ẏ was 0.07–0.14 m/s off (RMS). The check measures that error instead
//! of modelling it.
//!
//! **A local fit of the range.** Take the range samples y_k around an instant t_c, with
//! measurement times τ_k = t_k − L (L the range latency), and remove the vehicle's own
//! motion with the accelerometer: Z(τ), the double integral of the measured acceleration
//! (exact for the piecewise-constant samples the loop applies). What is left,
//! y(τ) − Z(τ) = −z_d(τ) + (a line), is the deck's motion. Over ±h it is a quadratic
//! to within the deck's jerk j, so the least-squares quadratic
//!
//! ```text
//! y_k − Z(τ_k) ≈ c0 + c1·(τ_k − t_c) + c2·(τ_k − t_c)²,   ẏ_fit(t_c) = c1 + Ż(t_c)
//! ```
//!
//! has a slope error of σ_r·√([(XᵀX)⁻¹]₁₁) from the range noise (≈ 0.007 m/s for 5 mm at
//! 50 Hz over ±0.2 s) plus at most j·h²/10 from the jerk (the quadratic's least-squares
//! fit of τ³ over ±h is 3h²τ/5; 0.02 m/s at j = 5 m/s³). A constant accelerometer bias
//! is a τ² term: the fit absorbs it. A latency enters only through L (the configured
//! one, as the observer uses it).
//!
//! **The measured error.** At t_c the flown filter's ẏ(t_c) was recorded; its difference
//! from ẏ_fit(t_c) is one sample of its error, plus the fit's own. The check keeps the
//! running mean (over [`VELOCITY_CHECK_WINDOW`]) of e² − σ²_fit, with σ²_fit from the
//! fit's own residuals (s² = RSS/(n − 3), so a noisier sensor than configured counts),
//! and reports σ_check = √ of it once [`VELOCITY_CHECK_WINDOW`] of fits are in. The
//! observer's σ(ẏ) is then the larger of its model's and this: the check can only make
//! the σ(ẏ) rules more cautious. It lags the flown estimate by h + L ≈ 0.25 s, against
//! the σ(ẏ) start rule's 2.5–3 s history.
//!
//! **Fixed memory.** A ring of [`VELOCITY_CHECK_SLOTS`] accepted samples at least
//! 2h/[`VELOCITY_CHECK_SLOTS`] apart, each with the time since the previous one and the
//! velocity and position increments of the accelerometer's integral over it (so that
//! no absolute time or position is stored, and f32 keeps its precision). A fit runs at
//! most every [`VELOCITY_CHECK_INTERVAL`] and needs [`VELOCITY_CHECK_MIN_SIDE`] samples on
//! each side of t_c; a range gap leaves fewer and skips it.

use crate::scalar::{Real, lit};

/// h: the half-width of the local fit, s.
pub const VELOCITY_CHECK_HALF_WINDOW: f64 = 0.2;
/// Slots of the ring (48: with slots at least 2h/48 ≈ 8.3 ms apart, a 100 Hz range fills
/// every slot and the ring spans 0.48 s ≥ 2h + the largest latency, 0.05 s; at 50 Hz it
/// spans 0.96 s).
pub const VELOCITY_CHECK_SLOTS: usize = 48;
/// T_e: time constant of the running mean of the squared error, s (the σ(ẏ) start rule
/// looks at 2.5–3 s).
pub const VELOCITY_CHECK_WINDOW: f64 = 2.0;
/// Smallest interval between two fits, s.
pub const VELOCITY_CHECK_INTERVAL: f64 = 0.05;
/// Samples needed on each side of t_c for a fit.
pub const VELOCITY_CHECK_MIN_SIDE: usize = 5;

#[derive(Debug, Clone, Copy, PartialEq)]
struct Slot<T> {
    /// Time since the previous slot's sample arrived, s.
    d: T,
    /// ∫a over that interval, m/s.
    dv: T,
    /// ∫∫a over that interval from its start (zero initial velocity), m.
    dz: T,
    /// The relative distance, m.
    y: T,
    /// The flown filter's ẏ when the sample arrived, m/s.
    v: T,
}

/// The velocity check (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VelocityCheck<T: Real> {
    slots: [Slot<T>; VELOCITY_CHECK_SLOTS],
    /// Index of the newest slot.
    head: usize,
    /// Slots in use.
    len: usize,
    /// The interval accumulated since the newest slot: duration, ∫a, ∫∫a.
    acc_d: T,
    acc_dv: T,
    acc_dz: T,
    since_fit: T,
    /// Running mean of e² − σ²_fit, m²/s², and the time of fits in it, s.
    err2: T,
    err_time: T,
    latency: T,
}

impl<T: Real> VelocityCheck<T> {
    /// An empty check for a range delivered `latency` s late.
    pub fn new(latency: T) -> Self {
        let z = T::zero();
        Self {
            slots: [Slot {
                d: z,
                dv: z,
                dz: z,
                y: z,
                v: z,
            }; VELOCITY_CHECK_SLOTS],
            head: 0,
            len: 0,
            acc_d: z,
            acc_dv: z,
            acc_dz: z,
            since_fit: z,
            err2: z,
            err_time: z,
            latency,
        }
    }

    /// Forgets everything.
    pub fn reset(&mut self) {
        *self = Self::new(self.latency);
    }

    /// σ_check, m/s: the measured RMS error of the flown ẏ, once
    /// [`VELOCITY_CHECK_WINDOW`] of fits are in (`None` before).
    pub fn sigma(&self) -> Option<T> {
        if self.err_time < lit(VELOCITY_CHECK_WINDOW) {
            return None;
        }
        Some(self.err2.max(T::zero()).sqrt())
    }

    /// One period `dt` with the vehicle's acceleration `accel` over it, and, when the
    /// observer accepted one, the relative distance `y` with the flown ẏ after it.
    /// Inputs are the observer's, already validated.
    pub fn step(&mut self, dt: T, accel: T, sample: Option<(T, T)>) {
        let half: T = lit(0.5);
        self.acc_dz += self.acc_dv * dt + half * accel * dt * dt;
        self.acc_dv += accel * dt;
        self.acc_d += dt;
        self.since_fit += dt;
        let Some((y, v)) = sample else {
            return;
        };
        let spacing = lit::<T>(2.0 * VELOCITY_CHECK_HALF_WINDOW) / lit(VELOCITY_CHECK_SLOTS as f64);
        if self.len > 0 && self.acc_d < spacing {
            return; // the interval keeps accumulating until the next slot
        }
        self.head = (self.head + 1) % VELOCITY_CHECK_SLOTS;
        if let Some(s) = self.slots.get_mut(self.head) {
            *s = Slot {
                d: self.acc_d,
                dv: self.acc_dv,
                dz: self.acc_dz,
                y,
                v,
            };
        }
        self.len = (self.len + 1).min(VELOCITY_CHECK_SLOTS);
        self.acc_d = T::zero();
        self.acc_dv = T::zero();
        self.acc_dz = T::zero();
        if self.since_fit >= lit(VELOCITY_CHECK_INTERVAL) {
            if let Some((e2, weight)) = self.fit() {
                self.since_fit = T::zero();
                let g = (weight / lit(VELOCITY_CHECK_WINDOW)).min(T::one());
                self.err2 = (T::one() - g) * self.err2 + g * e2;
                self.err_time += weight;
            }
        }
    }

    /// The slot `back` places before the newest (0 = the newest).
    fn slot(&self, back: usize) -> Option<&Slot<T>> {
        if back >= self.len {
            return None;
        }
        self.slots
            .get((self.head + VELOCITY_CHECK_SLOTS - back) % VELOCITY_CHECK_SLOTS)
    }

    /// One fit: (e² − σ²_fit, the time it stands for), or `None` when the samples do
    /// not cover ±h around a centre.
    fn fit(&self) -> Option<(T, T)> {
        let h: T = lit(VELOCITY_CHECK_HALF_WINDOW);
        let half: T = lit(0.5);
        // Arrival times t, accelerometer velocity V and position Z at the slots, relative
        // to the newest (t = 0, V = 0, Z = 0), walking back: the interval of slot k runs
        // from slot k+1's arrival (one further back) to slot k's. Only as far back as the
        // fit reads: to the centre, the newest slot that arrived at least L + h before
        // the newest one (so that samples measured up to h after it are in), then to the
        // first slot measured more than h before it, where the fit's loop below stops (at
        // 50 Hz about 22 of the 48 slots; walking them all was 7 % of a hover step).
        let lat = self.latency;
        let mut t = [T::zero(); VELOCITY_CHECK_SLOTS];
        let mut vel = [T::zero(); VELOCITY_CHECK_SLOTS];
        let mut pos = [T::zero(); VELOCITY_CHECK_SLOTS];
        let mut centre: Option<(usize, T)> = None;
        // Slots walked: the fit's loop reads no further (it stops at slot `walked` − 1
        // when that is short of `len`).
        let mut walked = self.len;
        for back in 0..self.len {
            if back > 0 {
                let newer = self.slot(back - 1)?;
                let (tk, vk, zk) = (*t.get(back - 1)?, *vel.get(back - 1)?, *pos.get(back - 1)?);
                let v_prev = vk - newer.dv;
                *t.get_mut(back)? = tk - newer.d;
                *vel.get_mut(back)? = v_prev;
                *pos.get_mut(back)? = zk - v_prev * newer.d - newer.dz;
            }
            let tk = *t.get(back)?;
            match centre {
                None if tk <= -(lat + h) => centre = Some((back, tk)),
                Some((_, tc)) if tk - lat - tc < -h => {
                    walked = back + 1;
                    break;
                }
                _ => {}
            }
        }
        let (c, tc) = centre?;
        // Normal equations of the quadratic in u = τ − t_c, τ = t − L.
        let (mut s0, mut s1, mut s2, mut s3, mut s4) =
            (T::zero(), T::zero(), T::zero(), T::zero(), T::zero());
        let (mut b0, mut b1, mut b2) = (T::zero(), T::zero(), T::zero());
        let (mut before, mut after) = (0usize, 0usize);
        let mut rows = [(T::zero(), T::zero()); VELOCITY_CHECK_SLOTS];
        let mut n = 0usize;
        // The residuals are taken relative to the first one in the window (the fit's c0
        // absorbs it), so that f32 sums keep millimetres on a 4 m height.
        let mut r_ref = None;
        for back in 0..walked {
            let tk = *t.get(back)?;
            let u = tk - lat - tc;
            if u > h {
                continue;
            }
            if u < -h {
                break;
            }
            let s = self.slot(back)?;
            // The mean acceleration over the slot's interval (none for the oldest slot,
            // whose interval's start is not in the ring).
            let ak = if back + 1 < self.len && s.d > T::zero() {
                s.dv / s.d
            } else {
                T::zero()
            };
            // Z at the measurement time t − L (a constant acceleration over L).
            let (vk, zk) = (*vel.get(back)?, *pos.get(back)?);
            let z_meas = zk - vk * lat + half * ak * lat * lat;
            let r_abs = s.y - z_meas;
            let r = r_abs - *r_ref.get_or_insert(r_abs);
            let u2 = u * u;
            s0 += T::one();
            s1 += u;
            s2 += u2;
            s3 += u2 * u;
            s4 += u2 * u2;
            b0 += r;
            b1 += r * u;
            b2 += r * u2;
            if let Some(row) = rows.get_mut(n) {
                *row = (u, r);
            }
            n += 1;
            if u < T::zero() {
                before += 1;
            } else {
                after += 1;
            }
        }
        if before < VELOCITY_CHECK_MIN_SIDE || after < VELOCITY_CHECK_MIN_SIDE {
            return None;
        }
        // Solve [[s0 s1 s2] [s1 s2 s3] [s2 s3 s4]]·c = b by Cramer's rule; the matrix is
        // well conditioned for samples spread over ±h with ≥ 5 on each side.
        let det = s0 * (s2 * s4 - s3 * s3) - s1 * (s1 * s4 - s3 * s2) + s2 * (s1 * s3 - s2 * s2);
        if !(crate::error::finite_above(det, T::zero())) {
            return None;
        }
        let c0 =
            (b0 * (s2 * s4 - s3 * s3) - s1 * (b1 * s4 - s3 * b2) + s2 * (b1 * s3 - s2 * b2)) / det;
        let c1 =
            (s0 * (b1 * s4 - s3 * b2) - b0 * (s1 * s4 - s3 * s2) + s2 * (s1 * b2 - b1 * s2)) / det;
        let c2 =
            (s0 * (s2 * b2 - b1 * s3) - s1 * (s1 * b2 - b1 * s2) + b0 * (s1 * s3 - s2 * s2)) / det;
        // [(XᵀX)⁻¹]₁₁ = cofactor₁₁ / det.
        let inv11 = (s0 * s4 - s2 * s2) / det;
        let mut rss = T::zero();
        for (u, r) in rows.iter().take(n) {
            let e = *r - (c0 + c1 * *u + c2 * *u * *u);
            rss += e * e;
        }
        let dof = T::from_count(n) - lit::<T>(3.0);
        let var_fit = rss / dof * inv11;
        // Ż at t_c relative to the newest slot: the velocity at the centre's arrival.
        let v_fit = c1 + *vel.get(c)?;
        let e = self.slot(c)?.v - v_fit;
        let e2 = e * e - var_fit;
        if !e2.is_finite() {
            return None;
        }
        Some((e2, lit(VELOCITY_CHECK_INTERVAL)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A deck z_d = A·sin(ωt) under a vehicle accelerating at a(t) = 0.5·sin(1.7t) from rest
    /// at 3 m, a range of `noise` (a deterministic ±noise pattern) at `rate_hz` delivered
    /// `latency` late, and a "flown" ẏ equal to the truth plus `error(t)`. Returns σ_check
    /// after `seconds`.
    fn run(
        rate_hz: f64,
        latency: f64,
        noise: f64,
        dt: f64,
        seconds: f64,
        error: impl Fn(f64) -> f64,
    ) -> Option<f64> {
        let (amp, w) = (0.3, 1.3);
        let mut check = VelocityCheck::<f64>::new(latency);
        let (mut z, mut v) = (3.0, 0.0);
        let mut next_sample = 0.0;
        let mut k = 0u64;
        let mut t = 0.0;
        while t < seconds {
            let a = 0.5 * (1.7 * t).sin();
            // The loop applies a over [t, t + dt); the sample (if any) arrives at t + dt.
            z += v * dt + 0.5 * a * dt * dt;
            v += a * dt;
            t += dt;
            let sample = if t >= next_sample {
                next_sample += 1.0 / rate_hz;
                k += 1;
                let tm = t - latency;
                // z at the measurement time (exact for the piecewise-constant a is not
                // needed: latency ≤ 50 ms, a ≤ 0.5 m/s²)
                let z_meas = z - v * latency + 0.5 * a * latency * latency;
                let n = if k % 2 == 0 { noise } else { -noise };
                let y = z_meas - amp * (w * tm).sin() + n;
                let ydot = v - amp * w * (w * t).cos();
                Some((y, ydot + error(t)))
            } else {
                None
            };
            check.step(dt, a, sample);
        }
        check.sigma()
    }

    #[test]
    fn an_exact_flown_velocity_reads_as_small() {
        // Noise-free range: the fit's error is the deck's and the vehicle's jerk,
        // j·h²/10 ≤ (0.3·1.3³ + 0.5·1.7)·0.004 ≈ 0.005 m/s.
        let s = run(100.0, 0.0, 0.0, 0.01, 10.0, |_| 0.0).unwrap();
        assert!(s < 0.006, "{s}");
    }

    #[test]
    fn a_flown_velocity_off_by_a_tenth_reads_as_a_tenth() {
        // 5 mm range noise, a 34 ms latency, a 58 Hz loop with a 100 Hz range (what the
        // loop receives is every sample at most once), an error of 0.1 m/s RMS that
        // alternates slowly (a lag, not an offset): σ_check within 15 % of it (the fit's
        // own error is removed with its variance; the running mean over 2 s of a
        // sinusoidal e² holds ±10 %).
        for (rate, lat, dt) in [
            (100.0, 0.0, 0.01),
            (100.0, 0.034, 1.0 / 58.0),
            (50.0, 0.05, 0.002),
        ] {
            let s = run(rate, lat, 0.005, dt, 20.0, |t| {
                0.1 * 2f64.sqrt() * (0.9 * t).sin()
            })
            .unwrap();
            assert!(
                (s - 0.1).abs() < 0.015,
                "rate {rate} latency {lat} dt {dt}: {s}"
            );
        }
    }

    #[test]
    fn nothing_is_reported_before_a_window_of_fits() {
        assert!(run(100.0, 0.0, 0.005, 0.01, 1.0, |_| 0.1).is_none());
    }
}
