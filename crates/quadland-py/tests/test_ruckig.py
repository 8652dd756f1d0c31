"""The §IV generator against Ruckig (the `ruckig` package) on the problem both solve: a
still deck, velocity and acceleration bounds, no jerk bound. The plan durations must agree
to 1e-9 s (the bound the benchmark `benches/ruckig_compare.py` reports against). Both are
closed-form on this problem (accelerate, coast, decelerate), so they differ by rounding
only: 1e-9 s is far above that and far below any physical difference (a tenth of a
millimetre at 2 m/s is 5e-5 s)."""

import pathlib
import sys

import pytest

import quadland

ruckig = pytest.importorskip("ruckig")
# The benchmark's statement of the problem (benches/ruckig_compare.py), shared.
sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[3] / "benches"))
import ruckig_compare  # noqa: E402

V_MAX, A_MIN, A_MAX = ruckig_compare.V_MAX, ruckig_compare.A_MIN, ruckig_compare.A_MAX


def ruckig_duration(z0, v0, v_max=V_MAX, a_min=A_MIN, a_max=A_MAX):
    traj = ruckig.Trajectory(1)
    inp = ruckig_compare.ruckig_input(z0, v0, v_max, a_min, a_max)
    assert ruckig.Ruckig(1).calculate(inp, traj) == ruckig.Result.Working
    return traj.duration


@pytest.mark.parametrize("z0", [0.05, 0.3, 1.0, 3.0, 10.0, 30.0])
@pytest.mark.parametrize("v0", [-2.0, -1.0, 0.0, 0.5, 1.5])
def test_plan_duration_agrees_with_ruckig(z0, v0):
    deck = quadland.PlatformState(0.0, 0.0, 0.0)
    gen = quadland.TrajectoryGenerator(V_MAX, A_MIN, A_MAX, decel_reserve=0.0)
    if v0 < 0 and v0 * v0 / (2 * A_MAX) > z0:
        # Too fast to stop above the deck: Ruckig, which has no floor, plans through it
        # and back; the generator refuses (a deck is solid).
        with pytest.raises(quadland.InfeasibleError):
            gen.plan_from(z0, v0, deck)
        return
    ours = gen.plan_from(z0, v0, deck).touchdown
    assert abs(ours - ruckig_duration(z0, v0)) <= 1e-9, (ours, ruckig_duration(z0, v0))


@pytest.mark.parametrize("limits", [(1.0, -9.0, 3.0), (4.0, -2.0, 12.0), (0.5, -1.0, 1.0)])
def test_agreement_for_other_limits(limits):
    v_max, a_min, a_max = limits
    deck = quadland.PlatformState(0.0, 0.0, 0.0)
    gen = quadland.TrajectoryGenerator(v_max, a_min, a_max, decel_reserve=0.0)
    for z0 in (0.2, 2.0, 8.0):
        ours = gen.plan_from(z0, 0.0, deck).touchdown
        theirs = ruckig_duration(z0, 0.0, v_max, a_min, a_max)
        assert abs(ours - theirs) <= 1e-9, (limits, z0, ours, theirs)


def test_plan_from_leaves_the_generator_alone():
    deck = quadland.PlatformState(0.0, 0.0, 0.0)
    gen = quadland.TrajectoryGenerator(V_MAX, A_MIN, A_MAX)
    gen.plan_from(3.0, 0.0, deck)
    assert not gen.active
    with pytest.raises(ValueError):
        gen.plan_from(float("nan"), 0.0, deck)
