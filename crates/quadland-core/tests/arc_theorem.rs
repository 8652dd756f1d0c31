//! Theorem 1 of the paper (§III): B) w1 → 0 with perfect state knowledge and a constant
//! unknown θ; A) V_s = ½·m·ŵ2² obeys the bound (13) with estimated states.

mod arc_common;

use arc_common::{GroundEffect, Plant};
use quadland_core::scalar::GRAVITY;
use quadland_core::{ArcConfig, ArcController};
use quadland_core::{Phase, Reference};

/// The constant "unknown" ground-effect gain of these tests: θ = m/1.4, inside
/// [m/k_Gmax, m] = [m/2, m].
const K_G: f64 = 1.4;

fn plant(params: &ArcConfig<f64>, z0: f64) -> Plant {
    Plant::new(params, GroundEffect::Constant(K_G), -100.0, z0)
}

/// max |e| over the samples (t, e) of `log` at t ≥ `t_s` (0 for none).
fn max_abs_after(log: &[(f64, f64)], t_s: f64) -> f64 {
    log.iter()
        .filter(|(t, _)| *t >= t_s)
        .map(|(_, e)| e.abs())
        .fold(0.0, f64::max)
}

/// z_r = 1 + a·sin(ωt): feasible (|z̈_r| = a·ω² ≪ g, thrust stays inside the limits).
fn sine_ref(t: f64, a: f64, w: f64) -> Reference<f64> {
    Reference {
        z: 1.0 + a * (w * t).sin(),
        z_dot: a * w * (w * t).cos(),
        z_ddot: -a * w * w * (w * t).sin(),
        phase: Phase::Hold,
    }
}

/// Slowest decay rate of the closed loop linearised at w1 = w2 = θ̃ = 0 (φ̂ ≈ −g):
///
/// ```text
/// ẇ1 = −k1·w1 + w2
/// θ·ẇ2 = −K·w2 + g·θ̃,   K = k2 + h²/(4ε), h = g·(θ_max − θ_min)   (eqs. 5, 8, 10, 11)
/// θ̃' = −γ·g·w2                                                      (eq. 9)
/// ```
///
/// Characteristic polynomial (s + k1)·(θ·s² + K·s + γ·g²): σ = min(k1, σ2) with σ2 the
/// slower real part of the quadratic's roots.
fn slowest_rate(p: &ArcConfig<f64>, theta: f64) -> (f64, f64) {
    let (lo, hi) = p.theta_bounds();
    let g = GRAVITY;
    let h = g * (hi - lo);
    let k = p.k2 + h * h / (4.0 * p.epsilon);
    let disc = k * k - 4.0 * theta * p.gamma * g * g;
    let sigma2 = if disc < 0.0 {
        k / (2.0 * theta)
    } else {
        (k - disc.sqrt()) / (2.0 * theta)
    };
    (p.k1.min(sigma2), k)
}

/// Runs the loop at `rate_hz` for `t_end` s with perfect state; returns (t, w1, |u̇|) samples.
fn run_perfect(
    params: ArcConfig<f64>,
    rate_hz: f64,
    t_end: f64,
    z0: f64,
    reference: impl Fn(f64) -> Reference<f64>,
) -> Vec<(f64, f64)> {
    let mut ctl = ArcController::new(params).unwrap();
    let (lo, hi) = ctl.theta_bounds();
    let mut pl = plant(&params, z0);
    let dt = 1.0 / rate_hz;
    let sub = (1000.0 / rate_hz).ceil().max(1.0) as usize;
    let mut log = Vec::new();
    for k in 0..(t_end * rate_hz) as usize {
        let t = k as f64 * dt;
        let r = reference(t);
        let out = ctl.step(dt, &r, pl.z(), pl.v()).unwrap();
        assert!(!out.saturated, "feasible reference saturated at t = {t}");
        let th = ctl.theta_hat();
        assert!(th >= lo && th <= hi);
        // True tracking error (state known perfectly: ŵ1 = w1).
        log.push((t, pl.z() - r.z));
        pl.advance(out.u, dt, sub);
    }
    log
}

/// Theorem 1 B with a hold reference: w1 → 0. Settling time from the linearised rates
/// (see [`slowest_rate`]): defaults give σ = min(k1 = 4, σ2 = K/(2θ) = 7.0) = 4 1/s. With the
/// initial error size e0 = |w1(0)| + g·|θ̃(0)|/(K·k1) (the offset θ̃(0) alone would cause)
/// and a transient constant C = 10 for the coupling of the modes, |w1| ≤ C·e0·e^(−σt) gives
/// t_s = ln(C·e0/tol)/σ. At an equilibrium u is constant, so the sampled (ZOH) loop has
/// the same fixed point and the bound applies at 50 Hz as well as at 1 kHz.
#[test]
fn w1_converges_to_zero_on_hold_with_unknown_theta() {
    let p = ArcConfig::<f64>::default();
    let theta = p.mass / K_G;
    let (sigma, k) = slowest_rate(&p, theta);
    let w1_0: f64 = 0.2;
    let e0 = w1_0 + GRAVITY * (p.mass - theta) / (k * p.k1);
    let tol = 1e-6;
    let t_s = (10.0 * e0 / tol).ln() / sigma;
    for rate in [1000.0, 50.0] {
        let log = run_perfect(p, rate, t_s + 2.0, 1.0 + w1_0, |_| Reference::hold(1.0));
        let tail_max = max_abs_after(&log, t_s);
        eprintln!(
            "hold @ {rate} Hz: sigma {sigma:.2}/s, t_s {t_s:.2} s, max |w1| after t_s {tail_max:.2e}"
        );
        assert!(
            tail_max < tol,
            "max |w1| after t_s = {tail_max} at {rate} Hz"
        );
    }
}

/// Theorem 1 B on a moving reference z_r = 1 + a·sin(ωt), a = 0.2 m, ω = 2 rad/s.
///
/// The theorem is for the continuous-time law; the sampled law holds u_k for dt while the
/// continuous one would follow u(t). The difference is a disturbance |Δ| ≤ L·dt in eq. (5)
/// with L = sup|u̇|; in steady state u ≈ θ·(g + z̈_r), so L ≤ θ_max·a·ω³. Through
/// w2 = Δ/(θs + K) (|·| ≤ 1/K; the adaptation loop only lowers the gain at low frequency,
/// its peak s/(θs² + Ks + γg²) is also 1/K) and w1 = w2/(s + k1) (≤ 1/k1), the residual is
/// |w1| ≤ L·dt/(K·k1). The tolerance is that ZOH slack plus a transient part 1e-5 m reached
/// at t_s = ln(C·e0/1e-5)/σ as in the hold test.
#[test]
fn w1_converges_on_sine_reference() {
    let p = ArcConfig::<f64>::default();
    let theta = p.mass / K_G;
    let (sigma, k) = slowest_rate(&p, theta);
    let w1_0: f64 = 0.2;
    let (a, w) = (0.2, 2.0);
    let e0 = w1_0 + GRAVITY * (p.mass - theta) / (k * p.k1);
    let t_s = (10.0 * e0 / 1e-5).ln() / sigma;
    for rate in [1000.0, 50.0] {
        let log = run_perfect(p, rate, t_s + 6.0, 1.0 + w1_0, |t| sine_ref(t, a, w));
        let zoh = p.mass * a * w.powi(3) / rate / (k * p.k1);
        let tol = 1e-5 + zoh;
        let tail_max = max_abs_after(&log, t_s);
        eprintln!(
            "sine @ {rate} Hz: t_s {t_s:.2} s, max |w1| after t_s {tail_max:.2e}, bound {tol:.2e}"
        );
        assert!(
            tail_max < tol,
            "max |w1| after t_s = {tail_max} > {tol} at {rate} Hz"
        );
    }
}

/// Estimation error of ẑ, ẑ̇: bias plus a slow oscillation, bounded and smooth (what a
/// lagging estimator produces). ñ_z = b_z + a_z·sin(ω_n t), ñ_v = b_v + a_v·cos(ω_n t + 0.3).
#[derive(Clone, Copy)]
struct EstError {
    b_z: f64,
    a_z: f64,
    b_v: f64,
    a_v: f64,
    w_n: f64,
}

impl EstError {
    fn at(&self, t: f64) -> (f64, f64) {
        (
            self.b_z + self.a_z * (self.w_n * t).sin(),
            self.b_v + self.a_v * (self.w_n * t + 0.3).cos(),
        )
    }
}

/// Theorem 1 A, eq. (13), with estimated states.
///
/// Derivation of the slack (θ constant = m/k_G). With ñ_z = ẑ − z, ñ_v = ẑ̇ − ż,
/// ŵ2 = w2 + δ, δ = ñ_v + k1·ñ_z, and φ̂ = φ + k1·ñ_v, eq. (5) becomes
///
/// ```text
/// θ·(dŵ2/dt) = −k2·ŵ2 + u_s2 − φ̂·θ̃ + Δ,   Δ = θ·(δ̇ − k1·ñ_v) + (u_k − u(t))
/// ```
///
/// where u_k − u(t) is the sample-and-hold error of the 1 kHz / 50 Hz loop, |·| ≤ L·dt
/// with L the largest command rate (measured from the run's increments |u_{k+1} − u_k|/dt).
/// With u_s2 = −h²/(4ε)·ŵ2 and |φ̂·θ̃| ≤ h:
/// ŵ2·(u_s2 − φ̂·θ̃ + Δ) ≤ −(h²/(4ε))·ŵ2² + (h + |Δ|)·|ŵ2| ≤ ε·(1 + |Δ|/h)² =: ε',
/// so for V = ½θŵ2², V̇ ≤ −k2·ŵ2² + ε' ≤ −λ·V + ε' with λ = 2k2/θ_max, and for
/// V_s = ½·m·ŵ2² = k_G·V:
///
/// ```text
/// V_s(t) ≤ e^(−λt)·V_s(0) + k_G·(ε'/λ)·(1 − e^(−λt)),  ε' = ε·(1 + Δ_max/h_min)²
/// ```
///
/// Δ_max = θ·(ω_n·(a_v + k1·a_z) + k1·(|b_v| + a_v)) + L·dt, h_min = min |φ̂|·(θ_max − θ_min)
/// over the run. This is eq. (13) with ε inflated by the estimation and sampling
/// disturbances (ε' = ε when both vanish) and the factor k_G that eq. (13) omits because
/// the paper's proof takes θ = m (V_s uses m, the dynamics θ); with k_G = 1 it is exact.
#[test]
fn lyapunov_bound_eq13_holds_with_estimation_error() {
    let p = ArcConfig::<f64>::default();
    let theta = p.mass / K_G;
    let (lo, hi) = p.theta_bounds();
    let lambda = 2.0 * p.k2 / hi;
    let err = EstError {
        b_z: 0.02,
        a_z: 0.01,
        b_v: -0.03,
        a_v: 0.05,
        w_n: 3.0,
    };
    let delta_est =
        theta * (err.w_n * (err.a_v + p.k1 * err.a_z) + p.k1 * (err.b_v.abs() + err.a_v));
    for rate in [1000.0_f64, 50.0] {
        let mut ctl = ArcController::new(p).unwrap();
        // 0.1 m above the reference, moving with it; θ̂(0) = m ≠ θ. (Larger initial errors
        // saturate the thrust at u_min, outside the theorem's unsaturated law.)
        let mut pl = plant(&p, 1.1);
        pl.set_v(0.4);
        let dt = 1.0 / rate;
        let sub = (1000.0 / rate).ceil().max(1.0) as usize;
        let mut vs = Vec::new(); // (t, V_s)
        let mut h_min = f64::INFINITY;
        let mut l_max: f64 = 0.0;
        let mut u_prev: Option<f64> = None;
        for k in 0..(8.0 * rate) as usize {
            let t = k as f64 * dt;
            let r = sine_ref(t, 0.2, 2.0);
            let (nz, nv) = err.at(t);
            let out = ctl.step(dt, &r, pl.z() + nz, pl.v() + nv).unwrap();
            assert!(
                !out.saturated,
                "saturated at t = {t}: the bound is for the unsaturated law"
            );
            assert!(ctl.theta_hat() >= lo && ctl.theta_hat() <= hi);
            h_min = h_min.min(out.phi_hat.abs() * (hi - lo));
            if let Some(up) = u_prev {
                l_max = l_max.max((out.u - up).abs() / dt);
            }
            u_prev = Some(out.u);
            vs.push((t, 0.5 * p.mass * out.w2 * out.w2));
            pl.advance(out.u, dt, sub);
        }
        let delta = delta_est + l_max * dt;
        let eps_prime = p.epsilon * (1.0 + delta / h_min).powi(2);
        let v0 = vs[0].1;
        let mut worst_ratio: f64 = 0.0;
        let mut worst_paper: f64 = 0.0; // against eq. (13) as printed (ε, no k_G), info only
        for &(t, v) in &vs {
            let e = (-lambda * t).exp();
            if t > 0.0 {
                worst_paper = worst_paper.max(v / (e * v0 + p.epsilon / lambda * (1.0 - e)));
            }
            let bound = e * v0 + K_G * eps_prime / lambda * (1.0 - e);
            assert!(v <= bound, "V_s({t}) = {v} > bound {bound} at {rate} Hz");
            if t > 0.0 {
                worst_ratio = worst_ratio.max(v / bound);
            }
        }
        let tail = vs
            .iter()
            .filter(|(t, _)| *t > 4.0)
            .map(|x| x.1)
            .fold(0.0, f64::max);
        eprintln!(
            "eq13 @ {rate} Hz: lambda {lambda:.1}/s, delta_est {delta_est:.3} N, L·dt {:.3} N, \
             h_min {h_min:.3}, eps' {eps_prime:.3}, V_s(0) {v0:.3}, max V_s/bound (t > 0) {worst_ratio:.3} \
             (vs eq. 13 as printed {worst_paper:.3}), \
             tail V_s {tail:.2e} vs ultimate bound {:.2e}",
            l_max * dt,
            K_G * eps_prime / lambda
        );
    }
}
