"""quadland's time-optimal landing reference against Ruckig, side by side.

The problem both solve: a still deck at 0, from a height z0 and a vertical speed v0, to
rest on the deck in the least time, with |ż| <= v_max, a_min <= z̈ <= a_max and no jerk
bound (Ruckig with max_jerk = inf; quadland's §IV generator with decel_reserve = 0).
Ruckig is the `ruckig` package from PyPI (its C++ through pybind11); quadland is the
`quadland` Python binding (its Rust through pyo3): both pay one binding call per call.

For every start state of a grid it checks that the two durations agree to 1e-9 s, then
times, in the same run, one plan (quadland `TrajectoryGenerator.plan_from`, Ruckig
`Ruckig.calculate`) and one control-cycle step over a whole landing (quadland
`TrajectoryGenerator.step`, Ruckig `Ruckig.update` + `OutputParameter.pass_to_input`).

    .venv/bin/python benches/ruckig_compare.py            # the table
    .venv/bin/python benches/ruckig_compare.py --quick    # fewer repetitions
"""

from __future__ import annotations

import argparse
import math
import platform
import timeit

import quadland
import ruckig

V_MAX, A_MIN, A_MAX = 2.0, -4.0, 5.5
DT = 0.01
HEIGHTS = [0.05, 0.3, 1.0, 2.0, 3.0, 5.0, 10.0, 30.0]
SPEEDS = [-2.0, -1.0, -0.3, 0.0, 0.5, 1.5]
TOLERANCE = 1e-9  # s: the agreement bound


def generator() -> quadland.TrajectoryGenerator:
    return quadland.TrajectoryGenerator(V_MAX, A_MIN, A_MAX, decel_reserve=0.0)


def ruckig_input(z0: float, v0: float, v_max: float = V_MAX, a_min: float = A_MIN,
                 a_max: float = A_MAX) -> ruckig.InputParameter:
    """The problem for Ruckig: from (z0, v0) to rest at 0, |v| <= v_max,
    a_min <= a <= a_max, no jerk bound."""
    inp = ruckig.InputParameter(1)
    inp.current_position = [z0]
    inp.current_velocity = [v0]
    inp.current_acceleration = [0.0]
    inp.target_position = [0.0]
    inp.target_velocity = [0.0]
    inp.target_acceleration = [0.0]
    inp.max_velocity = [v_max]
    inp.min_velocity = [-v_max]
    inp.max_acceleration = [a_max]
    inp.min_acceleration = [a_min]
    inp.max_jerk = [math.inf]
    return inp


def durations(z0: float, v0: float) -> tuple[float, float]:
    deck = quadland.PlatformState(0.0, 0.0, 0.0)
    ours = generator().plan_from(z0, v0, deck).touchdown
    traj = ruckig.Trajectory(1)
    result = ruckig.Ruckig(1).calculate(ruckig_input(z0, v0), traj)
    assert result == ruckig.Result.Working, result
    return ours, traj.duration


def agreement() -> list[tuple[float, float, float, float]]:
    rows = []
    for z0 in HEIGHTS:
        for v0 in SPEEDS:
            if v0 < 0 and v0 * v0 / (2 * A_MAX) > z0:
                continue  # cannot stop above the deck: Ruckig (no floor) plans through it
            ours, theirs = durations(z0, v0)
            rows.append((z0, v0, ours, theirs))
    return rows


def per_call(fn, number: int, repeat: int) -> float:
    return min(timeit.repeat(fn, number=number, repeat=repeat)) / number


def time_plans(number: int, repeat: int) -> tuple[float, float]:
    deck = quadland.PlatformState(0.0, 0.0, 0.0)
    gen = generator()
    otg = ruckig.Ruckig(1)
    traj = ruckig.Trajectory(1)
    inp = ruckig_input(3.0, 0.0)
    ours = per_call(lambda: gen.plan_from(3.0, 0.0, deck), number, repeat)
    theirs = per_call(lambda: otg.calculate(inp, traj), number, repeat)
    return ours, theirs


def time_landing_steps(repeat: int) -> tuple[float, int, float, int, float, float]:
    """Per-step time over a landing from 3 m at rest, both at DT; the landing times."""
    deck = quadland.PlatformState(0.0, 0.0, 0.0)

    def ours_landing():
        gen = generator()
        gen.start(3.0, 0.0, deck)
        n = 0
        while not gen.landed and n < 10_000:
            gen.step(DT, deck)
            n += 1
        return n

    def ruckig_landing():
        otg = ruckig.Ruckig(1, DT)
        inp = ruckig_input(3.0, 0.0)
        out = ruckig.OutputParameter(1)
        n = 0
        while n < 10_000:
            res = otg.update(inp, out)
            out.pass_to_input(inp)
            n += 1
            if res == ruckig.Result.Finished:
                break
        return n

    n_ours = ours_landing()
    n_theirs = ruckig_landing()
    t_ours = min(timeit.repeat(ours_landing, number=1, repeat=repeat)) / n_ours
    t_theirs = min(timeit.repeat(ruckig_landing, number=1, repeat=repeat)) / n_theirs
    gen = generator()
    gen.start(3.0, 0.0, deck)
    plan_ours = gen.plan(deck).touchdown
    traj = ruckig.Trajectory(1)
    ruckig.Ruckig(1).calculate(ruckig_input(3.0, 0.0), traj)
    return t_ours, n_ours, t_theirs, n_theirs, plan_ours, traj.duration


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="fewer repetitions")
    args = ap.parse_args()
    number, repeat = (2_000, 3) if args.quick else (20_000, 7)

    print(f"python {platform.python_version()}, ruckig {ruckig.__version__}, "
          f"quadland {quadland.__version__}, {platform.machine()}")
    print(f"limits: v_max {V_MAX} m/s, a in [{A_MIN}, {A_MAX}] m/s^2, jerk unbounded, still deck")
    rows = agreement()
    worst = max(abs(a - b) for _, _, a, b in rows)
    print(f"\nplan durations over {len(rows)} start states (z0 in {HEIGHTS} m, "
          f"v0 in {SPEEDS} m/s):")
    print(f"{'z0':>6} {'v0':>5} {'quadland [s]':>18} {'ruckig [s]':>18} {'|diff| [s]':>10}")
    for z0, v0, a, b in rows:
        print(f"{z0:6.2f} {v0:5.1f} {a:18.12f} {b:18.12f} {abs(a - b):10.1e}")
    print(f"largest |difference|: {worst:.1e} s (bound {TOLERANCE:.0e} s): "
          f"{'agree' if worst <= TOLERANCE else 'DISAGREE'}")

    ours, theirs = time_plans(number, repeat)
    print(f"\none plan from 3 m at rest (best of {repeat} x {number} calls):")
    print(f"  quadland TrajectoryGenerator.plan_from  {ours * 1e6:7.3f} us")
    print(f"  ruckig   Ruckig.calculate               {theirs * 1e6:7.3f} us")
    print(f"  ratio quadland/ruckig                   {ours / theirs:7.2f}")

    t_o, n_o, t_r, n_r, p_o, p_r = time_landing_steps(repeat)
    print(f"\none {DT * 1e3:.0f} ms step over the landing from 3 m at rest (best of {repeat}):")
    print(f"  quadland TrajectoryGenerator.step       {t_o * 1e6:7.3f} us  ({n_o} steps, "
          f"planned {p_o:.12f} s)")
    print(f"  ruckig   Ruckig.update + pass_to_input  {t_r * 1e6:7.3f} us  ({n_r} steps, "
          f"duration {p_r:.12f} s)")
    print(f"  ratio quadland/ruckig                   {t_o / t_r:7.2f}")
    return 0 if worst <= TOLERANCE else 1


if __name__ == "__main__":
    raise SystemExit(main())
