"""Runs the quadland Lander from Python against a tiny point-mass plant above a heaving
platform and plots height, platform, thrust and mode.

    python examples/lander_plot.py [--out lander.png] [--seed 0] [--t-max 30]
                                   [--amplitude 0.1] [--freq 0.3] [--z0 3]

(This script drives the core supervisor directly, so it needs a plant in Python: the
binding exposes the simulator only as whole runs. The ten lines of ``run`` are a point
mass, z'' = u/m - g, exact over a step with u held, that sticks to the deck at contact;
no ground effect. ``quadland.simulate()`` runs the full simulator with the simulator's
plant; see examples/sweep_plot.py for its Monte Carlo sweep.)
"""

import argparse
import math

G = 9.81


def run(seed=0, dt=0.01, t_max=30.0, amplitude=0.1, freq_hz=0.3, z0=3.0):
    import numpy as np

    import quadland

    rng = np.random.default_rng(seed)
    lander = quadland.Lander()
    m = lander.config.mass
    w = 2 * math.pi * freq_hz
    zd = lambda t: amplitude * math.sin(w * t)  # noqa: E731
    zd_dot = lambda t: amplitude * w * math.cos(w * t)  # noqa: E731
    z, v, t, accel, contact = z0, 0.0, 0.0, 0.0, False
    lander.request_landing()
    rows = []
    for k in range(int(t_max / dt)):
        y = z - zd(t) + rng.normal(0, 0.005) if k % 2 == 0 else None  # 50 Hz range
        cmd = lander.step(dt, accel + rng.normal(0, 0.02), y)
        v0 = v
        if contact:
            t += dt
            z, v = zd(t), zd_dot(t)
        else:
            a = cmd.thrust / m - G
            z += v * dt + 0.5 * a * dt * dt
            v += a * dt
            t += dt
            if z <= zd(t):
                contact, z, v = True, zd(t), zd_dot(t)
        accel = (v - v0) / dt
        d = lander.diagnostics()  # what the step computed beside the command
        rows.append((t, z, zd(t), d.reference.z, d.estimate.zd, cmd.thrust, cmd.mode))
        if cmd.change:
            from_, to, reason = cmd.change  # quadland.Mode, quadland.Mode, quadland.Reason
            print(f"t = {t:6.2f} s: {from_} -> {to} ({reason})")
        if cmd.mode is quadland.Mode.OFF:
            break
    return rows


def parse_args(argv=None):
    ap = argparse.ArgumentParser(
        description=__doc__.split("\n\n")[0].replace("\n", " "),
        formatter_class=argparse.ArgumentDefaultsHelpFormatter,
    )
    ap.add_argument("--out", default="lander.png", help="figure to write (PNG, SVG, ...)")
    ap.add_argument("--seed", type=int, default=0, help="noise seed")
    ap.add_argument("--t-max", type=float, default=30.0, help="longest run, s")
    ap.add_argument("--amplitude", type=float, default=0.1, help="platform amplitude A, m")
    ap.add_argument("--freq", type=float, default=0.3, help="platform frequency f, Hz")
    ap.add_argument("--z0", type=float, default=3.0, help="start height, m")
    args = ap.parse_args(argv)
    if not (args.t_max > 0 and args.freq >= 0 and args.z0 > args.amplitude):
        ap.error("need --t-max > 0, --freq >= 0 and --z0 above the platform (> --amplitude)")
    return args


def main(argv=None):
    # Parse first: `--help` and bad arguments need neither quadland nor matplotlib.
    args = parse_args(argv)
    rows = run(seed=args.seed, t_max=args.t_max, amplitude=args.amplitude,
               freq_hz=args.freq, z0=args.z0)
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t, z, zd, zr, zd_hat, u, mode = zip(*rows)
    fig, (ax1, ax2) = plt.subplots(2, 1, sharex=True, figsize=(8, 6))
    ax1.plot(t, z, label="UAV z")
    ax1.plot(t, zr, "--", label="reference z_r")
    ax1.plot(t, zd, label="platform z_d")
    ax1.plot(t, zd_hat, ":", label="estimated z_d")
    ax1.set_ylabel("height (m)")
    ax1.legend()
    ax2.plot(t, u, label="thrust")
    ax2.set_ylabel("thrust (N)")
    ax2.set_xlabel("time (s)")
    for i in range(1, len(mode)):
        if mode[i] != mode[i - 1]:
            for ax in (ax1, ax2):
                ax.axvline(t[i], color="gray", lw=0.5)
            ax1.annotate(mode[i], (t[i], max(z)), fontsize=8, rotation=90, va="top")
    fig.tight_layout()
    fig.savefig(args.out, dpi=120)
    print(f"final mode {mode[-1]}, wrote {args.out}")


if __name__ == "__main__":
    main()
