//! The range latency measured in flight: the delay of the relative distance against the
//! accelerometer, from the vehicle's own motion.
//!
//! Why it is needed: every estimator dates a range sample `range_latency` before its
//! arrival. A sensor that is later than configured (the default is 0, a vision or lidar
//! range is 20–50 ms late) puts the deck where it was, and the landing meets it early: over
//! the campaign's seas a 45 ms range flown as current touched down at up to 1.09 m/s
//! (32 hard of 276 runs inside the envelope). The paper assumes a current measurement.
//!
//! How: the deck's heave cannot tell a delay from a phase (both are the same shift of an
//! unknown signal); only the vehicle's own motion can, because the accelerometer sees it
//! at once and the range sees it L later. So the hover adds a small known vertical
//! *dither*, an acceleration a_d·cos(ω_d t) at [`DITHER_HZ`] (position amplitude
//! a_d/ω_d²: 23 mm at the default 2 m/s²), above a ship's heave band (a hull's heave
//! response falls off well below 1 Hz; the simulator's seas end at 4·f_p, 1 Hz for the
//! steepest), and demodulates both signals at ω_d (a lock-in):
//!
//! - over blocks of [`BLOCK_TIME`], a least-squares fit of a polynomial of degree 16 in
//!   the time (Legendre polynomials, well conditioned in f32) plus cos ω_d t and sin ω_d t
//!   to each stream, weighted by a Blackman–Harris window: the polynomial takes the height
//!   and the deck's heave out, the window's −92 dB side lobes the rest, and dropouts only
//!   remove rows;
//! - the vehicle's displacement phasor is Z = −A/ω_d² (A the acceleration's), the range's
//!   is R = Z·e^(−iω_d L) (y = z − z_d, and z_d has nothing at ω_d), so each block gives
//!   L_b = −arg(R·Z̄)/ω_d;
//! - the estimate is the mean of the blocks' L_b, its σ their scatter over √n (an honest
//!   σ: whatever else is at ω_d — deck, vibration, range noise — shows in it).
//!
//! The accelerometer sample of step k is the mean over the step that ends at t_k (how the
//! estimators integrate it), so it is dated t_k − dt/2; a range sample is dated at its
//! arrival, t_k. With 5 mm range noise at 100 Hz and a_d = 2 m/s² (23 mm), four blocks
//! (24 s) give σ(L̂) ≈ 1.2 ms (the default scenario: 2.2 ± 1.2 ms); a 1 cm range at 50 Hz,
//! about 2.8 times that.
//!
//! The error the landing tolerates was measured: over 200 seas at 40 ms latency, flying
//! 30, 40 or 50 ms gave 0 hard contacts, flying 20 ms gave 3
//! (`quadland sweep -n 200 --set 'sweep.latency=[0.04,0.04]' --set sweep.latency_known=false
//! --set lander.estimator.range_latency=…`): see [`crate::supervisor::LATENCY_TOLERANCE`].

use crate::scalar::{Real, lit};
use nalgebra::{SMatrix, SVector};

/// Dither frequency, Hz: 1.5 Hz is above every deck band the loop lands on (periods of
/// 4–15 s, energy up to ≈ 1 Hz in the steepest) and low enough that 1 m/s² moves the
/// vehicle 11 mm, twice the range noise.
pub const DITHER_HZ: f64 = 1.5;
/// Length of one demodulation block, s: nine dither periods (the dither's position and
/// velocity are zero at its ends), and long enough that the window's main lobe (±4 bins,
/// ±0.67 Hz) ends above 0.83 Hz, so a steep sea's energy up to ≈ 1 Hz falls on its side
/// lobes (−92 dB). Shorter blocks let a T_p = 4 s sea through: ±6 ms per block at 4 s.
pub const BLOCK_TIME: f64 = 6.0;
/// Blocks before the estimate is reported (24 s): the scatter of fewer says little.
pub const MIN_BLOCKS: u32 = 4;
/// A block needs this many range samples (a burst of dropouts leaves too few).
pub const MIN_RANGE_SAMPLES: u32 = 30;
/// Degree of the block fit's polynomial in time (Legendre P0…P16): over 6 s it follows a
/// steep sea's heave (T_p = 4 s, 1.5 periods) to a fraction of a millimetre, and stays
/// clear of the dither's 18 half-periods. A lower degree leaves the deck in the residual,
/// and a range dropout turns that into a phase error of the dither: over H_s = 1.5 m,
/// T_p = 4 s with bursts of lost samples the blocks scattered by ±19 ms at degree 8,
/// ±8 ms at 14 and ±4.5 ms at 16 (a quartic: ±70 ms and more).
const DEGREE: usize = 16;
/// Regressors of the block fit: the polynomial, cos, sin.
const NREG: usize = DEGREE + 3;
/// The normal matrix's upper triangle, packed row by row.
const NTRI: usize = NREG * (NREG + 1) / 2;

/// The latency estimate: mean L̂ and its standard error, s, over `blocks` blocks.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct LatencyEstimate<T> {
    /// L̂, s: how much later the range sees the vehicle's motion than the accelerometer.
    pub latency: T,
    /// σ(L̂), s (the blocks' scatter over √n).
    pub sigma: T,
    /// Blocks averaged.
    pub blocks: u32,
}

/// Weighted least-squares sums for one stream over one block. The first sample is
/// subtracted from every sample (`x0`): a range of metres around a dither of millimetres
/// would otherwise cost f32 its digits.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Fit<T: Real> {
    /// Σ w·φφᵀ, upper triangle packed ([`NTRI`] of the NREG² entries).
    m: [T; NTRI],
    b: SVector<T, NREG>,
    x0: Option<T>,
    n: u32,
}

impl<T: Real> Fit<T> {
    #[inline(always)]
    fn new() -> Self {
        Self {
            m: [T::zero(); NTRI],
            b: SVector::zeros(),
            x0: None,
            n: 0,
        }
    }

    fn push(&mut self, w: T, phi: &SVector<T, NREG>, x: T) {
        let x0 = *self.x0.get_or_insert(x);
        // Row i of the packed triangle is m[off..off + NREG − i] against φ[i..]: one
        // zipped slice pair per row, which the compiler vectorises (an element-wise iterator
        // with a bound check per entry cost 27 instructions an entry, 42 % of a hover step).
        let phis = phi.as_slice();
        let mut rest: &mut [T] = &mut self.m;
        for (i, &pi) in phis.iter().enumerate() {
            let wi = w * pi;
            let tail = phis.get(i..).unwrap_or(&[]);
            let Some((row, next)) = core::mem::take(&mut rest).split_at_mut_checked(tail.len())
            else {
                break;
            };
            for (m, &pj) in row.iter_mut().zip(tail) {
                *m += wi * pj;
            }
            rest = next;
        }
        self.b += phi * (w * (x - x0));
        self.n += 1;
    }

    /// The (cos, sin) coefficients, as the complex amplitude c − i·s; `None` when the
    /// normal equations are not positive definite (too few or badly placed samples).
    fn phasor(&self) -> Option<(T, T)> {
        let mut full = SMatrix::<T, NREG, NREG>::zeros();
        let mut m = self.m.iter();
        for i in 0..NREG {
            for j in i..NREG {
                let v = m.next().copied().unwrap_or(T::zero());
                if let Some(e) = full.get_mut((i, j)) {
                    *e = v;
                }
                if let Some(e) = full.get_mut((j, i)) {
                    *e = v;
                }
            }
        }
        let x = full.cholesky()?.solve(&self.b);
        let (c, s) = (*x.get(NREG - 2)?, *x.get(NREG - 1)?);
        x.iter().all(|v| v.is_finite()).then_some((c, -s))
    }
}

/// The in-flight range-latency estimator (see the module docs). Fixed size, no heap.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LatencyEstimator<T: Real> {
    /// Time since the dither started (its phase reference), s.
    t: T,
    /// Time into the current block, s.
    in_block: T,
    accel: Fit<T>,
    range: Fit<T>,
    /// Welford's running mean and sum of squared deviations of the blocks' L_b.
    n: u32,
    mean: T,
    m2: T,
}

impl<T: Real> Default for LatencyEstimator<T> {
    fn default() -> Self {
        Self::new()
    }
}

impl<T: Real> LatencyEstimator<T> {
    /// No blocks yet.
    #[inline(always)]
    pub fn new() -> Self {
        Self {
            t: T::zero(),
            in_block: T::zero(),
            accel: Fit::new(),
            range: Fit::new(),
            n: 0,
            mean: T::zero(),
            m2: T::zero(),
        }
    }

    /// ω_d, rad/s.
    pub fn omega() -> T {
        T::two_pi() * lit(DITHER_HZ)
    }

    /// The dither to add to the hover's reference now: acceleration a_d·cos(ω_d t), its
    /// velocity a_d/ω·sin and position a_d/ω²·(1 − cos), m/s², m/s, m. Position and
    /// velocity are 0 where it starts (t = 0, after [`LatencyEstimator::pause`]) and at
    /// every block's end (whole periods), where it stops once the latency is measured:
    /// the reference stays continuous.
    pub fn dither(&self, amplitude: T) -> (T, T, T) {
        let w = Self::omega();
        let (s, c) = (w * self.t).sincos();
        (
            amplitude * c,
            amplitude / w * s,
            amplitude / (w * w) * (T::one() - c),
        )
    }

    /// The estimate, once [`MIN_BLOCKS`] blocks are in.
    pub fn estimate(&self) -> Option<LatencyEstimate<T>> {
        if self.n < MIN_BLOCKS {
            return None;
        }
        let n: T = lit(f64::from(self.n));
        let var = self.m2 / (n - T::one());
        Some(LatencyEstimate {
            latency: self.mean,
            sigma: (var / n).sqrt(),
            blocks: self.n,
        })
    }

    /// Drops the block in progress (the dither stopped: a landing, a climb) and restarts
    /// the dither's phase. The blocks already averaged stay: the latency is the sensor's,
    /// not the mode's.
    ///
    /// Paused already (no sample since: every [`LatencyEstimator::step`] adds its dt > 0
    /// to `in_block`, which only this resets), it changes nothing and writes nothing: the
    /// supervisor pauses at every step it does not dither, and clearing the two fits each
    /// time cost two `memset`s a step.
    pub fn pause(&mut self) {
        if self.in_block == T::zero() && self.t == T::zero() {
            return;
        }
        self.t = T::zero();
        self.in_block = T::zero();
        self.accel = Fit::new();
        self.range = Fit::new();
    }

    /// Forgets everything.
    pub fn reset(&mut self) {
        *self = Self::new();
    }

    /// One control period of `dt` while dithering: `accel` the measured vertical
    /// acceleration (the mean over the period that ends now), `y` the relative distance
    /// that arrived now, if any. Inputs are the supervisor's, already validated; a
    /// non-finite one is ignored. Returns `true` when a block closed.
    pub fn step(&mut self, dt: T, accel: T, y: Option<T>) -> bool {
        if !(crate::error::finite_above(dt, T::zero()) && accel.is_finite()) {
            return false;
        }
        let half: T = lit(0.5);
        let t_end = self.t + dt;
        let block: T = lit(BLOCK_TIME);
        // The accelerometer's sample is dated at the middle of its period.
        let ta = self.in_block + dt * half;
        let phi_a = Self::regressors(ta, self.t + dt * half, block);
        self.accel.push(Self::window(ta, block), &phi_a, accel);
        self.in_block += dt;
        self.t = t_end;
        if let Some(y) = y.filter(|y| y.is_finite()) {
            let phi_r = Self::regressors(self.in_block, self.t, block);
            self.range
                .push(Self::window(self.in_block, block), &phi_r, y);
        }
        if self.in_block < block - dt * lit(1e-3) {
            return false;
        }
        let closed = self.close_block();
        self.pause();
        closed
    }

    /// [P0(x) … P16(x), cos ω t, sin ω t] with x = 2τ/T − 1 (τ the time into the block),
    /// by Bonnet's recurrence P_k = ((2k−1)/k)·x·P_{k−1} − ((k−1)/k)·P_{k−2}. The
    /// reciprocal 1/k does not depend on the recurrence: a division per degree inside it
    /// made the dependent chain 15 divisions long. The counts are converted with
    /// [`Real::from_count`]: an `f64` table converted to `f32` at run time would be a
    /// software routine per coefficient on an FPU without doubles (the Cortex-M4F).
    fn regressors(tau: T, t: T, block: T) -> SVector<T, NREG> {
        let x = lit::<T>(2.0) * tau / block - T::one();
        let (s, c) = (Self::omega() * t).sincos();
        let (mut p_prev, mut p) = (T::one(), x);
        SVector::<T, NREG>::from_fn(|k, _| match k {
            0 => T::one(),
            1 => x,
            k if k <= DEGREE => {
                let kf = T::from_count(k);
                let inv = T::one() / kf;
                let next = (kf + kf - T::one()) * inv * x * p - (kf - T::one()) * inv * p_prev;
                (p_prev, p) = (p, next);
                next
            }
            k if k == NREG - 2 => c,
            _ => s,
        })
    }

    /// The 4-term Blackman–Harris weight at τ/T, cos 2p and cos 3p from cos p by the
    /// Chebyshev identities (2c² − 1, (4c² − 3)·c): one cosine a sample, not three.
    fn window(tau: T, block: T) -> T {
        let c = (T::two_pi() * tau / block).cosine();
        let c2 = c * c;
        let cos2 = c2 + c2 - T::one();
        let cos3 = (lit::<T>(4.0) * c2 - lit::<T>(3.0)) * c;
        lit::<T>(0.35875) - lit::<T>(0.48829) * c + lit::<T>(0.14128) * cos2
            - lit::<T>(0.01168) * cos3
    }

    fn close_block(&mut self) -> bool {
        if self.range.n < MIN_RANGE_SAMPLES {
            return false;
        }
        let (Some((ar, ai)), Some((rr, ri))) = (self.accel.phasor(), self.range.phasor()) else {
            return false;
        };
        let w = Self::omega();
        // Z = −A/ω²; R·Z̄.
        let k = -T::one() / (w * w);
        let (zr, zi) = (ar * k, ai * k);
        let (cr, ci) = (rr * zr + ri * zi, ri * zr - rr * zi);
        let p = zr * zr + zi * zi;
        // The range must see the vehicle's motion at about its size: a gain far from 1
        // is a block whose phase means nothing (the dither drowned, a deck at ω_d).
        let gain = (cr * cr + ci * ci).sqrt() / p;
        if !(p > T::zero() && gain > lit(0.5) && gain < lit(2.0)) {
            return false;
        }
        let l = -ci.atan2(cr) / w;
        self.n += 1;
        let d = l - self.mean;
        self.mean += d / lit(f64::from(self.n));
        self.m2 += d * (l - self.mean);
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A vehicle dithered at a_d, a deck of 1 m at 0.1 Hz, the range delayed by `l` and
    /// sampled every `every` steps; exact signals (no noise).
    fn fly(l: f64, dt: f64, every: usize, secs: f64) -> LatencyEstimate<f64> {
        let mut e = LatencyEstimator::<f64>::new();
        let w = LatencyEstimator::<f64>::omega();
        let a_d = 1.5;
        let z = |t: f64| -a_d / (w * w) * (w * t).sin();
        let deck = |t: f64| (std::f64::consts::TAU * 0.1 * t).sin();
        let steps = (secs / dt) as usize;
        for k in 0..steps {
            let t = (k + 1) as f64 * dt;
            // The mean acceleration over the step: (ż(t) − ż(t − dt))/dt.
            let zd = |t: f64| -a_d / w * (w * t).cos();
            let a = (zd(t) - zd(t - dt)) / dt;
            let y = (k % every == 0).then(|| 2.0 + z(t - l) - deck(t - l));
            e.step(dt, a, y);
        }
        e.estimate().expect("enough blocks")
    }

    #[test]
    fn the_regressors_are_legendre_polynomials_and_the_window_is_blackman_harris() {
        // Against the defining forms: P_k(1) = 1, P_k(−1) = (−1)^k, P2 = (3x² − 1)/2,
        // P3 = (5x³ − 3x)/2, and against the three-division recurrence at every degree;
        // the window against its three cosines. Both to rounding (16 recurrence steps of
        // values ≤ 1: 1e-13 is 450 ε).
        let block = BLOCK_TIME;
        for &x0 in &[-1.0, -0.73, -0.2, 0.0, 0.31, 0.9, 1.0] {
            let tau = (x0 + 1.0) * block / 2.0;
            let phi = LatencyEstimator::<f64>::regressors(tau, 0.0, block);
            // The x the regressors use (τ → x rounds).
            let x = phi[1];
            assert!((x - x0).abs() < 1e-15);
            let (mut pm, mut p) = (1.0, x);
            for k in 2..=DEGREE {
                let n = (k - 1) as f64;
                (pm, p) = (p, ((2.0 * n + 1.0) * x * p - n * pm) / (n + 1.0));
                assert!((phi[k] - p).abs() < 1e-13, "P{k}({x}): {} vs {p}", phi[k]);
            }
            assert!((phi[2] - (3.0 * x * x - 1.0) / 2.0).abs() < 1e-15);
            assert!((phi[3] - (5.0 * x * x * x - 3.0 * x) / 2.0).abs() < 1e-15);
            let p = std::f64::consts::TAU * tau / block;
            let w =
                0.35875 - 0.48829 * p.cos() + 0.14128 * (2.0 * p).cos() - 0.01168 * (3.0 * p).cos();
            assert!((LatencyEstimator::<f64>::window(tau, block) - w).abs() < 1e-15);
        }
        let ends = LatencyEstimator::<f64>::regressors(block, 0.0, block);
        let starts = LatencyEstimator::<f64>::regressors(0.0, 0.0, block);
        for k in 0..=DEGREE {
            assert!((ends[k] - 1.0).abs() < 1e-13);
            assert!((starts[k] - if k % 2 == 0 { 1.0 } else { -1.0 }).abs() < 1e-13);
        }
    }

    #[test]
    fn measures_the_delay_of_the_range_against_the_accelerometer() {
        // Noise-free signals: the error is the slow deck's leakage through the quadratic
        // and the window, well under a millisecond (the tolerance the landing needs is 10).
        for &(l, dt, every) in &[(0.0, 0.01, 1), (0.045, 0.002, 5), (0.02, 0.02, 1)] {
            let est = fly(l, dt, every, 30.0);
            assert!(
                (est.latency - l).abs() < 5e-4,
                "L = {l}, dt = {dt}: measured {}",
                est.latency
            );
            assert!(est.blocks >= MIN_BLOCKS);
        }
    }

    /// The firmware's f32: the same flight, the signals rounded to f32. Its error is the
    /// fit's rounding, still well under the 10 ms the landing needs.
    #[test]
    fn measures_the_delay_in_f32() {
        let mut e = LatencyEstimator::<f32>::new();
        let w = LatencyEstimator::<f64>::omega();
        let (l, dt, a_d) = (0.03, 0.004, 1.5);
        // The dither's velocity, a_d/ω·sin ωt, of the position a_d/ω²·(1 − cos ωt).
        let v = |t: f64| a_d / w * (w * t).sin();
        for k in 0..(30.0 / dt) as usize {
            let t = (k + 1) as f64 * dt;
            let a = (v(t) - v(t - dt)) / dt;
            let z = a_d / (w * w) * (1.0 - (w * (t - l)).cos());
            let y = 3.0 + z - 0.5 * (0.8 * (t - l)).sin();
            e.step(dt as f32, a as f32, (k % 3 == 0).then_some(y as f32));
        }
        let est = e.estimate().expect("enough blocks");
        assert!((f64::from(est.latency) - l).abs() < 2e-3, "{est:?}");
    }

    #[test]
    fn reports_nothing_before_enough_blocks_and_ignores_bad_input() {
        let mut e = LatencyEstimator::<f32>::new();
        for _ in 0..2000 {
            e.step(0.01, 0.1, Some(2.0));
        }
        assert!(e.estimate().is_none());
        let before = e;
        e.step(f32::NAN, 0.1, Some(2.0));
        e.step(0.01, f32::INFINITY, Some(2.0));
        e.step(-0.01, 0.1, None);
        assert_eq!(e, before);
    }

    /// A pause drops the block in progress, and a pause with nothing pushed since (the
    /// early return) leaves the state exactly as a full clear would.
    #[test]
    fn a_pause_clears_the_block_and_a_second_one_changes_nothing() {
        let mut e = LatencyEstimator::<f64>::new();
        let w = LatencyEstimator::<f64>::omega();
        // 12.5 blocks of dither: blocks closed and averaged, one half-done.
        for k in 0..(12.5 * BLOCK_TIME / 0.01) as usize {
            let t = (k + 1) as f64 * 0.01;
            e.step(0.01, (w * t).cos(), Some(2.0 + 0.1 * (w * t).sin()));
        }
        assert!(e.in_block > 0.0 && e.accel != Fit::new());
        e.pause();
        let cleared = LatencyEstimator {
            t: 0.0,
            in_block: 0.0,
            accel: Fit::new(),
            range: Fit::new(),
            ..e
        };
        assert_eq!(e, cleared);
        e.pause();
        assert_eq!(e, cleared);
    }

    #[test]
    fn a_range_that_does_not_see_the_dither_gives_no_estimate() {
        // The range is the deck alone: every block's gain is ≈ 0 and is refused.
        let mut e = LatencyEstimator::<f64>::new();
        let w = LatencyEstimator::<f64>::omega();
        for k in 0..4000 {
            let t = (k + 1) as f64 * 0.01;
            let a = (w * t).sin();
            e.step(0.01, a, Some(2.0 + (0.6 * t).sin()));
        }
        assert!(e.estimate().is_none());
    }
}
