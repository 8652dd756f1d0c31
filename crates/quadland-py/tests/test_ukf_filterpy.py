"""PlatformUkf against an independent implementation: filterpy 2.0's UnscentedKalmanFilter
with MerweScaledSigmaPoints on the same model.

Alignment with the Rust filter (see quadland-core/src/ukf.rs):
* filterpy reuses the propagated sigma points in `update`; the Rust filter redraws them
  from (x-, P-). Before each filterpy update we set
  `ukf.sigmas_f = ukf.points_fn.sigma_points(ukf.x, ukf.P)`.
* the Rust filter symmetrises P after predict and update (rounding level); we do the same.
* gate=None (no outlier rejection).

Error measure, per step k (after the update):
    e_x(k) = ||x_rust - x_fp||_2 / ||x_fp||_2,   e_P(k) = ||P_rust - P_fp||_F / ||P_fp||_F,
and the test asserts max_k max(e_x(k), e_P(k)) <= 1e-9 over 3000 steps.
"""

import math

import numpy as np
import pytest

from filterpy.kalman import MerweScaledSigmaPoints, UnscentedKalmanFilter

import quadland


def fx(x, dt, a):
    sn, cs = math.sin(x[4] * dt), math.cos(x[4] * dt)
    return np.array(
        [
            x[0] + x[1] * dt + 0.5 * a * dt * dt,
            x[1] + a * dt,
            cs * x[2] + sn * x[3],
            -sn * x[2] + cs * x[3],
            x[4],
        ]
    )


def hx(x):
    return np.array([x[0] - x[2]])


def sym(P):
    return 0.5 * (P + P.T)


def run_comparison(alpha, beta, kappa, steps=3000, seed=1):
    r = np.random.default_rng(seed)
    dt = 0.02
    A, w, phi = 0.3, 1.9, 0.4
    x0 = np.array([1.0, 0.0, 0.1, 0.25, 1.6])
    P0 = np.diag([0.01, 0.01, 0.05, 0.05, 0.1])
    Q = np.diag([1e-6, 1e-5, 1e-5, 1e-5, 1e-6])
    R = 1e-4

    ours = quadland.PlatformUkf(x0, P0, Q, R, alpha=alpha, beta=beta, kappa=kappa, gate=None)
    pts = MerweScaledSigmaPoints(5, alpha=alpha, beta=beta, kappa=kappa)
    ref = UnscentedKalmanFilter(dim_x=5, dim_z=1, dt=dt, hx=hx, fx=fx, points=pts)
    ref.x = x0.copy()
    ref.P = P0.copy()
    ref.Q = Q.copy()
    ref.R = np.array([[R]])

    z, v = 1.0, 0.0
    worst = 0.0
    for k in range(steps):
        t = (k + 1) * dt
        a = 0.3 * math.sin(0.7 * t) + r.normal(0.0, 0.05)
        z += v * dt + 0.5 * a * dt * dt
        v += a * dt
        y = z - A * math.sin(w * t + phi) + r.normal(0.0, 0.01)

        ours.predict(dt, a)
        ref.predict(dt=dt, a=a)
        ref.P = sym(ref.P)
        ref.sigmas_f = ref.points_fn.sigma_points(ref.x, ref.P)
        inn = ours.update(y)
        ref.update(np.array([y]))
        ref.P = sym(ref.P)
        assert inn.accepted

        ex = np.linalg.norm(ours.x - ref.x) / np.linalg.norm(ref.x)
        eP = np.linalg.norm(ours.P - ref.P) / np.linalg.norm(ref.P)
        worst = max(worst, ex, eP)
    return worst, ours


@pytest.mark.parametrize("alpha,beta,kappa", [(1.0, 2.0, 0.0), (0.9, 2.0, 1.0)])
def test_agrees_with_filterpy(alpha, beta, kappa, record_property):
    worst, ours = run_comparison(alpha, beta, kappa)
    print(f"alpha={alpha} beta={beta} kappa={kappa}: max relative error {worst:.3e}")
    record_property("max_rel_err", worst)
    assert worst <= 1e-9, worst
    # and the filter actually converged to the platform (a sanity check of the test itself)
    e = ours.estimate()
    assert abs(e.omega - 1.9) < 0.05
    assert abs(e.amplitude - 0.3) < 0.03


def test_estimate_fields_match_state():
    x0 = np.array([1.0, 0.2, 0.1, 0.25, 1.6])
    u = quadland.PlatformUkf(x0, np.eye(5) * 0.01, np.zeros((5, 5)), np.array([[1e-4]]))
    e = u.estimate()
    assert e.z == 1.0 and e.z_dot == 0.2 and e.zd == 0.1
    assert e.zd_dot == pytest.approx(0.25 * 1.6)
    assert e.zd_ddot == pytest.approx(-0.1 * 1.6**2)
    assert e.amplitude == pytest.approx(math.hypot(0.1, 0.25))
    assert e.sigma_z == pytest.approx(0.1)
    assert e.platform.s == 0.1 and e.platform.omega == 1.6
    assert u.x.dtype == np.float64 and u.x.shape == (5,)
    assert u.P.dtype == np.float64 and u.P.shape == (5, 5)


def test_from_noise_densities_q_depends_on_dt():
    u = quadland.PlatformUkf.from_noise_densities(
        np.zeros(5), np.eye(5), accel=0.1, platform=0.01, omega=0.005, R=1e-4
    )
    q1, q2 = u.process_noise(0.01), u.process_noise(0.02)
    assert q1[1, 1] == pytest.approx(0.01 * 0.01)
    assert q2[1, 1] == pytest.approx(2 * q1[1, 1])
    assert q1[0, 0] == pytest.approx(0.01 * 0.01**3 / 3)


def test_gate_rejects_outlier_and_keeps_state():
    u = quadland.PlatformUkf(np.zeros(5), np.eye(5) * 1e-4, np.zeros((5, 5)), 1e-4)
    u.predict(0.01, 0.0)
    x, P = u.x, u.P
    inn = u.update(10.0)
    assert not inn.accepted and inn.nis > 16.0
    np.testing.assert_array_equal(u.x, x)
    np.testing.assert_array_equal(u.P, P)
