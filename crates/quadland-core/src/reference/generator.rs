//! The landing reference's state machine (§IV): [`TrajectoryGenerator`] starts a landing
//! with initial-condition matching (criterion 1), steps the bang–coast–bang law of eq. (15)
//! exactly between samples and follows the predicted platform after touchdown (eq. 17).
//! The maths is in the solver (see the stage docs, [`crate::reference`]).

use super::solver::{Solver, check_platform_input};
use crate::error::{ConfigError, check_dt};
use crate::estimation::PlatformState;
use crate::reference::{GeneratorConfig, GeneratorError, InfeasibleReason, Phase, Reference};
use crate::scalar::{Real, to_f64};
use core::fmt;

/// The predicted landing from a state, in seconds from that state (not time-stepped: the
/// exact phase logic run forward in closed form).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Plan<T> {
    /// The phase of eq. (15) the state is in now.
    pub phase: Phase,
    /// Time until Ω1 ends (into Ω2 or directly into Ω3); 0 if not in Ω1.
    pub accel_end: T,
    /// Time until Ω3 starts; 0 if already in Ω3.
    pub decel_start: T,
    /// Remaining landing time t_f − t: until the touchdown instant.
    pub touchdown: T,
}

/// What happened at touchdown (the end of Ω3).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Touchdown<T> {
    /// Time from `start` to the touchdown instant, s.
    pub time: T,
    /// z_a just before the reference snapped to the platform (0 ≤ gap ≤ tol up to
    /// rounding), m.
    pub gap: T,
    /// ż_a at touchdown: zero up to rounding (the root of eq. 17), or the accepted impact
    /// speed after an estimate change (see [`GeneratorConfig::max_touchdown_speed`]), m/s.
    pub relative_velocity: T,
}

/// The time-optimal landing reference generator of §IV.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrajectoryGenerator<T> {
    limits: GeneratorConfig<T>,
    active: bool,
    z: T,
    v: T,
    phase: Phase,
    reference: Reference<T>,
    elapsed: T,
    touchdown: Option<Touchdown<T>>,
    /// The Ω3 deceleration of the last step (warm start of the reserve's solve).
    decel: T,
}

/// Plans a landing from (z, ż) over the platform estimate `platform` before starting:
/// "how long will landing take if I start now?". Same result as [`TrajectoryGenerator::start`]
/// followed by [`TrajectoryGenerator::plan`].
/// Validates `limits` first ([`GeneratorError::Config`]).
pub fn plan_landing<T: Real>(
    limits: &GeneratorConfig<T>,
    z: T,
    z_dot: T,
    platform: &PlatformState<T>,
) -> Result<Plan<T>, GeneratorError> {
    limits.validate().map_err(GeneratorError::Config)?;
    plan_before_start(limits, z, z_dot, platform)
}

/// The one implementation of the plan before a start ([`plan_landing`],
/// [`TrajectoryGenerator::plan_from`]): eq. (15) run forward with the planning limits from
/// the "not started" phase, so it is the plan [`TrajectoryGenerator::start`] would follow.
fn plan_before_start<T: Real>(
    limits: &GeneratorConfig<T>,
    z: T,
    z_dot: T,
    platform: &PlatformState<T>,
) -> Result<Plan<T>, GeneratorError> {
    let solver = Solver::planning(limits);
    solver.check_start(z, z_dot, platform)?;
    Ok(solver.plan(z, z_dot, Phase::Hold, platform)?)
}

impl<T: Real> TrajectoryGenerator<T> {
    /// A generator with validated `limits`, inactive until [`Self::start`].
    pub fn new(limits: GeneratorConfig<T>) -> Result<Self, ConfigError> {
        limits.validate()?;
        Ok(Self::inactive(limits))
    }

    /// The state before `start` (and after `reset`).
    fn inactive(limits: GeneratorConfig<T>) -> Self {
        Self {
            limits,
            active: false,
            z: T::zero(),
            v: T::zero(),
            phase: Phase::Hold,
            reference: Reference::hold(T::zero()),
            elapsed: T::zero(),
            touchdown: None,
            decel: Solver::planning(&limits).decel(),
        }
    }

    /// The limits in use.
    pub fn limits(&self) -> &GeneratorConfig<T> {
        &self.limits
    }

    /// Starts the landing at t0 with initial-condition matching (criterion 1):
    /// z_r(t0) = ẑ, ż_r(t0) = ẑ̇. Returns the reference at t0 with its phase.
    pub fn start(
        &mut self,
        z_hat: T,
        z_hat_dot: T,
        platform: &PlatformState<T>,
    ) -> Result<Reference<T>, GeneratorError> {
        let lim = Solver::planning(&self.limits);
        lim.check_start(z_hat, z_hat_dot, platform)?;
        let (phase, _) = lim.resolve(z_hat, z_hat_dot, Phase::Hold, platform)?;
        self.active = true;
        self.z = z_hat;
        self.v = z_hat_dot;
        self.phase = phase;
        self.elapsed = T::zero();
        self.touchdown = None;
        self.decel = lim.decel();
        self.reference = Reference {
            z: z_hat,
            z_dot: z_hat_dot,
            z_ddot: lim.accel_of(phase),
            phase,
        };
        Ok(self.reference)
    }

    /// Advances the reference by `dt`, predicting the platform from `platform`, the estimate
    /// valid at the start of the step (§IV), and returns the reference at the end of the
    /// step. The switch and touchdown instants inside the step are located exactly. Once
    /// landed the reference follows the predicted platform.
    pub fn step(
        &mut self,
        dt: T,
        platform: &PlatformState<T>,
    ) -> Result<Reference<T>, GeneratorError> {
        check_dt(dt)?;
        check_platform_input(platform)?;
        if !self.active {
            return Err(GeneratorError::NotActive);
        }
        if self.phase == Phase::Landed {
            let m = platform.motion_at(dt);
            if !(m.zd.is_finite() && m.zd_dot.is_finite() && m.zd_ddot.is_finite()) {
                return Err(InfeasibleReason::NumericalFailure.into());
            }
            self.z = m.zd;
            self.v = m.zd_dot;
            self.elapsed += dt;
            self.reference = Reference {
                z: m.zd,
                z_dot: m.zd_dot,
                z_ddot: m.zd_ddot,
                phase: Phase::Landed,
            };
            return Ok(self.reference);
        }
        let mut lim = self.solver(platform, false);
        let mut now = lim.resolve(self.z, self.v, self.phase, platform);
        // Entering Ω3 at the start of a step (an estimate change moved the switch before
        // it), or refused for S < 0 outside Ω3: draw on the reserve, as in Ω3.
        if self.limits.decel_reserve > T::zero()
            && self.phase != Phase::Decelerate
            && matches!(
                now,
                Ok((Phase::Decelerate, _)) | Err(InfeasibleReason::CannotStopAbovePlatform)
            )
        {
            lim = self.solver(platform, true);
            now = lim.resolve(self.z, self.v, Phase::Decelerate, platform);
        }
        let (now, s) = now?;
        let adv = lim.advance(self.z, self.v, now, platform, Some(dt), s)?;
        let reference = if adv.phase == Phase::Landed {
            let m = platform.motion_at(dt);
            Reference {
                z: m.zd,
                z_dot: m.zd_dot,
                z_ddot: m.zd_ddot,
                phase: Phase::Landed,
            }
        } else {
            Reference {
                z: adv.z,
                z_dot: adv.v,
                z_ddot: lim.accel_of(adv.phase),
                phase: adv.phase,
            }
        };
        if !(reference.z.is_finite() && reference.z_dot.is_finite() && reference.z_ddot.is_finite())
        {
            return Err(InfeasibleReason::NumericalFailure.into());
        }
        if let Some((t, gap, rel_v)) = adv.touchdown {
            self.touchdown = Some(Touchdown {
                time: self.elapsed + t,
                gap,
                relative_velocity: rel_v,
            });
        }
        self.z = reference.z;
        self.v = reference.z_dot;
        self.phase = adv.phase;
        self.elapsed += dt;
        self.reference = reference;
        if adv.phase == Phase::Decelerate {
            self.decel = lim.decel();
        }
        Ok(reference)
    }

    /// The plan from the current state with the estimate `platform` (valid now), without
    /// stepping: remaining landing time and switching times.
    pub fn plan(&self, platform: &PlatformState<T>) -> Result<Plan<T>, GeneratorError> {
        check_platform_input(platform)?;
        if !self.active {
            return Err(GeneratorError::NotActive);
        }
        if self.phase == Phase::Landed {
            let zero = T::zero();
            return Ok(Plan {
                phase: Phase::Landed,
                accel_end: zero,
                decel_start: zero,
                touchdown: zero,
            });
        }
        let solver = self.solver(platform, false);
        Ok(solver.plan(self.z, self.v, self.phase, platform)?)
    }

    /// Plans from (z, ż) with this generator's (already validated) limits, without touching
    /// its state: [`plan_landing`] without the validation.
    pub fn plan_from(
        &self,
        z: T,
        z_dot: T,
        platform: &PlatformState<T>,
    ) -> Result<Plan<T>, GeneratorError> {
        plan_before_start(&self.limits, z, z_dot, platform)
    }

    /// The solver for a step (or plan) from the current state: see [`Solver::for_step`].
    /// (Out of line with the `small-code` feature: see the crate's feature flags.)
    #[cfg_attr(feature = "small-code", inline(never))]
    fn solver(&self, platform: &PlatformState<T>, force: bool) -> Solver<T> {
        Solver::for_step(
            &self.limits,
            self.z,
            self.v,
            self.phase,
            platform,
            self.decel,
            force,
        )
    }

    /// The latest reference (the one returned by the last `start`/`step`).
    pub fn reference(&self) -> Reference<T> {
        self.reference
    }

    /// The current phase ([`Phase::Hold`] when inactive).
    pub fn phase(&self) -> Phase {
        self.phase
    }

    /// `true` between `start` and `reset` (also after touchdown).
    pub fn is_active(&self) -> bool {
        self.active
    }

    /// `true` from the step whose interval contains the touchdown instant on.
    pub fn landed(&self) -> bool {
        self.active && self.phase == Phase::Landed
    }

    /// The touchdown record, once landed.
    pub fn touchdown(&self) -> Option<Touchdown<T>> {
        self.touchdown
    }

    /// Time since `start`, s.
    pub fn elapsed(&self) -> T {
        self.elapsed
    }

    /// Back to inactive (limits kept).
    pub fn reset(&mut self) {
        *self = Self::inactive(self.limits);
    }
}

/// `f64` view of a plan, for logs.
impl<T: Real> fmt::Display for Plan<T> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{}: accel_end {:.4} s, decel_start {:.4} s, touchdown {:.4} s",
            self.phase,
            to_f64(self.accel_end),
            to_f64(self.decel_start),
            to_f64(self.touchdown)
        )
    }
}
