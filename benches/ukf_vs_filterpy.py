#!/usr/bin/env python3
"""Time quadland's UKF predict+update against filterpy 2.0's on the same 6-state model.

Model: crates/quadland-py/tests/filterpy_model.py (shared with the agreement test
test_ukf_filterpy.py): x = [z, z_dot, s, c, omega, b] (eq. 18 plus the accelerometer bias
b), exact discretisation with the measured acceleration held over dt; y = z - s. The filter
is configured like the Lander's, i.e. `EstimatorConfig::default()` (the Rust probe's
`common::platform_ukf` uses the same): Merwe sigma points alpha = 1, beta = 2, kappa = 0;
R = range_sigma^2 = 0.01^2; Q(dt) from the noise densities q_a = 0.01 m/s^2/sqrt(Hz),
q_p = 0.01 m/sqrt(s), q_omega = 0.005 rad/s/sqrt(s), q_b = 1e-4 m/s^2/sqrt(s). With
`quadland` installed these values are read from the core (`LanderConfig().to_dict()`), so
they cannot drift from it; the literals below are the fallback without it. x0 = the truth
below (b = 0), P0 = 1e-3 I. Data: a hover at 3 m over the paper's platform,
y_k = 3 - 0.1 sin(2 pi 0.3 k dt) + N(0, 0.01^2), accel = 0, dt = 0.01 s.

In the same run it times:
  1. filterpy 2.0 UnscentedKalmanFilter (pure Python + NumPy);
  2. the Rust step: `cargo bench --bench probe -- ukf N` (best of 5, plain timer, f64);
  3. quadland's Python binding `quadland.PlatformUkf.from_noise_densities`, when
     `quadland` is installed; otherwise this part is reported as skipped.
and prints the ratios. Usage (from the repository root):
  .venv/bin/python benches/ukf_vs_filterpy.py [--steps N] [--rust-steps M]
"""

import argparse
import json
import os
import re
import subprocess
import sys
import time

import numpy as np

DT = 0.01
W = 2 * np.pi * 0.3
X0 = np.array([3.0, 0.0, 0.0, 0.1, W, 0.0])
P0 = np.eye(6) * 1e-3


def estimator_defaults():
    """(q_a, q_p, q_omega, q_b, R, (alpha, beta, kappa)) of EstimatorConfig::default()."""
    try:
        import quadland
    except ImportError:
        # EstimatorConfig::default() (crates/quadland-core/src/supervisor/config.rs)
        return 0.01, 0.01, 0.005, 1e-4, 0.01**2, (1.0, 2.0, 0.0)
    e = quadland.LanderConfig().to_dict()["estimator"]
    n, s = e["noise"], e["sigma"]
    return (n["accel"], n["platform"], n["omega"], n["accel_bias"], e["range_sigma"] ** 2,
            (s["alpha"], s["beta"], s["kappa"]))


QA, QP, QW, QB, R, (ALPHA, BETA, KAPPA) = estimator_defaults()
ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "crates", "quadland-py", "tests"))
from filterpy_model import filterpy_ukf, process_noise  # noqa: E402


def measurements(n, seed=11):
    rng = np.random.default_rng(seed)
    k = np.arange(n)
    return 3.0 - 0.1 * np.sin(W * k * DT) + rng.normal(0.0, 0.01, n)


def best_of(fn, repeats):
    best = float("inf")
    out = None
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best, out


def time_filterpy(ys, repeats):
    def run():
        f = filterpy_ukf(X0, P0, process_noise(DT, QA, QP, QW, QB), R, DT,
                         alpha=ALPHA, beta=BETA, kappa=KAPPA)
        for y in ys:
            f.predict(accel=0.0)
            f.update(np.array([y]))
        return f.x.copy()

    t, x = best_of(run, repeats)
    return t / len(ys) * 1e9, x


def time_rust(steps):
    cmd = ["cargo", "bench", "-q", "--bench", "probe", "--", "ukf", str(steps)]
    out = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, check=True).stdout
    m = re.search(r"ukf_predict_update f64 ns_per_step=([0-9.]+)", out)
    if not m:
        raise RuntimeError("probe output not understood:\n" + out)
    return float(m.group(1))


def make_binding_ukf():
    """quadland.PlatformUkf through the binding, or (None, reason)."""
    try:
        import quadland
    except ImportError as e:
        return None, f"import quadland failed: {e}"
    f = quadland.PlatformUkf.from_noise_densities(
        X0, P0, accel=QA, platform=QP, omega=QW, accel_bias=QB, R=R,
        alpha=ALPHA, beta=BETA, kappa=KAPPA,
    )
    return f, None


def time_binding(ys, repeats):
    f, why = make_binding_ukf()
    if f is None:
        return None, why, None

    def run():
        g, _ = make_binding_ukf()
        for y in ys:
            g.predict(DT, 0.0)
            g.update(float(y))
        return g.x

    t, x = best_of(run, repeats)
    return t / len(ys) * 1e9, None, x


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=5000, help="Python steps per run")
    ap.add_argument("--rust-steps", type=int, default=200000, help="Rust steps per run")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--json", action="store_true", help="also print a JSON summary line")
    a = ap.parse_args()

    print(f"noise densities (EstimatorConfig::default()): q_a={QA} q_p={QP} q_omega={QW} q_b={QB}, R={R:g}")
    ys = measurements(a.steps)
    fp_ns, fp_x = time_filterpy(ys, a.repeats)
    print(f"filterpy 2.0 UKF predict+update: {fp_ns / 1e3:10.2f} us/step ({a.steps} steps, best of {a.repeats})")

    rust_ns = time_rust(a.rust_steps)
    print(f"quadland Rust (f64)            : {rust_ns / 1e3:10.4f} us/step ({a.rust_steps} steps, best of 5)")
    print(f"ratio filterpy / Rust          : {fp_ns / rust_ns:10.0f}x  (target >= 100x)")

    b_ns, why, b_x = time_binding(ys, a.repeats)
    if b_ns is None:
        print(f"quadland Python binding        :   skipped ({why})")
    else:
        print(f"quadland Python binding        : {b_ns / 1e3:10.2f} us/step ({a.steps} steps, best of {a.repeats})")
        print(f"ratio filterpy / binding       : {fp_ns / b_ns:10.1f}x")
        if b_x is not None and b_x.shape == fp_x.shape:
            print(f"max |x_binding - x_filterpy|   : {np.max(np.abs(b_x - fp_x)):.3e}")
    if a.json:
        print(json.dumps(dict(filterpy_ns=fp_ns, rust_ns=rust_ns, binding_ns=b_ns, binding_skipped=why)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
