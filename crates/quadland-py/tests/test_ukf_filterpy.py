"""PlatformUkf against an independent implementation: filterpy 2.0's UnscentedKalmanFilter
with MerweScaledSigmaPoints on the same 6-state model x = [z, z_dot, s, c, omega, b]
including the accelerometer-bias state b (filterpy_model.py, shared with the bench).

Alignment with the Rust filter (quadland-core/src/estimation/ukf.rs), in filterpy_model:
* filterpy reuses the propagated sigma points in `update`; the Rust filter redraws them
  from (x-, P-): `align_after_predict` redraws them before each filterpy update.
* the Rust filter symmetrises P after predict and update (rounding level); so do we.
* gate=None (no outlier rejection).

Error measure, per step k (after the update):
    e_x(k) = ||x_rust - x_fp||_2 / ||x_fp||_2,   e_P(k) = ||P_rust - P_fp||_F / ||P_fp||_F,
and the test asserts max_k max(e_x(k), e_P(k)) <= 1e-9 over 3000 steps. The two filters
do the same arithmetic in a different order, so they differ by rounding (1e-16 per
operation) amplified by the conditioning of the updates; 1e-9 leaves that room and is far
below any modelling difference (a missing bias term moves x by ~1e-3 within a few steps).

The simulated accelerometer reads the true acceleration plus a constant bias B, so the bias
state is exercised (not held at 0): both filters must learn it the same way.
"""

import math

import numpy as np
import pytest

import quadland
from filterpy_model import (
    align_after_predict,
    align_after_update,
    filterpy_ukf,
    fx,
    process_noise,
)

B = 0.08  # the simulated accelerometer bias, m/s^2


def run_comparison(alpha, beta, kappa, steps=3000, seed=1):
    r = np.random.default_rng(seed)
    dt = 0.02
    A, w, phi = 0.3, 1.9, 0.4
    x0 = np.array([1.0, 0.0, 0.1, 0.25, 1.6, 0.0])
    P0 = np.diag([0.01, 0.01, 0.05, 0.05, 0.1, 0.01])
    Q = np.diag([1e-6, 1e-5, 1e-5, 1e-5, 1e-6, 1e-8])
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

        ours.predict(dt, a + B)
        ref.predict(dt=dt, accel=a + B)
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
    # and the filter actually converged to the platform and the bias (a sanity check of the
    # test itself: agreement of two filters that learned nothing would prove little)
    e = ours.estimate()
    assert abs(e.omega - 1.9) < 0.05
    assert abs(e.amplitude - 0.3) < 0.03
    # 4 sigma of the filter's own bias uncertainty (about 0.004 m/s^2 here): a consistent
    # filter is outside it with probability 6e-5
    assert abs(e.accel_bias - B) < 4 * e.sigma_accel_bias


def test_bias_enters_the_model():
    # fx against the core's propagation for one step from a state with b != 0: the bias is
    # subtracted from the measured acceleration (z and z_dot), and nothing else moves it.
    x0 = np.array([1.0, 0.2, 0.1, 0.25, 1.6, 0.3])
    u = quadland.PlatformUkf(x0, np.eye(6) * 1e-6, np.zeros((6, 6)), 1e-4, gate=None)
    u.predict(0.05, 1.0)
    # P is tiny, so the sigma-point mean equals the propagated mean to O(P) = 1e-6 * curvature
    np.testing.assert_allclose(u.x, fx(x0, 0.05, 1.0), rtol=0, atol=1e-9)
    assert u.x[1] == pytest.approx(0.2 + (1.0 - 0.3) * 0.05, abs=1e-12)


def test_estimate_fields_match_state():
    x0 = np.array([1.0, 0.2, 0.1, 0.25, 1.6, -0.05])
    u = quadland.PlatformUkf(x0, np.eye(6) * 0.01, np.zeros((6, 6)), np.array([[1e-4]]))
    e = u.estimate()
    assert e.z == 1.0 and e.z_dot == 0.2 and e.zd == 0.1
    assert e.zd_dot == pytest.approx(0.25 * 1.6)
    assert e.zd_ddot == pytest.approx(-0.1 * 1.6**2)
    assert e.amplitude == pytest.approx(math.hypot(0.1, 0.25))
    assert e.sigma_z == pytest.approx(0.1)
    assert e.platform.s == 0.1 and e.platform.omega == 1.6
    assert e.accel_bias == -0.05 and e.sigma_accel_bias == pytest.approx(0.1)
    assert u.x.dtype == np.float64 and u.x.shape == (6,)
    assert u.P.dtype == np.float64 and u.P.shape == (6, 6)


def test_five_state_input_is_refused():
    # The filter is 6-state; a 5-state x0 is not silently padded (P0 must be positive
    # definite, so b would be estimated, and the sigma-point weights depend on n: it would
    # not be the paper's 5-state filter).
    with pytest.raises(ValueError, match=r"x0.*shape \[6\].*accelerometer bias"):
        quadland.PlatformUkf(np.zeros(5), np.eye(5), np.zeros((5, 5)), 1e-4)
    with pytest.raises(ValueError, match=r"P0.*shape \[6, 6\]"):
        quadland.PlatformUkf(np.zeros(6), np.eye(5), np.zeros((6, 6)), 1e-4)


def test_latency_and_platform_prediction():
    x0 = np.array([1.0, 0.0, 0.1, 0.25, 1.6, 0.0])
    P0 = np.diag([0.01, 0.01, 0.04, 0.05, 0.1, 0.01])
    u = quadland.PlatformUkf(x0, P0, np.zeros((6, 6)), 1e-4, latency=0.02)
    assert u.latency == 0.02
    with pytest.raises(ValueError, match="latency"):
        quadland.PlatformUkf(x0, P0, np.zeros((6, 6)), 1e-4, latency=0.5)
    # horizon 0: z_d = s is linear in the state, so its unscented sigma is exact: sqrt(P_ss)
    p, s_zd, s_zd_dot = u.predict_platform(0.0)
    assert p.s == 0.1 and p.c == 0.25 and p.omega == 1.6
    assert s_zd == pytest.approx(0.2, rel=1e-12)
    assert s_zd_dot > 0
    # a later horizon is the mean rotated by omega * h (PlatformState.advanced)
    q, _, _ = u.predict_platform(0.5)
    assert q.zd == pytest.approx(p.advanced(0.5).zd, rel=1e-12)
    with pytest.raises(ValueError, match="horizon"):
        u.predict_platform(-1.0)


def test_from_noise_densities_q_depends_on_dt():
    u = quadland.PlatformUkf.from_noise_densities(
        np.zeros(6), np.eye(6), accel=0.1, platform=0.01, omega=0.005, accel_bias=0.02, R=1e-4
    )
    q1, q2 = u.process_noise(0.01), u.process_noise(0.02)
    # the reference model's Q(dt) (the closed form of the continuous white-noise model,
    # bias terms included); rtol 1e-12: the same closed form, summed in another order
    for dt, q in ((0.01, q1), (0.02, q2)):
        np.testing.assert_allclose(q, process_noise(dt, 0.1, 0.01, 0.005, 0.02), rtol=1e-12, atol=0)
    assert q1[5, 5] == pytest.approx(0.02**2 * 0.01)
    assert q1[1, 5] < 0  # the bias enters z_dot' = a - b with a minus sign
    assert q1[1, 1] == pytest.approx(0.1**2 * 0.01 + 0.02**2 * 0.01**3 / 3)
    assert q2[1, 1] == pytest.approx(0.1**2 * 0.02 + 0.02**2 * 0.02**3 / 3)
    assert q1[0, 0] == pytest.approx(0.1**2 * 0.01**3 / 3 + 0.02**2 * 0.01**5 / 20)


def test_gate_rejects_outlier_and_keeps_state():
    u = quadland.PlatformUkf(np.zeros(6), np.eye(6) * 1e-4, np.zeros((6, 6)), 1e-4)
    u.predict(0.01, 0.0)
    x, P = u.x, u.P
    inn = u.update(10.0)
    assert not inn.accepted and inn.nis > 16.0
    np.testing.assert_array_equal(u.x, x)
    np.testing.assert_array_equal(u.P, P)
