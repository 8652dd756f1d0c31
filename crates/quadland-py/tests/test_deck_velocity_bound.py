"""scripts/deck_velocity_bound.py: the lower bound on the relative-velocity error.

The README's and docs/real-seas.md's claim that ≥ 99 % soft is at the sensor's limit rests
on this script, so its pieces are checked against what must hold whatever the sea:
the state-space fit has the spectrum's velocity variance, the Kalman bound is below the
actual error of any other linear filter, and the Lyapunov computation of a filter's actual
error agrees with a simulation of that filter on the fitted deck.
"""

import math
import pathlib
import subprocess
import sys

import numpy as np
import pytest
import scipy.linalg as sl

SCRIPTS = pathlib.Path(__file__).resolve().parents[3] / "scripts"
sys.path.insert(0, str(SCRIPTS))
import deck_velocity_bound as dvb  # noqa: E402

SEAS = [(1.0, 5.0, 3.3), (0.5, 8.0, 3.3), (0.3, 4.0, 1.0), (1.5, 12.0, 7.0)]


@pytest.mark.parametrize("hs,tp,gamma", SEAS)
def test_the_fit_has_the_spectrums_velocity_variance(hs, tp, gamma):
    # 28 modes over a factor 8 of frequency: the fit's density differs from JONSWAP's
    # in the peak's shoulders; 3 % in σ(ż_d) is ≈ 6 % in variance, about the worst
    # relative density error of the fit near the peak.
    m = dvb.DeckModel(hs, tp, gamma)
    assert m.sigma_v_model() == pytest.approx(m.sigma_v_spectrum, rel=0.03)


@pytest.mark.parametrize("hs,tp,gamma", SEAS)
def test_the_bound_is_below_every_white_jerk_filter(hs, tp, gamma):
    # The Kalman filter of the true model minimises the error variance over all linear
    # filters of the same measurements; the white-jerk filter is one of them, at any q_j.
    lb = dvb.bound(hs, tp, gamma)
    for q_j in (0.1, 0.5, 2.0, 10.0):
        actual, _ = dvb.white_jerk_error(hs, tp, gamma, q_j)
        assert lb < actual, (q_j, lb, actual)


def test_a_calmer_sea_or_a_better_sensor_gives_a_smaller_bound():
    base = dvb.bound(1.0, 5.0, 3.3)
    assert dvb.bound(0.5, 5.0, 3.3) < base
    assert dvb.bound(1.0, 5.0, 3.3, sigma_r=0.002) < base
    assert dvb.bound(1.0, 5.0, 3.3, rate=400.0) < base


def test_the_lyapunov_error_matches_a_simulated_filter():
    # Simulate the fitted deck and the white-jerk filter for 400 s at 100 Hz and compare
    # the RMS velocity error with the stationary Lyapunov value. The error is correlated
    # over ≈ 1 s, so 400 s hold ≈ 400 independent samples: the variance is known to
    # √(2/400) ≈ 7 %, σ to ≈ 3.5 %; 12 % is 3.5 of those.
    hs, tp, gamma, q_j, sig, rate = 1.0, 5.0, 3.3, 0.5, 0.005, 100.0
    actual, _ = dvb.white_jerk_error(hs, tp, gamma, q_j, sig, rate)
    m = dvb.DeckModel(hs, tp, gamma)
    dt = 1.0 / rate
    f, qd = m.discrete(dt)
    rng = np.random.default_rng(7)
    lq = np.linalg.cholesky(qd + 1e-30 * np.eye(m.n))
    ff = np.array([[1, dt, dt * dt / 2], [0, 1, dt], [0, 0, 1]])
    qf = q_j**2 * np.array(
        [
            [dt**5 / 20, dt**4 / 8, dt**3 / 6],
            [dt**4 / 8, dt**3 / 3, dt**2 / 2],
            [dt**3 / 6, dt**2 / 2, dt],
        ]
    )
    x = np.linalg.cholesky(
        sl.solve_discrete_lyapunov(f, qd) + 1e-30 * np.eye(m.n)
    ) @ rng.standard_normal(m.n)
    xh, p = np.zeros(3), np.diag([1.0, 1.0, 1.0])
    errs = []
    steps = int(400 * rate)
    for k in range(steps + 2000):
        x = f @ x + lq @ rng.standard_normal(m.n)
        y = m.height @ x + sig * rng.standard_normal()
        xh, p = ff @ xh, ff @ p @ ff.T + qf
        s = p[0, 0] + sig * sig
        kg = p[:, 0] / s
        xh = xh + kg * (y - xh[0])
        p = p - np.outer(kg, p[0, :])
        if k >= 2000:  # 20 s for the filter's transient
            errs.append(m.velocity @ x - xh[1])
    rms = math.sqrt(np.mean(np.square(errs)))
    assert rms == pytest.approx(actual, rel=0.12)


def test_the_command_line_prints_the_bound():
    out = subprocess.run(
        [sys.executable, str(SCRIPTS / "deck_velocity_bound.py"), "--sea", "1.0", "5", "3.3"],
        capture_output=True,
        text=True,
        check=True,
    ).stdout
    assert "sigma_LB of y-dot" in out
