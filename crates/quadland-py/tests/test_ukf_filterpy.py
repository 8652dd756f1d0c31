"""PlatformUkf against an independent implementation: filterpy 2.0's UnscentedKalmanFilter
with MerweScaledSigmaPoints on the same model (filterpy_model.py, shared with the bench).

Alignment with the Rust filter (quadland-core/src/estimation/ukf.rs), in filterpy_model:
* filterpy reuses the propagated sigma points in `update`; the Rust filter redraws them
  from (x-, P-): `align_after_predict` redraws them before each filterpy update.
* the Rust filter symmetrises P after predict and update (rounding level); so do we.
* gate=None (no outlier rejection).

Error measure, per step k (after the update):
    e_x(k) = ||x_rust - x_fp||_2 / ||x_fp||_2,   e_P(k) = ||P_rust - P_fp||_F / ||P_fp||_F,
and the test asserts max_k max(e_x(k), e_P(k)) <= 1e-9 over 3000 steps.
"""

import math

import numpy as np
import pytest

import quadland
from filterpy_model import align_after_predict, align_after_update, filterpy_ukf, process_noise


def run_comparison(alpha, beta, kappa, steps=3000, seed=1):
    r = np.random.default_rng(seed)
    dt = 0.02
    A, w, phi = 0.3, 1.9, 0.4
    x0 = np.array([1.0, 0.0, 0.1, 0.25, 1.6])
    P0 = np.diag([0.01, 0.01, 0.05, 0.05, 0.1])
    Q = np.diag([1e-6, 1e-5, 1e-5, 1e-5, 1e-6])
    R = 1e-4

    ours = quadland.PlatformUkf(x0, P0, Q, R, alpha=alpha, beta=beta, kappa=kappa, gate=None)
    ref = filterpy_ukf(x0, P0, Q, R, dt, alpha=alpha, beta=beta, kappa=kappa)

    z, v = 1.0, 0.0
    worst = 0.0
    for k in range(steps):
        t = (k + 1) * dt
        a = 0.3 * math.sin(0.7 * t) + r.normal(0.0, 0.05)
        z += v * dt + 0.5 * a * dt * dt
        v += a * dt
        y = z - A * math.sin(w * t + phi) + r.normal(0.0, 0.01)

        ours.predict(dt, a)
        ref.predict(dt=dt, accel=a)
        align_after_predict(ref)
        inn = ours.update(y)
        ref.update(np.array([y]))
        align_after_update(ref)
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
    # the reference model's Q(dt) (the closed form of the continuous white-noise model)
    for dt, q in ((0.01, q1), (0.02, q2)):
        np.testing.assert_allclose(q, process_noise(dt, 0.1, 0.01, 0.005), rtol=1e-12, atol=0)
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
