"""Monte Carlo sweep of the default scenario from Python: landing time and touchdown speed
against the platform's amplitude and frequency.

    python examples/sweep_plot.py [out.png] [n] [--seed S] [--scenario NAME]

Runs ``quadland.sweep(scenario, n, seed=S)`` (defaults: fig6-oscillating, n = 50, S = 0;
the runs go in parallel in Rust with the GIL released) and saves a 2 x 2 figure (default
``sweep.png``). Each point
is one run, coloured by the other platform parameter; crosses mark runs that did not land (drawn at 0),
hollow markers runs refused by the generator's feasibility rule (a_max <= margin * A * w^2).
"""

import argparse
import time


def parse_args(argv=None):
    ap = argparse.ArgumentParser(
        description=__doc__.split("\n\n")[0].replace("\n", " "),
        formatter_class=argparse.ArgumentDefaultsHelpFormatter,
    )
    ap.add_argument("out", nargs="?", default="sweep.png", help="figure to write (PNG, SVG, ...)")
    ap.add_argument("n", nargs="?", type=int, default=50, help="number of runs")
    ap.add_argument("--seed", type=int, default=0, help="sweep seed")
    ap.add_argument("--scenario", default="fig6-oscillating", help="built-in scenario")
    args = ap.parse_args(argv)
    if args.n < 1:
        ap.error(f"n must be >= 1, got {args.n}")
    return args


def main(argv=None):
    # Parse first: `--help` and bad arguments need neither quadland nor matplotlib.
    args = parse_args(argv)
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    import quadland

    out, n, scenario = args.out, args.n, args.scenario
    t0 = time.perf_counter()
    res = quadland.sweep(scenario, n, seed=args.seed)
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
    fig.suptitle(f"quadland.sweep('{scenario}', {n}): {landed.sum()}/{n} landed")
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
