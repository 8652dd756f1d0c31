//! Shared harness of the generator tests: a sinusoidal platform known exactly, a case
//! description, and a closed-loop run of the generator that checks every invariant.
#![allow(dead_code)]

use quadland_core::{
    GeneratorConfig, GeneratorError, InfeasibleReason, Plan, Touchdown, TrajectoryGenerator,
    plan_landing,
};
use quadland_core::{Phase, PlatformState};
use std::f64::consts::TAU;

/// Tolerance on z_a ≥ 0 at the samples, m. The generator's predicted platform
/// (`PlatformState::advanced`) and the harness's A·sin(ωt + φ) differ by rounding only
/// (~1e-15 m); the switching instants are solved to a few ulps, so the gap at a sample is
/// exact up to ~1e-13 m. 1e-9 m leaves a wide margin without hiding a real dip.
pub const GAP_TOL: f64 = 1e-9;
/// Touchdown relative velocity bound of the brief, m/s.
pub const REL_VEL_TOL: f64 = 1e-3;

#[derive(Debug, Clone, Copy)]
pub struct Case {
    pub amp: f64,
    pub freq_hz: f64,
    pub phase: f64,
    /// Initial gap z(0) − z_d(0), m.
    pub gap0: f64,
    pub v0: f64,
    pub dt: f64,
    pub v_max: f64,
    pub a_min: f64,
    pub a_max: f64,
}

impl Case {
    pub fn omega(&self) -> f64 {
        TAU * self.freq_hz
    }
    pub fn zd(&self, t: f64) -> f64 {
        self.amp * (self.omega() * t + self.phase).sin()
    }
    pub fn zd_dot(&self, t: f64) -> f64 {
        self.amp * self.omega() * (self.omega() * t + self.phase).cos()
    }
    pub fn platform(&self, t: f64) -> PlatformState<f64> {
        let th = self.omega() * t + self.phase;
        PlatformState::new(self.amp * th.sin(), self.amp * th.cos(), self.omega())
    }
    pub fn z0(&self) -> f64 {
        self.zd(0.0) + self.gap0
    }
    pub fn limits(&self) -> GeneratorConfig<f64> {
        GeneratorConfig::new(self.v_max, self.a_min, self.a_max)
    }
}

#[derive(Debug, Clone, Copy)]
pub struct Stats {
    pub steps: usize,
    pub plan: Plan<f64>,
    pub touchdown: Touchdown<f64>,
    /// Smallest z_a over the samples before touchdown, m.
    pub min_gap: f64,
    /// Largest |ż_a| at the touchdown instant from the harness's own integration of the last
    /// Ω3 arc (when the step before touchdown ended in Ω3), m/s.
    pub arc_rel_vel: f64,
}

#[derive(Debug)]
pub enum Outcome {
    Skipped(InfeasibleReason),
    Landed(Stats),
}

/// Runs one case to touchdown (plus two landed steps) and checks every invariant.
pub fn run_case(c: &Case) -> Result<Outcome, String> {
    let limits = c.limits();
    let mut g = TrajectoryGenerator::new(limits).map_err(|e| format!("config {e}"))?;
    let p0 = c.platform(0.0);
    let z0 = c.z0();
    let pre = plan_landing(&limits, z0, c.v0, &p0);
    let r0 = match g.start(z0, c.v0, &p0) {
        Ok(r) => r,
        Err(GeneratorError::Infeasible { reason }) => {
            if pre != Err(GeneratorError::Infeasible { reason }) {
                return Err(format!(
                    "plan_landing {pre:?} disagrees with start ({reason:?})"
                ));
            }
            return Ok(Outcome::Skipped(reason));
        }
        Err(e) => return Err(format!("start: {e}")),
    };
    if r0.z != z0 || r0.z_dot != c.v0 {
        return Err("initial condition matching".into());
    }
    let plan = g.plan(&p0).map_err(|e| format!("plan: {e}"))?;
    if pre != Ok(plan) {
        return Err(format!("plan_landing {pre:?} != plan {plan:?}"));
    }
    if !(plan.touchdown.is_finite() && plan.touchdown >= 0.0) {
        return Err(format!("plan {plan:?}"));
    }
    let max_steps = (plan.touchdown / c.dt).ceil() as usize + 2;
    let mut min_gap = f64::INFINITY;
    let mut prev = r0;
    let mut rank = phase_rank(r0.phase);
    let mut arc_rel_vel = 0.0;
    for k in 1..=max_steps {
        let t0 = (k - 1) as f64 * c.dt;
        let t1 = k as f64 * c.dt;
        let r = g
            .step(c.dt, &c.platform(t0))
            .map_err(|e| format!("step {k}: {e}"))?;
        if !(r.z.is_finite() && r.z_dot.is_finite() && r.z_ddot.is_finite()) {
            return Err(format!("step {k}: non-finite {r:?}"));
        }
        let nr = phase_rank(r.phase);
        if nr < rank {
            return Err(format!(
                "step {k}: phase went back {:?} -> {:?}",
                prev.phase, r.phase
            ));
        }
        rank = nr;
        if r.phase != Phase::Landed {
            if r.z_dot.abs() > c.v_max * (1.0 + 1e-12) {
                return Err(format!("step {k}: speed {} > v_max {}", r.z_dot, c.v_max));
            }
            if !(r.z_ddot >= c.a_min && r.z_ddot <= c.a_max) {
                return Err(format!("step {k}: accel {}", r.z_ddot));
            }
            let gap = r.z - c.zd(t1);
            min_gap = min_gap.min(gap);
            if gap < -GAP_TOL {
                return Err(format!("step {k}: below platform by {gap:e}"));
            }
            prev = r;
            continue;
        }
        // Touchdown step.
        let td = g.touchdown().ok_or("landed without touchdown record")?;
        if !g.landed() {
            return Err("landed() false".into());
        }
        if !(td.time > t0 - 1e-9 && td.time <= t1 + 1e-9) {
            return Err(format!("touchdown {} not in step ({t0}, {t1}]", td.time));
        }
        if (td.time - plan.touchdown).abs() > 1e-6 * (1.0 + plan.touchdown) {
            return Err(format!("touchdown {} vs plan {}", td.time, plan.touchdown));
        }
        if td.relative_velocity.abs() > REL_VEL_TOL || td.gap.abs() > 1e-6 {
            return Err(format!("touchdown residuals {td:?}"));
        }
        if (r.z - c.zd(t1)).abs() > 1e-9 || (r.z_dot - c.zd_dot(t1)).abs() > 1e-9 {
            return Err("landed reference does not follow the platform".into());
        }
        // The harness's own look at the last Ω3 arc (between samples).
        if prev.phase == Phase::Decelerate {
            let n = 64;
            let span = td.time - t0;
            for i in 0..=n {
                let tau = span * i as f64 / n as f64;
                let z = prev.z + prev.z_dot * tau + 0.5 * c.a_max * tau * tau;
                let gap = z - c.zd(t0 + tau);
                if gap < -1e-9 {
                    return Err(format!("Ω3 arc below platform by {gap:e}"));
                }
            }
            let v = prev.z_dot + c.a_max * span;
            arc_rel_vel = (v - c.zd_dot(td.time)).abs();
            if arc_rel_vel > REL_VEL_TOL {
                return Err(format!("Ω3 arc touchdown relative velocity {arc_rel_vel}"));
            }
        }
        for j in 1..=2 {
            let t0 = (k + j - 1) as f64 * c.dt;
            let r = g
                .step(c.dt, &c.platform(t0))
                .map_err(|e| format!("landed step: {e}"))?;
            if r.phase != Phase::Landed || (r.z - c.zd(t0 + c.dt)).abs() > 1e-9 {
                return Err("does not follow the platform after touchdown".into());
            }
        }
        return Ok(Outcome::Landed(Stats {
            steps: k,
            plan,
            touchdown: td,
            min_gap,
            arc_rel_vel,
        }));
    }
    Err(format!(
        "not landed after {max_steps} steps (plan {plan:?})"
    ))
}

fn phase_rank(p: Phase) -> u8 {
    match p {
        Phase::Accelerate => 0,
        Phase::Coast => 1,
        Phase::Decelerate => 2,
        Phase::Landed => 3,
        Phase::Hold => 4,
        Phase::Flare => 5,
        Phase::Terminal => 6,
    }
}
