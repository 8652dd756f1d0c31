"""The filterpy reference model of quadland's platform UKF, shared by the agreement test
(test_ukf_filterpy.py) and the timing bench (benches/ukf_vs_filterpy.py).

Model (quadland_core's platform model, eq. 18): x = [z, z_dot, s, c, omega], discretised
exactly over dt with the measured vertical acceleration held constant; the measurement is
y = z - s (the relative distance). Process noise from densities, as the core's
NoiseDensities::process_noise: the accelerometer density q_a drives (z, z_dot) as a
continuous white-noise acceleration, q_p and q_omega are random walks of (s, c) and omega.
"""

import math

import numpy as np
from filterpy.kalman import MerweScaledSigmaPoints, UnscentedKalmanFilter


def fx(x, dt, accel=0.0):
    """The state after dt: (z, z_dot) integrate accel exactly, (s, c) rotate by omega*dt."""
    sn, cs = math.sin(x[4] * dt), math.cos(x[4] * dt)
    return np.array(
        [
            x[0] + x[1] * dt + 0.5 * accel * dt * dt,
            x[1] + accel * dt,
            cs * x[2] + sn * x[3],
            -sn * x[2] + cs * x[3],
            x[4],
        ]
    )


def hx(x):
    """The relative distance y = z - s."""
    return np.array([x[0] - x[2]])


def process_noise(dt, accel, platform, omega):
    """Q(dt) from the noise densities accel (m/s^2/sqrt(Hz)), platform (m/sqrt(s)) and
    omega (rad/s/sqrt(s))."""
    q = np.zeros((5, 5))
    qa = accel * accel
    q[0, 0] = qa * dt**3 / 3
    q[0, 1] = q[1, 0] = qa * dt**2 / 2
    q[1, 1] = qa * dt
    q[2, 2] = q[3, 3] = platform * platform * dt
    q[4, 4] = omega * omega * dt
    return q


def filterpy_ukf(x0, P0, Q, R, dt, alpha=1.0, beta=2.0, kappa=0.0):
    """filterpy 2.0's UnscentedKalmanFilter with Merwe sigma points on this model; R is
    the relative-distance variance (m^2). Predict with `f.predict(dt=dt, accel=a)`."""
    pts = MerweScaledSigmaPoints(5, alpha=alpha, beta=beta, kappa=kappa)
    f = UnscentedKalmanFilter(dim_x=5, dim_z=1, dt=dt, hx=hx, fx=fx, points=pts)
    f.x = np.array(x0, dtype=float)
    f.P = np.array(P0, dtype=float)
    f.Q = np.array(Q, dtype=float)
    f.R = np.array([[R]])
    return f


def sym(P):
    return 0.5 * (P + P.T)


def align_after_predict(f):
    """Makes filterpy's update the one quadland runs: quadland symmetrises P after predict
    and redraws the update's sigma points from (x-, P-), where filterpy reuses the
    propagated ones."""
    f.P = sym(f.P)
    f.sigmas_f = f.points_fn.sigma_points(f.x, f.P)


def align_after_update(f):
    """quadland symmetrises P after the update too (rounding level)."""
    f.P = sym(f.P)
