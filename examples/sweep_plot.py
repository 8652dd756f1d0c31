"""Monte Carlo sweep of the default scenario from Python: landing time and touchdown speed
against the platform's amplitude and frequency.

    python examples/sweep_plot.py [out.png] [n]

Runs ``quadland.sweep("fig6-oscillating", n)`` (n = 50 by default; the runs go in parallel
in Rust with the GIL released) and saves a 2 x 2 figure (default ``sweep.png``). Each point
is one run, coloured by the other platform parameter; crosses mark runs that did not land (drawn at 0),
hollow markers runs refused by the generator's feasibility rule (a_max <= margin * A * w^2).
"""

import sys
import time

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import quadland  # noqa: E402


def main(argv):
    out = argv[1] if len(argv) > 1 else "sweep.png"
    n = int(argv[2]) if len(argv) > 2 else 50
    t0 = time.perf_counter()
    res = quadland.sweep("fig6-oscillating", n, seed=0)
    wall = time.perf_counter() - t0
    landed = res["landed"]
    refused = res["infeasible_by_rule"]
    print(
        f"{n} runs in {wall:.1f} s: {landed.sum()} landed, {refused.sum()} refused by the"
        f" feasibility rule, {(~landed & ~refused).sum()} other failures"
    )

    fig, axes = plt.subplots(2, 2, figsize=(10, 7), sharey="row")
    inputs = [("amplitude", "platform amplitude A [m]", "freq_hz", "f [Hz]"),
              ("freq_hz", "platform frequency f [Hz]", "amplitude", "A [m]")]
    outputs = [("landing_time", "landing time [s]", lambda x: x),
               ("touchdown_velocity", "touchdown speed |ż − ż_d| [m/s]", np.abs)]
    for row, (key, ylabel, f) in enumerate(outputs):
        y = f(res[key])
        for col, (xkey, xlabel, ckey, clabel) in enumerate(inputs):
            ax = axes[row, col]
            x, c = res[xkey], res[ckey]
            ok = landed & ~refused
            sc = ax.scatter(x[ok], y[ok], c=c[ok], cmap="viridis", s=25, label="landed")
            ax.scatter(x[refused], np.nan_to_num(y[refused]), facecolors="none",
                       edgecolors="grey", s=25, label="refused by rule (at 0)")
            bad = ~landed & ~refused
            if bad.any():
                ax.scatter(x[bad], np.nan_to_num(y[bad]), marker="x", color="red",
                           label="not landed (at 0)")
            if row == 1:
                ax.set_xlabel(xlabel)
            if col == 0:
                ax.set_ylabel(ylabel)
            ax.grid(alpha=0.3)
            fig.colorbar(sc, ax=ax, label=clabel)
    axes[0, 0].legend(loc="best", fontsize=8)
    fig.suptitle(f"quadland.sweep('fig6-oscillating', {n}): {landed.sum()}/{n} landed")
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    print(f"wrote {out}")


if __name__ == "__main__":
    main(sys.argv)
