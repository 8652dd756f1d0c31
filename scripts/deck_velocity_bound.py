#!/usr/bin/env python3
"""How well can the relative velocity ẏ be known on a random sea?  A lower bound.

The terminal descent closes the last centimetres on the relative velocity ẏ = ż − ż_d, so
the contact speed is the approach speed plus the error of ẏ. This script computes the
smallest error any causal estimator can have, given the campaign's range sensor, for a
JONSWAP deck, under assumptions that all favour the estimator:

* the vehicle's own motion z is known exactly (a perfect accelerometer), so the range
  y = z − z_d + n measures the deck height z_d with white noise n (σ_r, at f_r);
* the deck's spectrum is known exactly (H_s, T_p, γ, and the band [0.5, 4]·f_p the
  simulator draws its components from);
* no latency, no dropouts, no bias, a controller that tracks perfectly.

The spectrum is written as a sum of M lightly damped second-order modes driven by white
noise (x'' + 2ζω_i x' + ω_i² x = w_i, ω_i log-spaced over the band, ζ so that neighbouring
modes overlap, intensities by non-negative least squares on the density); the fit's
velocity variance is checked against the spectrum's. The steady-state Kalman filter of that
model (discrete Riccati equation at f_r) is the best causal linear estimator, and for a
Gaussian sea (a sum of many random-phase components) the best estimator of any kind; its
posterior σ of ż_d is the bound σ_LB. Landing at a moment of one's choosing does not beat
it: for a Gaussian process the error variance does not depend on the measured values.

The same machinery gives the *actual* error of a suboptimal filter run on that deck: the
white-jerk filter of `RelativeObserver` (deck acceleration as a random walk with density
q_j), whose joint truth-and-filter covariance is a discrete Lyapunov equation.

Usage:
    python scripts/deck_velocity_bound.py --sea 1.0 5 3.3      # one sea: H_s T_p γ
    python scripts/deck_velocity_bound.py --csv out/sweep-sea-campaign-proposed-1.csv
    python scripts/deck_velocity_bound.py --csv … --jerk-factor 120   # the best q_j factor
The CSV form (a `quadland sweep` CSV) prints, for the runs inside the envelope, the
distribution of σ_LB, the fraction of seas where even σ_LB exceeds the start rule's
budget (`approach` + 2σ within the soft bound, the loop's start rule), the ideal soft
fraction with and without that rule, and σ_LB by outcome and reason.
"""

from __future__ import annotations

import argparse
import csv
import math
import sys
from collections import defaultdict

import numpy as np
import scipy.linalg as sl
import scipy.optimize as so

G = 9.81
#: Soft contact bound, m/s (the campaign's soft class).
SOFT = 0.15


def jonswap_shape(f: np.ndarray, fp: float, gamma: float) -> np.ndarray:
    """The unnormalised JONSWAP shape, as `crates/quadland-sim/src/platform.rs`."""
    sigma = np.where(f <= fp, 0.07, 0.09)
    r = np.exp(-((f - fp) ** 2) / (2 * sigma * sigma * fp * fp))
    return G * G * (2 * np.pi) ** -4 * f**-5 * np.exp(-1.25 * (fp / f) ** 4) * gamma**r


def spectrum(hs: float, tp: float, gamma: float, f: np.ndarray) -> np.ndarray:
    """S(f), m²/Hz: scaled to m0 = (H_s/4)² over [0.2, 60]·f_p, zero outside the
    simulator's band [0.5, 4]·f_p (as it samples the components)."""
    fp = 1.0 / tp
    ff = np.linspace(0.2 * fp, 60 * fp, 20001)
    m0 = np.trapezoid(jonswap_shape(ff, fp, gamma), ff)
    s = (hs / 4) ** 2 / m0 * jonswap_shape(f, fp, gamma)
    s[(f < 0.5 * fp) | (f > 4 * fp)] = 0.0
    return s


class DeckModel:
    """A state-space fit of the JONSWAP deck: M modes, state [x_1, ẋ_1, …, x_M, ẋ_M]."""

    def __init__(self, hs: float, tp: float, gamma: float, modes: int = 28):
        fp = 1.0 / tp
        f = np.linspace(0.45 * fp, 4.2 * fp, 3000)
        s = spectrum(hs, tp, gamma, f)
        w = 2 * np.pi * np.geomspace(0.5 * fp, 4 * fp, modes)
        zeta = 0.5 * math.log(4 / 0.5) / (modes - 1)
        nu = 2 * np.pi * f
        basis = np.array([1 / ((wi * wi - nu**2) ** 2 + (2 * zeta * wi * nu) ** 2) for wi in w]).T
        scale = float(np.max(s))
        q, _ = so.nnls(basis / scale, s / scale)
        # One-sided S(f) [m²/Hz] of a mode driven by white noise of intensity q_c is
        # 2·q_c/|ω² − ν² + 2iζων|², so q_c = q/2.
        n = 2 * modes
        a = np.zeros((n, n))
        qc = np.zeros((n, n))
        for i, wi in enumerate(w):
            a[2 * i, 2 * i + 1] = 1.0
            a[2 * i + 1, 2 * i] = -wi * wi
            a[2 * i + 1, 2 * i + 1] = -2 * zeta * wi
            qc[2 * i + 1, 2 * i + 1] = q[i] / 2
        self.a, self.qc, self.n = a, qc, n
        self.height = np.zeros(n)
        self.height[0::2] = 1.0
        self.velocity = np.zeros(n)
        self.velocity[1::2] = 1.0
        self.sigma_v_spectrum = math.sqrt(np.trapezoid(s * nu**2, f))
        self.sigma_a_spectrum = math.sqrt(np.trapezoid(s * nu**4, f))

    def sigma_v_model(self) -> float:
        """σ(ż_d) of the fitted model (stationary Lyapunov solution)."""
        p = sl.solve_continuous_lyapunov(self.a, -self.qc)
        return math.sqrt(self.velocity @ p @ self.velocity)

    def discrete(self, dt: float) -> tuple[np.ndarray, np.ndarray]:
        """F, Q_d over dt (Van Loan)."""
        n = self.n
        z = np.zeros((2 * n, 2 * n))
        z[:n, :n] = -self.a
        z[:n, n:] = self.qc
        z[n:, n:] = self.a.T
        e = sl.expm(z * dt)
        f = e[n:, n:].T
        return f, f @ e[:n, n:]


def bound(hs: float, tp: float, gamma: float, sigma_r: float = 0.005, rate: float = 100.0) -> float:
    """σ_LB: the posterior σ of ż_d of the optimal filter, m/s."""
    m = DeckModel(hs, tp, gamma)
    f, qd = m.discrete(1.0 / rate)
    h = m.height[None, :]
    p = sl.solve_discrete_are(f.T, h.T, qd, np.array([[sigma_r**2]]))
    s = float((h @ p @ h.T)[0, 0]) + sigma_r**2
    ph = p @ h.T
    post = p - ph @ ph.T / s
    return math.sqrt(m.velocity @ post @ m.velocity)


def white_jerk_error(
    hs: float, tp: float, gamma: float, q_j: float, sigma_r: float = 0.005, rate: float = 100.0
) -> tuple[float, float]:
    """(actual, claimed) σ of ż_d for the white-jerk filter with jerk density `q_j`
    (m/s³/√Hz) run on the JONSWAP deck: the truth and the filter's estimate as one linear
    system, its stationary covariance by a discrete Lyapunov equation."""
    m = DeckModel(hs, tp, gamma)
    dt = 1.0 / rate
    f, qd = m.discrete(dt)
    ff = np.array([[1, dt, dt * dt / 2], [0, 1, dt], [0, 0, 1]])
    qf = q_j**2 * np.array(
        [
            [dt**5 / 20, dt**4 / 8, dt**3 / 6],
            [dt**4 / 8, dt**3 / 3, dt**2 / 2],
            [dt**3 / 6, dt**2 / 2, dt],
        ]
    )
    hf = np.array([[1.0, 0.0, 0.0]])
    r = sigma_r**2
    p = sl.solve_discrete_are(ff.T, hf.T, qf, np.array([[r]]))
    s = float((hf @ p @ hf.T)[0, 0]) + r
    k = p @ hf.T / s
    claimed = math.sqrt(p[1, 1] - (p @ hf.T @ hf @ p)[1, 1] / s)
    n = m.n
    ht = m.height[None, :]
    a = np.zeros((n + 3, n + 3))
    a[:n, :n] = f
    a[n:, :n] = k @ ht @ f
    a[n:, n:] = (np.eye(3) - k @ hf) @ ff
    bw = np.zeros((n + 3, n))
    bw[:n, :] = np.eye(n)
    bw[n:, :] = k @ ht
    bv = np.zeros((n + 3, 1))
    bv[n:, 0] = k[:, 0]
    x = sl.solve_discrete_lyapunov(a, bw @ qd @ bw.T + r * bv @ bv.T)
    c = np.zeros(n + 3)
    c[:n] = m.velocity
    c[n + 1] = -1.0
    return math.sqrt(c @ x @ c), claimed


def gauss_markov_jerk(hs: float, tp: float) -> float:
    """The single-sinusoid (Gauss–Markov) deck-jerk density Â·ω^2.5 the Lander derives
    from the UKF's deck, with Â = H_s/(2√2) (the amplitude of a sinusoid of the sea's
    variance) and ω = 2π/T_p, m/s³/√Hz."""
    return hs / (2 * math.sqrt(2)) * (2 * math.pi / tp) ** 2.5


def best_jerk_factor(hs: float, tp: float, gamma: float, sigma_r: float = 0.005, rate: float = 100.0) -> tuple[float, float]:
    """(k, error): the factor k on [`gauss_markov_jerk`] whose white-jerk filter has the
    smallest actual σ of ż_d on this sea, and that σ."""
    q0 = gauss_markov_jerk(hs, tp)
    res = so.minimize_scalar(
        lambda lk: white_jerk_error(hs, tp, gamma, q0 * math.exp(lk), sigma_r, rate)[0],
        bounds=(-2.0, 3.0),
        method="bounded",
        options={"xatol": 0.02},
    )
    return math.exp(res.x), float(res.fun)


def phi(x: float) -> float:
    return 0.5 * (1 + math.erf(x / math.sqrt(2)))


def campaign(path: str, sigma_r: float, rate: float, approach: float, budget: float, jerk_factor: int) -> None:
    rows = [r for r in csv.DictReader(open(path, newline="")) if r["envelope"] == "inside"]
    if jerk_factor:
        ks = np.array([best_jerk_factor(float(r["hs"]), float(r["tp"]), float(r["gamma"]), sigma_r, rate)[0] for r in rows[:jerk_factor]])
        q = np.quantile(ks, [0.1, 0.5, 0.9])
        print(
            f"best deck-jerk factor over the first {len(ks)} runs inside the envelope "
            f"(on the density A*w^2.5): p10 {q[0]:.2f}  p50 {q[1]:.2f}  p90 {q[2]:.2f}"
        )
        return
    if not rows:
        sys.exit(f"{path}: no runs inside the envelope")
    lb = np.array([bound(float(r["hs"]), float(r["tp"]), float(r["gamma"]), sigma_r, rate) for r in rows])
    q = np.quantile(lb, [0.5, 0.9, 0.95, 0.99, 1.0])
    print(f"{len(rows)} runs inside the envelope of {path}; range {sigma_r * 1e3:g} mm at {rate:g} Hz")
    print("sigma_LB of y-dot, m/s: p50 %.4f  p90 %.4f  p95 %.4f  p99 %.4f  max %.4f" % tuple(q))
    print(
        f"seas where even the ideal estimator fails the start rule "
        f"({approach:g} + 2 sigma <= {SOFT:g}, sigma <= {budget:.4f}): {np.mean(lb > budget):.1%}"
    )
    ruled = np.mean([phi((SOFT - approach) / s) if s <= budget else 0.0 for s in lb])
    print(f"ideal soft fraction under the start rule (the rest declined) at {approach:g} m/s: {ruled:.2%}")
    for v in sorted({0.0, 0.02, approach}):
        ideal = np.mean([phi((SOFT - v) / s) for s in lb])
        print(f"ideal soft fraction, landing every run at a {v:g} m/s approach: {ideal:.2%}")
    groups: dict[tuple[str, str], list[float]] = defaultdict(list)
    for r, s in zip(rows, lb):
        why = r["reason"] if r["outcome"] in ("declined", "aborted") else ""
        groups[(r["outcome"], why)].append(s)
    print(f"\n{'outcome':<10} {'reason':<58} {'runs':>5} {'p50':>7} {'max':>7} {'>budget':>8}")
    for (o, why), v in sorted(groups.items(), key=lambda kv: -len(kv[1])):
        a = np.array(v)
        print(f"{o:<10} {why[:58]:<58} {len(a):>5} {np.median(a):>7.4f} {a.max():>7.4f} {np.mean(a > budget):>8.0%}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    g = ap.add_mutually_exclusive_group(required=True)
    g.add_argument("--sea", nargs=3, type=float, metavar=("HS", "TP", "GAMMA"), help="one JONSWAP sea")
    g.add_argument("--csv", help="a `quadland sweep` CSV: σ_LB for every run inside the envelope")
    ap.add_argument("--range-sigma", type=float, default=0.005, help="range noise σ, m (default 0.005)")
    ap.add_argument("--range-rate", type=float, default=100.0, help="range rate, Hz (default 100)")
    ap.add_argument("--approach", type=float, default=0.04, help="approach (flare) speed, m/s (default 0.04)")
    ap.add_argument(
        "--jerk-factor",
        type=int,
        default=0,
        metavar="N",
        help="with --csv: instead, the white-jerk density factor that minimises the error, over the first N runs inside",
    )
    a = ap.parse_args()
    budget = (SOFT - a.approach) / 2
    if a.sea:
        hs, tp, gamma = a.sea
        m = DeckModel(hs, tp, gamma)
        lb = bound(hs, tp, gamma, a.range_sigma, a.range_rate)
        print(
            f"H_s {hs:g} m, T_p {tp:g} s, gamma {gamma:g}: 2 sigma(z_d') {2 * m.sigma_v_spectrum:.3f} m/s "
            f"(fit {2 * m.sigma_v_model():.3f}), 2 sigma(z_d'') {2 * m.sigma_a_spectrum:.3f} m/s^2"
        )
        print(f"sigma_LB of y-dot: {lb:.4f} m/s (start-rule budget {budget:.4f})")
        q0 = gauss_markov_jerk(hs, tp)
        for k in (1.0, 2.0, 3.0, 5.0):
            act, cl = white_jerk_error(hs, tp, gamma, k * q0, a.range_sigma, a.range_rate)
            print(f"white-jerk filter q_j = {k:g} x {q0:.3f}: actual {act:.4f}, claimed {cl:.4f}")
        k, e = best_jerk_factor(hs, tp, gamma, a.range_sigma, a.range_rate)
        print(f"best factor on A*w^2.5: {k:.2f} (actual {e:.4f})")
    else:
        campaign(a.csv, a.range_sigma, a.range_rate, a.approach, budget, a.jerk_factor)


if __name__ == "__main__":
    main()
