//! The solver of the time-optimal landing (§IV): the switching function S and t_s of the
//! test trajectory (eqs. 16, 17), the impact instant, the Ω1/Ω2→Ω3 switching instant, and
//! the exact phase logic of eq. (15) over a step or until touchdown (see the stage docs,
//! [`crate::reference`]).
//!
//! A [`Solver`] is the set of limits one solve runs with: the configuration's, with a_max
//! replaced by the deceleration in use (the planning deceleration (1 − r)·a_max, or, in Ω3
//! with a reserve, the re-solved one). Every search goes through
//! [`safe_newton`](super::root::safe_newton).

use super::root::{Ends, Outcome, Search, fmax, fmin, safe_newton};
use crate::error::{InputError, check_input};
use crate::estimation::PlatformState;
use crate::reference::{GeneratorConfig, GeneratorError, InfeasibleReason, Phase, Plan};
use crate::scalar::{Real, lit};

/// Iteration cap of the t_s solver (eq. 17), of the impact instant and of the reserve's
/// deceleration. Safeguarded Newton converges in a handful; pure bisection would need ≤ 60
/// in `f64`.
const MAX_TS_ITER: usize = 64;
/// Iteration cap of the Ω1/Ω2→Ω3 switching-instant solver.
const MAX_SWITCH_ITER: usize = 96;
/// Evaluations of S when marching an Ω1/Ω2 segment (the floor step seg/256 needs ≤ 257).
const MAX_MARCH: usize = 260;
/// Phase segments per call (Ω1, Ω2, Ω3, touchdown need at most 4).
const MAX_SEGMENTS: usize = 8;

/// The limits of one solve: a [`GeneratorConfig`] whose `a_max` is the Ω3 deceleration in
/// use (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Solver<T> {
    lim: GeneratorConfig<T>,
}

/// Outcome of running the phase logic over a horizon.
pub(crate) struct Advance<T> {
    pub z: T,
    pub v: T,
    pub phase: Phase,
    pub accel_end: Option<T>,
    pub decel_start: Option<T>,
    /// (time from the start of the horizon, gap, relative velocity).
    pub touchdown: Option<(T, T, T)>,
}

/// An Ω1/Ω2 segment: constant absolute acceleration `a` from (z, v) at `t0` seconds after
/// the platform estimate `p0`.
#[derive(Clone, Copy)]
struct Segment<'a, T> {
    z: T,
    v: T,
    a: T,
    p0: &'a PlatformState<T>,
    t0: T,
}

/// Constant-acceleration kinematics: (z, ż) after τ from (z, v) at acceleration a.
#[inline]
fn kin<T: Real>(z: T, v: T, a: T, tau: T) -> (T, T) {
    let half: T = lit(0.5);
    (z + (v + half * a * tau) * tau, v + a * tau)
}

/// The platform `tau` seconds after `p`: [`PlatformState::advanced`], or `p` itself over a
/// still deck (`still` = [`PlatformState::is_still`] of `p`, tested once by the caller), where
/// the rotation is the identity and its `sin_cos` is the larger part of a still-deck plan.
#[inline]
fn ahead<T: Real>(p: &PlatformState<T>, still: bool, tau: T) -> PlatformState<T> {
    if still { *p } else { p.advanced(tau) }
}

/// Rejects a NaN/Inf platform estimate (an input error, before any solve).
pub(crate) fn check_platform_input<T: Real>(p: &PlatformState<T>) -> Result<(), InputError> {
    check_input("platform.s", p.s)?;
    check_input("platform.c", p.c)?;
    check_input("platform.omega", p.omega)
}

impl<T: Real> Solver<T> {
    /// The limits the landing is planned with: a_max reduced to (1 − r)·a_max.
    /// (Out of line with the `small-code` feature: see the crate's feature flags.)
    #[cfg_attr(feature = "small-code", inline(never))]
    pub(crate) fn planning(config: &GeneratorConfig<T>) -> Self {
        Self {
            lim: GeneratorConfig {
                a_max: config.a_max * (T::one() - config.decel_reserve),
                ..*config
            },
        }
    }

    /// The same limits with the Ω3 deceleration `a`.
    fn with_decel(&self, a: T) -> Self {
        Self {
            lim: GeneratorConfig {
                a_max: a,
                ..self.lim
            },
        }
    }

    /// The Ω3 deceleration in use, m/s².
    pub(crate) fn decel(&self) -> T {
        self.lim.a_max
    }

    /// The limits for one step from (z, v) in `phase` over the platform `p`: the planning
    /// limits, except in Ω3 with a reserve (or when `force`d: an estimate change has left
    /// S ≤ 0 at the start of the step outside Ω3), where a_max is the deceleration a3 ∈
    /// [(1 − r)·a_plan, a_max] that makes S = 0 (eqs. 16, 17) for the current estimate. S is
    /// increasing in the deceleration a (envelope theorem: dS/da = ½·t_s² ≥ 0), so a3 is the
    /// root of S(a) on that bracket, warm-started from `hint` (the last step's deceleration:
    /// estimate changes between steps are small, so one or two evaluations usually suffice).
    /// The bracket is only presumed: S(a_max) < 0 means not even a_max stops above the
    /// platform (the step uses a_max and the impact rule of `max_touchdown_speed` decides);
    /// S(lower end) > 0 means a gap even at the softest deceleration (the step uses the
    /// planning limits and the Ω3 hysteresis decides whether to leave Ω3).
    // The negated comparison sends NaN to the safe branch on purpose.
    #[allow(clippy::neg_cmp_op_on_partial_ord)]
    pub(crate) fn for_step(
        config: &GeneratorConfig<T>,
        z: T,
        v: T,
        phase: Phase,
        p: &PlatformState<T>,
        hint: T,
        force: bool,
    ) -> Self {
        let plan = Self::planning(config);
        if config.decel_reserve <= T::zero() || !p.is_finite() {
            return plan;
        }
        if phase != Phase::Decelerate && !force {
            return plan;
        }
        let floor_acc = config.accel_margin * p.peak_acceleration();
        let lo = fmax(
            plan.lim.a_max * (T::one() - config.decel_reserve),
            floor_acc * lit(1.0001),
        );
        let hi = config.a_max;
        if !(lo < hi) {
            return plan;
        }
        let search = Search {
            lo,
            hi,
            start: fmin(fmax(hint, lo), hi),
            ends: Ends::Presumed,
            // Converged to rounding: |S(a3)| at the rounding floor, which `resolve` treats as
            // zero (a residual S < 0 beyond it would go through the impact rule).
            f_tol: Self::floor(z, p),
            x_tol_abs: lit::<T>(4.0) * T::default_epsilon() * hi,
            x_tol_rel: T::zero(),
            max_iter: MAX_TS_ITER,
        };
        let root = safe_newton(&search, |a| {
            let (ts, sa) = plan.with_decel(a).switching_search(z, v, p);
            (sa, lit::<T>(0.5) * ts * ts)
        });
        match root.outcome {
            Outcome::NonFinite | Outcome::BelowBracket => plan,
            Outcome::AboveBracket => plan.with_decel(hi),
            Outcome::Converged | Outcome::Settled | Outcome::Exhausted => plan.with_decel(root.x),
        }
    }

    /// The effective position tolerance at (z, platform): `touchdown_tolerance` raised to a
    /// rounding floor.
    fn tol(&self, z: T, p: &PlatformState<T>) -> T {
        fmax(self.lim.touchdown_tolerance, Self::floor(z, p))
    }

    /// The rounding floor 64·ε·(|z| + |ẑ_d| + A + 1 m): gaps below it are rounding.
    fn floor(z: T, p: &PlatformState<T>) -> T {
        lit::<T>(64.0) * T::default_epsilon() * (z.abs() + p.zd().abs() + p.amplitude() + T::one())
    }

    /// When S < 0 (an estimate change left the UAV unable to stop above the predicted
    /// platform): the first instant τ_c ∈ [0, t_s] at which the full-deceleration test
    /// trajectory of eq. (16) reaches z_a = 0, and ż_a there (≤ 0, the impact speed). z'_a
    /// is convex and decreasing on [0, t_s] (z'_a(0) > 0 > z'_a(t_s) = S), so the root is
    /// unique and bracketed.
    fn impact(&self, z: T, v: T, p: &PlatformState<T>, ts: T) -> (T, T) {
        let half: T = lit(0.5);
        let a = self.lim.a_max;
        let gap = |tau: T| z + (v + half * a * tau) * tau - p.advanced(tau).zd();
        let rel_v = |tau: T| v + a * tau - p.advanced(tau).zd_dot();
        if gap(T::zero()) <= T::zero() {
            return (T::zero(), rel_v(T::zero()));
        }
        let search = Search {
            lo: T::zero(),
            hi: ts,
            start: T::zero(),
            ends: Ends::Verified,
            f_tol: T::zero(),
            x_tol_abs: lit::<T>(2.0) * T::default_epsilon() * ts,
            x_tol_rel: T::zero(),
            max_iter: MAX_TS_ITER,
        };
        // Searched as the increasing −z'_a, with derivative −ż'_a.
        let root = safe_newton(&search, |tau| (-gap(tau), -rel_v(tau)));
        (root.x, rel_v(root.x))
    }

    /// The touchdown instant of the full-deceleration arc from (z, v) (Ω3) and the
    /// relative velocity ż_a there: t_s (eq. 17) when S ≥ −floor, else the impact instant.
    fn touchdown_of(&self, z: T, v: T, p: &PlatformState<T>) -> (T, T) {
        let (ts, s) = self.switching(z, v, p);
        if s >= -Self::floor(z, p) {
            (
                ts,
                v + self.lim.a_max * ts - ahead(p, p.is_still(), ts).zd_dot(),
            )
        } else {
            self.impact(z, v, p, ts)
        }
    }

    /// The switching function of §IV: (t_s, S = z'_a(t_s)) of the full-deceleration test
    /// trajectory (eq. 16) from (z, v) with the platform `p` now. t_s is the root of
    /// ż'_a(τ) = 0 (eq. 17), increasing in τ, on the bracket [0, −ż_a/(a_max − A·ω²)] (see
    /// the stage docs), started from the local estimate −ż_a/(a_max − z̈̂_d). Requires
    /// a_max > A·ω² (checked by [`GeneratorConfig::check_platform`]). A non-finite
    /// evaluation gives a non-finite S, which every caller refuses.
    ///
    /// Over a still deck ([`PlatformState::is_still`]) ż'_a is linear and t_s = −ż_a/a_max in
    /// closed form; the test for it is made here, once a step, and not in the searches that
    /// evaluate S many times along a moving deck ([`Self::switching_search`]).
    pub(crate) fn switching(&self, z: T, v: T, p: &PlatformState<T>) -> (T, T) {
        if p.is_still() {
            let va = v - p.zd_dot();
            if va >= T::zero() {
                return (T::zero(), z - p.zd());
            }
            let a = self.lim.a_max;
            let tau = -va / a;
            (tau, z + (v + lit::<T>(0.5) * a * tau) * tau - p.zd())
        } else {
            self.switching_search(z, v, p)
        }
    }

    /// [`Self::switching`] by the search, for any deck.
    pub(crate) fn switching_search(&self, z: T, v: T, p: &PlatformState<T>) -> (T, T) {
        let a = self.lim.a_max;
        let za = z - p.zd();
        let va = v - p.zd_dot();
        if va >= T::zero() {
            return (T::zero(), za);
        }
        let d_min = a - p.peak_acceleration();
        let hi = -va / d_min;
        let search = Search {
            lo: T::zero(),
            hi,
            start: fmin(-va / (a - p.zd_ddot()), hi),
            ends: Ends::Verified,
            f_tol: T::zero(),
            x_tol_abs: T::zero(),
            x_tol_rel: lit::<T>(2.0) * T::default_epsilon(),
            max_iter: MAX_TS_ITER,
        };
        let root = safe_newton(&search, |tau| {
            let q = p.advanced(tau);
            (v + a * tau - q.zd_dot(), a - q.zd_ddot())
        });
        if root.outcome == Outcome::NonFinite {
            return (root.x, lit(f64::NAN));
        }
        let tau = root.x;
        let half: T = lit(0.5);
        let s = z + (v + half * a * tau) * tau - p.advanced(tau).zd();
        (tau, s)
    }

    /// The instant in [0, seg] where S reaches 0 along the segment `sg` (Ω1 or Ω2).
    /// S(0) = `s_lo` > 0 ≥ S(seg) = `s_hi` on entry; S is decreasing
    /// (dS/dt = (a − a_max)·t_s, eqs. 16–17), so −S is searched from the secant point.
    /// Returns the point of smallest |S| among the ends and the evaluated points (an S
    /// evaluation is a t_s solve; the best of them is what the phase switch needs).
    fn switch_instant(&self, sg: &Segment<'_, T>, seg: T, s_lo: T, s_hi: T) -> T {
        let (end, end_s) = if s_lo < -s_hi {
            (T::zero(), s_lo)
        } else {
            (seg, -s_hi)
        };
        let half: T = lit(0.5);
        let denom = s_lo - s_hi;
        let mut start = if denom > T::zero() {
            seg * s_lo / denom
        } else {
            half * seg
        };
        if !(start > T::zero() && start < seg) {
            start = half * seg;
        }
        let search = Search {
            lo: T::zero(),
            hi: seg,
            start,
            ends: Ends::Verified,
            // |S| at the rounding floor is the switch: S itself is computed no better (it
            // is quantised in ulps of z), and `resolve` treats it as zero. Asked for an
            // exact zero, the search can bisect among points that are all at the floor
            // (15 evaluations, each a t_s solve, where 2 suffice).
            f_tol: Self::floor(sg.z, sg.p0),
            x_tol_abs: lit::<T>(2.0) * T::default_epsilon() * seg,
            x_tol_rel: T::zero(),
            max_iter: MAX_SWITCH_ITER,
        };
        let a_max = self.lim.a_max;
        let root = safe_newton(&search, |x| {
            let (ts, s) = self.switching_along(sg, x);
            (-s, (a_max - sg.a) * ts)
        });
        match root.best {
            Some((x, s)) if s < end_s => x,
            _ => end,
        }
    }

    /// (t_s, S) at offset x along the segment `sg`.
    fn switching_along(&self, sg: &Segment<'_, T>, x: T) -> (T, T) {
        let (zx, vx) = kin(sg.z, sg.v, sg.a, x);
        self.switching_search(zx, vx, &sg.p0.advanced(sg.t0 + x))
    }

    /// The first instant in [0, seg] where S reaches 0 along the Ω1/Ω2 segment `sg`, if any.
    ///
    /// S is not monotone over long segments (while ż_a ≥ 0, S = z_a can grow, and an
    /// oscillating platform can pass through a coasting trajectory and fall away again), so
    /// the end point alone is not enough. While ż_a < 0, |dS/dt| = (a_max − a)·t_s ≤ L with
    /// L = (a_max − a)·(v_max + A|ω|)/(a_max − A·ω²), so S cannot reach 0 within S/L: the
    /// segment is marched in steps max(S/L, seg/256) (≤ 257 evaluations; the seg/256 floor
    /// could miss an S ≤ 0 excursion shorter than seg/256 that starts within L·seg/256 of
    /// zero), and the bracketed instant is refined by [`Self::switch_instant`]. Over a still
    /// deck the crossing is in closed form ([`Self::still_crossing`]). `s_start`
    /// is S at the segment's start when the caller already has it.
    fn first_crossing(
        &self,
        sg: &Segment<'_, T>,
        seg: T,
        s_start: Option<T>,
    ) -> Result<Option<T>, InfeasibleReason> {
        let still = sg.p0.is_still();
        let mut s_prev = match s_start {
            Some(s) => s,
            None => self.switching(sg.z, sg.v, &ahead(sg.p0, still, sg.t0)).1,
        };
        if !s_prev.is_finite() {
            return Err(InfeasibleReason::NumericalFailure);
        }
        if s_prev <= T::zero() {
            return Ok(Some(T::zero()));
        }
        if still {
            if let Some(x) = self.still_crossing(sg, s_prev) {
                return Ok((x <= seg).then_some(x));
            }
        }
        let p = sg.p0.advanced(sg.t0);
        let a_max = self.lim.a_max;
        let lip =
            (a_max - sg.a) * (self.lim.v_max + p.peak_speed()) / (a_max - p.peak_acceleration());
        let floor = seg / lit::<T>(256.0);
        let mut x = T::zero();
        for _ in 0..MAX_MARCH {
            if x >= seg {
                return Ok(None);
            }
            let xn = fmin(x + fmax(s_prev / lip, floor), seg);
            let (_, s) = self.switching_along(sg, xn);
            if !s.is_finite() {
                return Err(InfeasibleReason::NumericalFailure);
            }
            if s <= T::zero() {
                let (zx, vx) = kin(sg.z, sg.v, sg.a, x);
                let sub = Segment {
                    z: zx,
                    v: vx,
                    t0: sg.t0 + x,
                    ..*sg
                };
                let off = self.switch_instant(&sub, xn - x, s_prev, s);
                return Ok(Some(x + off));
            }
            x = xn;
            s_prev = s;
        }
        if x >= seg {
            Ok(None)
        } else {
            Err(InfeasibleReason::NumericalFailure)
        }
    }

    /// [`Self::first_crossing`] over a still deck, in closed form: the offset x ≥ 0 at which
    /// S reaches 0 along the segment `sg` from S = `s0` > 0 at its start, or `None` where the
    /// closed form does not apply (the general search then runs).
    ///
    /// With the deck at rest at h, S = z_a − ż²/(2a) for ż < 0 (t_s = −ż/a, eqs. 16–17 with
    /// ż_d = z̈_d = 0, a the deceleration in use) and S = z_a for ż ≥ 0.
    /// - Coasting (ż = v < 0 constant), S falls at the rate |v|: x = S/|v|.
    /// - Accelerating at a_min = −b < 0, ż² − v² = 2b·(z − z(x)) along the segment, and S = 0
    ///   where the arc meets the deceleration parabola z_a = ż²/(2a): there ż_s² =
    ///   a·(v² + 2b·z_a)/(a + b) and x = (|ż_s| + v)/b. For v < 0 the sum cancels near the
    ///   switch, so it is taken from ż_s² − v² = 2ab·S/(a + b): x = 2a·S/((a + b)(|ż_s| − v)).
    ///
    /// This is the exact root of the same S the search brackets, so the phase logic is the
    /// one of the moving deck (a plan over a still deck is the Ruckig problem, which this
    /// makes two t_s solves instead of a march and a refinement).
    fn still_crossing(&self, sg: &Segment<'_, T>, s0: T) -> Option<T> {
        let a = self.lim.a_max;
        let v = sg.v;
        let x = if sg.a == T::zero() {
            if v >= T::zero() {
                return None;
            }
            s0 / -v
        } else if sg.a < T::zero() {
            let b = -sg.a;
            let two: T = lit(2.0);
            if v < T::zero() {
                let root = (v * v + two * a * b * s0 / (a + b)).sqrt();
                two * a * s0 / ((a + b) * (root - v))
            } else {
                let za = sg.z - sg.p0.zd();
                let root = (a * (v * v + two * b * za) / (a + b)).sqrt();
                (root + v) / b
            }
        } else {
            return None;
        };
        crate::error::finite_at_least(x, T::zero()).then_some(x)
    }

    /// The phase at the start of a step (or of a plan) from the state and the current
    /// estimate, with the Ω3 hysteresis of the stage docs, and the feasibility checks.
    /// `phase` = [`Phase::Hold`] means "not started yet" (start, plans before the start).
    /// Also returns S = z_a(t_s) at this state, which [`Self::advance`] reuses.
    pub(crate) fn resolve(
        &self,
        z: T,
        v: T,
        phase: Phase,
        p: &PlatformState<T>,
    ) -> Result<(Phase, T), InfeasibleReason> {
        self.lim.check_platform(p)?;
        let tol = self.tol(z, p);
        if z - p.zd() < -tol {
            return Err(InfeasibleReason::BelowPlatform);
        }
        let (_, s) = self.switching(z, v, p);
        if !s.is_finite() {
            return Err(InfeasibleReason::NumericalFailure);
        }
        if s < -Self::floor(z, p) {
            // Before the landing starts, S < 0 is refused outright: an impact is only
            // accepted as the consequence of an estimate change mid-landing.
            if phase == Phase::Hold {
                return Err(InfeasibleReason::CannotStopAbovePlatform);
            }
            let (_, rel_v) = self.touchdown_of(z, v, p);
            if rel_v.abs() > self.lim.max_touchdown_speed || !rel_v.is_finite() {
                return Err(InfeasibleReason::CannotStopAbovePlatform);
            }
        }
        let free = if v > -self.lim.v_max {
            Phase::Accelerate
        } else {
            Phase::Coast
        };
        let next = match phase {
            Phase::Decelerate => {
                if s > tol {
                    free
                } else {
                    Phase::Decelerate
                }
            }
            _ => {
                if s <= T::zero() {
                    Phase::Decelerate
                } else {
                    free
                }
            }
        };
        Ok((next, s))
    }

    /// Runs the exact phase logic of eq. (15) from (z, v, phase) with the platform `p0` now,
    /// for `horizon` seconds (`None`: until touchdown). `s0` is S at (z, v, `p0`) as
    /// [`Self::resolve`] computed it (saves evaluating it again for the first segment).
    pub(crate) fn advance(
        &self,
        mut z: T,
        mut v: T,
        mut phase: Phase,
        p0: &PlatformState<T>,
        horizon: Option<T>,
        s0: T,
    ) -> Result<Advance<T>, InfeasibleReason> {
        let lim = &self.lim;
        let mut out = Advance {
            z,
            v,
            phase,
            accel_end: None,
            decel_start: None,
            touchdown: None,
        };
        let mut t = T::zero();
        let mut finished = false;
        let still = p0.is_still();
        // S at the start of the horizon, valid for the first segment only (t = 0, where
        // p0.advanced(0) = p0 exactly: sin 0 = 0, cos 0 = 1).
        let mut s_start = Some(s0);
        for _ in 0..MAX_SEGMENTS {
            let rem = horizon.map(|h| h - t);
            if let Some(r) = rem {
                if r <= T::zero() {
                    finished = true;
                    break;
                }
            }
            match phase {
                Phase::Accelerate | Phase::Coast => {
                    let accelerating = phase == Phase::Accelerate;
                    let a = if accelerating { lim.a_min } else { T::zero() };
                    // Length of the segment before the next closed-form event.
                    let (limit, to_vlimit) = if accelerating {
                        (fmax(T::zero(), (-lim.v_max - v) / lim.a_min), true)
                    } else {
                        // Coasting closes the gap at ≥ v_max − A·|ω| > 0, and S ≤ z_a:
                        // S < 0 surely before 2·z_a/(v_max − A|ω|) + 1 s.
                        let p = ahead(p0, still, t);
                        let close = lim.v_max - p.peak_speed();
                        let za = fmax(z - p.zd(), T::zero());
                        (lit::<T>(2.0) * za / close + T::one(), false)
                    };
                    let (seg, ends_at_limit, ends_at_horizon) = match rem {
                        Some(r) if r <= limit => (r, false, true),
                        _ => (limit, to_vlimit, false),
                    };
                    let (ze, ve) = kin(z, v, a, seg);
                    let sg = Segment { z, v, a, p0, t0: t };
                    let crossing = self.first_crossing(&sg, seg, s_start.take())?;
                    if let Some(x) = crossing {
                        let (zx, vx) = kin(z, v, a, x);
                        z = zx;
                        v = fmax(vx, -lim.v_max);
                        t += x;
                        if accelerating {
                            out.accel_end = Some(t);
                        }
                        out.decel_start = Some(t);
                        phase = Phase::Decelerate;
                        continue;
                    }
                    z = ze;
                    v = ve;
                    t += seg;
                    if ends_at_horizon {
                        finished = true;
                        break;
                    }
                    if ends_at_limit {
                        v = -lim.v_max;
                        out.accel_end = Some(t);
                        phase = Phase::Coast;
                    } else {
                        // Unreachable in exact arithmetic (S < 0 before the coast bound).
                        return Err(InfeasibleReason::NumericalFailure);
                    }
                }
                Phase::Decelerate => {
                    let p = ahead(p0, still, t);
                    let (ts, _) = self.touchdown_of(z, v, &p);
                    match rem {
                        Some(r) if ts > r => {
                            let (ze, ve) = kin(z, v, lim.a_max, r);
                            z = ze;
                            v = ve;
                            finished = true;
                            break;
                        }
                        _ => {
                            let (ze, ve) = kin(z, v, lim.a_max, ts);
                            let pe = ahead(p0, still, t + ts);
                            t += ts;
                            out.touchdown = Some((t, ze - pe.zd(), ve - pe.zd_dot()));
                            z = pe.zd();
                            v = pe.zd_dot();
                            phase = Phase::Landed;
                            finished = true;
                            break;
                        }
                    }
                }
                Phase::Landed | Phase::Hold | Phase::Flare | Phase::Terminal => {
                    finished = true;
                    break;
                }
            }
        }
        if !finished {
            return Err(InfeasibleReason::NumericalFailure);
        }
        if !(z.is_finite() && v.is_finite()) {
            return Err(InfeasibleReason::NumericalFailure);
        }
        out.z = z;
        out.v = v;
        out.phase = phase;
        Ok(out)
    }

    /// The plan (eq. 15 run forward in closed form) from (z, v) in `phase` with the
    /// platform `p` now; `phase` = [`Phase::Hold`] means "not started yet".
    pub(crate) fn plan(
        &self,
        z: T,
        v: T,
        phase: Phase,
        p: &PlatformState<T>,
    ) -> Result<Plan<T>, InfeasibleReason> {
        let (now, s) = self.resolve(z, v, phase, p)?;
        let adv = self.advance(z, v, now, p, None, s)?;
        let touchdown = adv
            .touchdown
            .map(|x| x.0)
            .ok_or(InfeasibleReason::NumericalFailure)?;
        let zero = T::zero();
        Ok(Plan {
            phase: now,
            accel_end: if now == Phase::Accelerate {
                adv.accel_end.unwrap_or(zero)
            } else {
                zero
            },
            decel_start: adv.decel_start.unwrap_or(zero),
            touchdown,
        })
    }

    /// The reference acceleration of eq. (15) in `phase`.
    pub(crate) fn accel_of(&self, phase: Phase) -> T {
        match phase {
            Phase::Accelerate => self.lim.a_min,
            Phase::Decelerate => self.lim.a_max,
            _ => T::zero(),
        }
    }

    /// Input checks before a landing starts from (z, v): finite inputs and |v| ≤ v_max
    /// (initial-condition matching must respect criterion 3).
    pub(crate) fn check_start(
        &self,
        z: T,
        v: T,
        p: &PlatformState<T>,
    ) -> Result<(), GeneratorError> {
        check_input("z_hat", z)?;
        check_input("z_hat_dot", v)?;
        check_platform_input(p)?;
        if v.abs() > self.lim.v_max {
            return Err(InfeasibleReason::VelocityOutOfBounds.into());
        }
        Ok(())
    }
}
