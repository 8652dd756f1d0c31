"""The filterpy reference model of quadland's platform UKF, shared by the agreement test
(test_ukf_filterpy.py) and the timing bench (benches/ukf_vs_filterpy.py).

Model (quadland_core's platform model, estimation/platform_model.rs: eq. 18 extended by
the accelerometer bias): x = [z, z_dot, s, c, omega, b], b the accelerometer bias (m/s^2),
so the true acceleration is the measured one minus b; discretised exactly over dt with the
measured vertical acceleration held constant; the measurement is y = z - s (the relative
distance). Process noise from densities, as the core's NoiseDensities::process_noise: the
accelerometer density q_a drives (z, z_dot) as a continuous white-noise acceleration, q_p
and q_omega are random walks of (s, c) and omega, q_b a random walk of b integrated
exactly through z_dot' = a - b.
"""

import math

import numpy as np
from filterpy.kalman import MerweScaledSigmaPoints, UnscentedKalmanFilter


N = 6  # the state's size


def fx(x, dt, accel=0.0):
    """The state after dt: (z, z_dot) integrate accel - b exactly, (s, c) rotate by
    omega*dt, omega and b are constant."""
    a = accel - x[5]
    sn, cs = math.sin(x[4] * dt), math.cos(x[4] * dt)
    return np.array(
        [
            x[0] + x[1] * dt + 0.5 * a * dt * dt,
            x[1] + a * dt,
            cs * x[2] + sn * x[3],
            -sn * x[2] + cs * x[3],
            x[4],
            x[5],
        ]
    )


def hx(x):
    """The relative distance y = z - s."""
    return np.array([x[0] - x[2]])


def process_noise(dt, accel, platform, omega, accel_bias):
    """Q(dt) from the noise densities accel (m/s^2/sqrt(Hz)), platform (m/sqrt(s)), omega
    (rad/s/sqrt(s)) and accel_bias (m/s^2/sqrt(s)). The bias random walk w_b enters
    z_dot' = a - b with a minus sign; integrating it exactly gives (written out here from
    the continuous model, not copied from the core) the b row -q_b^2 [dt^3/6, dt^2/2, ., dt]
    and q_b^2 [[dt^5/20, dt^4/8], [dt^4/8, dt^3/3]] added to the (z, z_dot) block."""
    q = np.zeros((N, N))
    qa = accel * accel
    q[0, 0] = qa * dt**3 / 3
    q[0, 1] = q[1, 0] = qa * dt**2 / 2
    q[1, 1] = qa * dt
    q[2, 2] = q[3, 3] = platform * platform * dt
    q[4, 4] = omega * omega * dt
    qb = accel_bias * accel_bias
    q[0, 0] += qb * dt**5 / 20
    q[0, 1] += qb * dt**4 / 8
    q[1, 0] = q[0, 1]
    q[1, 1] += qb * dt**3 / 3
    q[0, 5] = q[5, 0] = -qb * dt**3 / 6
    q[1, 5] = q[5, 1] = -qb * dt**2 / 2
    q[5, 5] = qb * dt
    return q


def filterpy_ukf(x0, P0, Q, R, dt, alpha=1.0, beta=2.0, kappa=0.0):
    """filterpy 2.0's UnscentedKalmanFilter with Merwe sigma points on this model; R is
    the relative-distance variance (m^2). Predict with `f.predict(dt=dt, accel=a)`."""
    pts = MerweScaledSigmaPoints(N, alpha=alpha, beta=beta, kappa=kappa)
    f = UnscentedKalmanFilter(dim_x=N, dim_z=1, dt=dt, hx=hx, fx=fx, points=pts)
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
