"""Monte Carlo campaign from Python: touchdown speed and success rate against the sea state
(H_s, T_p) of the runs.

    python examples/sweep_plot.py [out.png] [n] [--seed S] [--scenario NAME]

Runs ``quadland.sweep(scenario, n, seed=S)`` (defaults: sea-campaign, n = 50, S = 0; the
runs go in parallel in Rust with the GIL released; each run redraws H_s, T_p, gamma, the
sensor faults and the vehicle inside the scenario's [sweep] ranges) and saves a 2 x 2
figure (default ``sweep.png``). Top: each run's relative touchdown speed (worst contact)
against H_s and T_p, coloured by the other; crosses mark runs without contact (drawn at 0);
dashed lines are the soft/firm limits of the sweep's outcome classes. Bottom: the share of
runs that landed soft or firm per bin of H_s and T_p, with the runs per bin. For a
sinusoid-deck scenario (fig6-oscillating) the amplitude and frequency factors replace
H_s and T_p.
"""

import argparse
import time

# quadland_sim::sweep's outcome classes and their limits (relative touchdown speed, m/s)
OUTCOMES = ["soft", "firm", "hard", "declined", "aborted", "unfinished", "non_finite"]
SOFT, FIRM = 0.15, 0.3


def parse_args(argv=None):
    ap = argparse.ArgumentParser(
        description=__doc__.split("\n\n")[0].replace("\n", " "),
        formatter_class=argparse.ArgumentDefaultsHelpFormatter,
    )
    ap.add_argument("out", nargs="?", default="sweep.png", help="figure to write (PNG, SVG, ...)")
    ap.add_argument("n", nargs="?", type=int, default=50, help="number of runs")
    ap.add_argument("--seed", type=int, default=0, help="sweep seed")
    ap.add_argument("--scenario", default="sea-campaign", help="built-in scenario or TOML file")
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
    outcome = res["outcome"]
    success = np.isin(outcome, ["soft", "firm"])
    counts = {o: int((outcome == o).sum()) for o in OUTCOMES}
    print(f"{n} runs in {wall:.1f} s: " + ", ".join(f"{c} {o}" for o, c in counts.items() if c))

    # A sea deck draws H_s and T_p; a sinusoid deck (hs is NaN) scales amplitude/frequency.
    if np.all(np.isfinite(res["hs"])):
        inputs = [("hs", "significant wave height H_s [m]"), ("tp", "peak period T_p [s]")]
    else:
        inputs = [("amplitude_scale", "amplitude factor"), ("freq_scale", "frequency factor")]
    speed = res["worst_contact_speed"]  # relative speed at the worst contact, NaN without contact
    contact = np.isfinite(speed)

    fig, axes = plt.subplots(2, 2, figsize=(11, 7), sharey="row")
    for col, (key, label) in enumerate(inputs):
        x = res[key]
        other_key, other_label = inputs[1 - col]
        ax = axes[0, col]
        sc = ax.scatter(x[contact], speed[contact], c=res[other_key][contact], cmap="viridis",
                        s=22)
        ax.scatter(x[~contact], np.zeros((~contact).sum()), marker="x", color="red", s=22,
                   label="no contact (at 0)")
        for v, name in ((SOFT, "soft"), (FIRM, "firm")):
            ax.axhline(v, color="grey", ls="--", lw=0.8)
            ax.text(ax.get_xlim()[0], v, f" {name} ≤ {v} m/s", va="bottom", fontsize=7)
        fig.colorbar(sc, ax=ax, label=other_label)
        ax.grid(alpha=0.3)
        if col == 0:
            ax.set_ylabel("touchdown speed |ż − ż_d| [m/s]")
        # success rate (soft or firm) per bin of this input, with the runs per bin
        ax = axes[1, col]
        edges = np.linspace(np.nanmin(x), np.nanmax(x), min(8, max(2, n // 5)) + 1)
        idx = np.clip(np.digitize(x, edges) - 1, 0, len(edges) - 2)
        rate = [success[idx == i].mean() if (idx == i).any() else np.nan
                for i in range(len(edges) - 1)]
        runs = [int((idx == i).sum()) for i in range(len(edges) - 1)]
        centres = 0.5 * (edges[:-1] + edges[1:])
        ax.bar(centres, rate, width=0.9 * np.diff(edges), color="tab:blue", alpha=0.7)
        for cx, r, k in zip(centres, rate, runs):
            if k:
                ax.text(cx, (0 if np.isnan(r) else r) + 0.02, f"{k}", ha="center", fontsize=7)
        ax.set_ylim(0, 1.1)
        ax.set_xlabel(label)
        ax.grid(alpha=0.3)
        if col == 0:
            ax.set_ylabel("success rate (soft or firm)")
    axes[0, 0].legend(loc="upper left", fontsize=8)
    fig.suptitle(f"quadland.sweep('{scenario}', {n}, seed={args.seed}): "
                 f"{success.sum()}/{n} soft or firm (numbers: runs per bin)")
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
