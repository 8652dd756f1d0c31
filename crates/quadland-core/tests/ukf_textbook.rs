//! The filter is the textbook UKF: Merwe weights, exact on linear models (equal to the
//! Kalman filter), eq. (18) discretised exactly, eq. (19) outputs with first-order σ.
use nalgebra::{SMatrix, SVector};
use quadland_core::MotionEstimate;
use quadland_core::{Model, SigmaConfig, SigmaPoints, Ukf};
use quadland_core::{NoiseDensities, PlatformModel};

#[test]
fn merwe_weights_match_the_formulas() {
    let w = SigmaConfig::<f64> {
        alpha: 1e-3,
        beta: 2.0,
        kappa: 0.0,
    }
    .weights(5)
    .unwrap();
    let lambda: f64 = 1e-6 * 5.0 - 5.0;
    assert!((w.lambda - lambda).abs() < 1e-15);
    assert!((w.wm0 - lambda / (5.0 + lambda)).abs() < 1e-6);
    assert!((w.wc0 - (lambda / (5.0 + lambda) + 1.0 - 1e-6 + 2.0)).abs() < 1e-6);
    assert!((w.wi - 1.0 / (2.0 * (5.0 + lambda))).abs() < 1e-6);
    // Mean weights sum to one for any parameters.
    for (a, k) in [(1.0, 0.0), (0.5, 1.0), (1e-3, 0.0), (2.0, -2.0)] {
        let w = SigmaConfig::<f64> {
            alpha: a,
            beta: 2.0,
            kappa: k,
        }
        .weights(5)
        .unwrap();
        assert!((w.wm0 + 10.0 * w.wi - 1.0).abs() < 1e-9, "α={a} κ={k}");
    }
}

#[test]
fn sigma_points_are_columns_of_lower_cholesky_of_scaled_p() {
    let p = SMatrix::<f64, 3, 3>::new(4.0, 1.0, 0.5, 1.0, 3.0, 0.2, 0.5, 0.2, 2.0);
    let x = SVector::<f64, 3>::new(1.0, -2.0, 0.5);
    let w = SigmaConfig {
        alpha: 0.5,
        beta: 2.0,
        kappa: 1.0,
    }
    .weights(3)
    .unwrap();
    let s = SigmaPoints::merwe(&x, &p, &w).unwrap();
    let l = (p * w.scale).cholesky().unwrap().l();
    for i in 0..3 {
        assert!((s.plus[i] - x - l.column(i)).norm() < 1e-14);
        assert!((s.minus[i] - x + l.column(i)).norm() < 1e-14);
        // lower-triangular: column i has zeros above row i
        for r in 0..i {
            assert_eq!(l[(r, i)], 0.0);
        }
    }
    // The unscented transform reproduces (x, P) exactly.
    assert!((s.mean(&w) - x).norm() < 1e-13);
    assert!((s.covariance(&x, &w) - p).norm() < 1e-13);
}

/// Constant-velocity model: linear, so the UKF must equal the Kalman filter.
struct Cv;
impl Model<f64, 2, 1> for Cv {
    type Input = f64;
    fn propagate(&self, x: &SVector<f64, 2>, a: &f64, dt: f64) -> SVector<f64, 2> {
        SVector::<f64, 2>::new(x.x + x.y * dt + 0.5 * a * dt * dt, x.y + a * dt)
    }
    fn observe(&self, x: &SVector<f64, 2>) -> SVector<f64, 1> {
        SVector::<f64, 1>::new(x.x)
    }
}

#[test]
#[allow(non_snake_case)]
fn ukf_equals_kalman_filter_on_a_linear_model() {
    let dt = 0.05;
    let F = SMatrix::<f64, 2, 2>::new(1.0, dt, 0.0, 1.0);
    let B = SVector::<f64, 2>::new(0.5 * dt * dt, dt);
    let H = SMatrix::<f64, 1, 2>::new(1.0, 0.0);
    let Q = SMatrix::<f64, 2, 2>::new(1e-4, 2e-5, 2e-5, 1e-3);
    let R = SMatrix::<f64, 1, 1>::new(0.01);
    let mut x = SVector::<f64, 2>::new(1.0, 0.5);
    let mut P = SMatrix::<f64, 2, 2>::new(0.5, 0.1, 0.1, 0.3);
    for params in [
        SigmaConfig::default(),
        SigmaConfig {
            alpha: 1e-3,
            beta: 2.0,
            kappa: 0.0,
        },
        SigmaConfig {
            alpha: 0.3,
            beta: 0.0,
            kappa: 1.0,
        },
    ] {
        let mut u = Ukf::new(Cv, x, P, Q, R, params, None).unwrap();
        let (mut xk, mut Pk) = (x, P);
        for k in 0..200 {
            let a = (k as f64 * 0.1).sin();
            let y = 1.0 + 0.3 * (k as f64 * 0.07).cos();
            u.predict(dt, &a).unwrap();
            let inn = u.update_scalar(y).unwrap();
            xk = F * xk + B * a;
            Pk = F * Pk * F.transpose() + Q;
            let S = H * Pk * H.transpose() + R;
            let K = Pk * H.transpose() / S.x;
            let r = y - (H * xk).x;
            xk += K * r;
            Pk -= K * S * K.transpose();
            assert!((inn.residual - r).abs() < 1e-9 * (1.0 + r.abs()));
            assert!((inn.variance - S.x).abs() < 1e-9 * S.x);
            assert!((u.x() - xk).norm() < 1e-9 * (1.0 + xk.norm()), "step {k}");
            assert!((u.P() - Pk).norm() < 1e-9 * Pk.norm(), "step {k}");
        }
        x = *u.x();
        P = *u.P();
    }
}

#[test]
fn platform_model_is_the_exact_discretisation_of_eq_18() {
    // Propagating 100 × dt equals one step of 100·dt, and equals the closed form; the
    // bias b = x6 is subtracted from the measured acceleration.
    let b = 0.2;
    let x0 = SVector::<f64, 6>::new(2.0, 0.3, 0.06, 0.08, 1.8, b);
    let a = 0.7;
    let mut x = x0;
    for _ in 0..100 {
        x = Model::<f64, 6, 1>::propagate(&PlatformModel, &x, &a, 0.01);
    }
    let t = 1.0;
    let phi0 = 0.06f64.atan2(0.08);
    let amp = 0.1;
    let want = SVector::<f64, 6>::new(
        2.0 + 0.3 * t + 0.5 * (a - b) * t * t,
        0.3 + (a - b) * t,
        amp * (1.8 * t + phi0).sin(),
        amp * (1.8 * t + phi0).cos(),
        1.8,
        b,
    );
    assert!((x - want).norm() < 1e-12, "{x} vs {want}");
    let y = Model::<f64, 6, 1>::observe(&PlatformModel, &x);
    assert!((y.x - (x.x - x.z)).abs() < 1e-15);
}

#[test]
fn continuous_white_noise_q_matches_its_formula() {
    let d = NoiseDensities::<f64> {
        accel: 0.1,
        platform: 0.01,
        platform_bandwidth: 0.0,
        omega: 0.02,
        accel_bias: 0.0,
    };
    let q = d.process_noise(0.5);
    let qa: f64 = 0.01;
    assert!((q[(0, 0)] - qa * 0.125 / 3.0).abs() < 1e-15);
    assert!((q[(0, 1)] - qa * 0.25 / 2.0).abs() < 1e-15);
    assert!((q[(1, 0)] - q[(0, 1)]).abs() == 0.0);
    assert!((q[(1, 1)] - qa * 0.5).abs() < 1e-15);
    assert!((q[(2, 2)] - 1e-4 * 0.5).abs() < 1e-15);
    assert!((q[(3, 3)] - 1e-4 * 0.5).abs() < 1e-15);
    assert!((q[(4, 4)] - 4e-4 * 0.5).abs() < 1e-15);
    assert_eq!(q[(0, 2)], 0.0);
    assert_eq!(q[(5, 5)], 0.0);
}

/// The bias random walk's Q is the exact covariance of its effect over dt: compare with a
/// Monte-Carlo-free quadrature of ∫ Φ(dt − s) G G' Φ(dt − s)' ds for the (z, ż, b) chain
/// ż̇ = −b, ḃ = w_b (Φ(τ) = [[1, τ, −τ²/2], [0, 1, −τ], [0, 0, 1]], G = e_b).
#[test]
fn bias_random_walk_q_is_exact() {
    let qb = 0.3;
    let d = NoiseDensities::<f64> {
        accel: 0.0,
        platform: 0.0,
        platform_bandwidth: 0.0,
        omega: 0.0,
        accel_bias: qb,
    };
    let dt = 0.7;
    let q = d.process_noise(dt);
    let n = 20_000;
    let mut m = SMatrix::<f64, 3, 3>::zeros();
    for k in 0..n {
        let tau = dt * (k as f64 + 0.5) / n as f64;
        let g = SVector::<f64, 3>::new(-tau * tau / 2.0, -tau, 1.0);
        m += g * g.transpose() * (qb * qb * dt / n as f64);
    }
    let idx = [0usize, 1, 5];
    for (i, &a) in idx.iter().enumerate() {
        for (j, &b) in idx.iter().enumerate() {
            assert!(
                (q[(a, b)] - m[(i, j)]).abs() < 1e-8 * (1.0 + m[(i, j)].abs()),
                "Q[{a},{b}] = {} vs {}",
                q[(a, b)],
                m[(i, j)]
            );
        }
    }
}

#[test]
fn estimate_is_eq_19_with_first_order_sigmas() {
    let x = SVector::<f64, 6>::new(2.0, 0.1, 0.06, 0.08, 1.9, 0.05);
    let mut p = SMatrix::<f64, 6, 6>::from_diagonal(&SVector::<f64, 6>::new(
        1e-4, 4e-4, 1e-5, 2e-5, 1e-3, 9e-4,
    ));
    p[(2, 4)] = 1e-6;
    p[(4, 2)] = 1e-6;
    let e = MotionEstimate::from_state(&x, &p);
    assert_eq!((e.z, e.z_dot, e.zd), (2.0, 0.1, 0.06));
    assert!((e.zd_dot - 0.08 * 1.9).abs() < 1e-15);
    assert!((e.zd_ddot + 0.06 * 1.9 * 1.9).abs() < 1e-15);
    assert!((e.amplitude - 0.1).abs() < 1e-15);
    assert!((e.phase - 0.06f64.atan2(0.08)).abs() < 1e-15);
    assert!((e.sigma_z - 1e-2).abs() < 1e-15);
    assert!((e.sigma_omega - 1e-3f64.sqrt()).abs() < 1e-15);
    // σ by numerical gradients of g through P.
    assert_eq!(e.accel_bias, 0.05);
    assert!((e.sigma_accel_bias - 0.03).abs() < 1e-15);
    let num = |g: &dyn Fn(&SVector<f64, 6>) -> f64| {
        let h = 1e-7;
        let grad = SVector::<f64, 6>::from_fn(|i, _| {
            let mut xp = x;
            xp[i] += h;
            let mut xm = x;
            xm[i] -= h;
            (g(&xp) - g(&xm)) / (2.0 * h)
        });
        grad.dot(&(p * grad)).sqrt()
    };
    let close = |a: f64, b: f64| (a - b).abs() < 1e-6 * b;
    assert!(close(e.sigma_zd_dot, num(&|x| x[3] * x[4])));
    assert!(close(e.sigma_zd_ddot, num(&|x| -x[2] * x[4] * x[4])));
    assert!(close(
        e.sigma_amplitude,
        num(&|x| (x[2] * x[2] + x[3] * x[3]).sqrt())
    ));
    assert!(close(e.sigma_phase, num(&|x| x[2].atan2(x[3]))));
    assert_eq!(e.platform.omega, 1.9);
    assert!((e.relative_distance() - 1.94).abs() < 1e-15);
    // A = 0: no NaN.
    let e0 = MotionEstimate::from_state(&SVector::<f64, 6>::new(0.0, 0.0, 0.0, 0.0, 1.0, 0.0), &p);
    assert!(e0.sigma_amplitude.is_finite() && e0.sigma_phase.is_finite());
}
