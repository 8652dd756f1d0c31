"""Bad input raises ValueError/TypeError naming the argument, and changes nothing."""

import math

import numpy as np
import pytest

import quadland

X0 = np.array([1.0, 0.0, 0.1, 0.2, 1.5, 0.0])  # [z, z_dot, s, c, omega, b]
P0 = np.eye(6) * 0.01
Q = np.eye(6) * 1e-6


def ukf():
    return quadland.PlatformUkf(X0, P0, Q, 1e-4)


@pytest.mark.parametrize(
    "kwargs,exc,name",
    [
        (dict(x0=np.zeros(4)), ValueError, "x0"),
        (dict(x0=np.zeros(5)), ValueError, "x0"),  # the paper's 5-state: no silent padding
        (dict(x0=np.full(6, np.nan)), ValueError, "x0"),
        (dict(x0="abc"), TypeError, "x0"),
        (dict(P0=np.eye(5)), ValueError, "P0"),
        (dict(P0=-np.eye(6)), ValueError, "P0"),  # not positive definite
        (dict(P0=np.ones((6, 6))), ValueError, "P0"),  # singular
        (dict(P0=np.diag([1.0, 1, 1, 1, 1, 0])), ValueError, "P0"),  # b held fixed: singular
        (dict(P0=np.triu(np.ones((6, 6)))), ValueError, "P0"),  # not symmetric
        (dict(Q=np.diag([np.inf, 0, 0, 0, 0, 0])), ValueError, "Q"),
        (dict(R=np.zeros((2, 2))), ValueError, "R"),
        (dict(R=-1.0), ValueError, "R"),
        (dict(R=float("nan")), ValueError, "R"),
        (dict(alpha=0.0), ValueError, "alpha"),
        (dict(gate=-1.0), ValueError, "gate"),
    ],
)
def test_ukf_constructor(kwargs, exc, name):
    args = dict(x0=X0, P0=P0, Q=Q, R=1e-4)
    args.update(kwargs)
    extra = {k: args.pop(k) for k in ("alpha", "gate") if k in args}
    with pytest.raises(exc, match=name):
        quadland.PlatformUkf(args["x0"], args["P0"], args["Q"], args["R"], **extra)


def test_ukf_accepts_lists_and_1x1_R():
    u = quadland.PlatformUkf(X0.tolist(), P0.tolist(), Q.tolist(), [[1e-4]])
    assert u.R == 1e-4


@pytest.mark.parametrize(
    "call,name",
    [
        (lambda u: u.predict(0.0, 0.0), "dt"),
        (lambda u: u.predict(-0.01, 0.0), "dt"),
        (lambda u: u.predict(math.nan, 0.0), "dt"),
        (lambda u: u.predict(0.01, math.nan), "accel"),
        (lambda u: u.predict(0.01, math.inf), "accel"),
        (lambda u: u.update(math.nan), "rel_distance"),
        (lambda u: u.set_state(np.zeros(6), -np.eye(6)), "P"),
        (lambda u: u.set_state(np.zeros(3), np.eye(6)), "x"),
        (lambda u: u.set_state(np.zeros(5), np.eye(5)), "x"),
    ],
)
def test_ukf_calls_leave_state_unchanged(call, name):
    u = ukf()
    u.predict(0.01, 0.1)
    x, P = u.x, u.P
    with pytest.raises(ValueError, match=name):
        call(u)
    np.testing.assert_array_equal(u.x, x)
    np.testing.assert_array_equal(u.P, P)


def test_wrong_types():
    u = ukf()
    with pytest.raises(TypeError):
        u.predict("a", 0.0)
    with pytest.raises(TypeError):
        quadland.TrajectoryGenerator(1.5, -4.0, 4.0).start(1.0, 0.0, "platform")


def test_generator_and_arc_bad_inputs():
    with pytest.raises(ValueError, match="v_max"):
        quadland.TrajectoryGenerator(-1.0, -4.0, 4.0)
    with pytest.raises(ValueError, match="a_min"):
        quadland.TrajectoryGenerator(1.5, math.nan, 4.0)
    gen = quadland.TrajectoryGenerator(1.5, -4.0, 4.0)
    p = quadland.PlatformState(0.0, 0.1, 1.9)
    gen.start(2.0, 0.0, p)
    r = gen.reference
    with pytest.raises(ValueError, match="dt"):
        gen.step(0.0, p)
    assert gen.reference.z == r.z and gen.elapsed == 0.0
    # A PlatformState holds any floats; the generator checks the platform it is given.
    with pytest.raises(ValueError, match="platform.s"):
        gen.step(0.01, quadland.PlatformState(math.nan, 0.0, 1.0))
    assert gen.reference.z == r.z and gen.elapsed == 0.0
    with pytest.raises(ValueError, match="mass"):
        quadland.ArcController(mass=-1.0)
    arc = quadland.ArcController()
    th = arc.theta_hat
    with pytest.raises(ValueError, match="dt"):
        arc.step(-1.0, quadland.Reference(1.0), 1.0, 0.0)
    with pytest.raises(ValueError, match="z_hat_dot"):
        arc.step(0.01, quadland.Reference(1.0), 1.0, math.nan)
    with pytest.raises(ValueError, match="reference.z"):
        arc.step(0.01, quadland.Reference(math.inf), 1.0, 0.0)
    assert arc.theta_hat == th and arc.last_output is None
    with pytest.raises(ValueError, match="phase"):
        quadland.Reference(1.0, phase="flying")


def test_lander_bad_inputs_and_config_keys():
    lander = quadland.Lander()
    with pytest.raises(ValueError, match="dt"):
        lander.step(0.0, 0.0)
    with pytest.raises(ValueError, match="accel"):
        lander.step(0.01, math.nan)
    with pytest.raises(ValueError, match="rel_distance"):
        lander.step(0.01, 0.0, math.inf)
    assert lander.time == 0.0
    with pytest.raises(ValueError, match="unknown key `arc.masss`"):
        quadland.LanderConfig({"arc": {"masss": 1.0}})
    with pytest.raises(ValueError, match="unknown key `bogus`"):
        quadland.Lander({"bogus": 1})
    with pytest.raises(ValueError, match="mass"):
        quadland.LanderConfig.from_dict({"arc": {"mass": -0.5}})
    with pytest.raises(ValueError, match="limits.v_max"):
        quadland.LanderConfig({"limits": {"v_max": math.nan}})
    with pytest.raises(TypeError, match="arc"):
        quadland.LanderConfig({"arc": 3.0})
    with pytest.raises(TypeError, match="max_attempts"):
        quadland.LanderConfig({"max_attempts": 2.5})
    with pytest.raises(TypeError, match="arc.adapt"):
        quadland.LanderConfig({"arc": {"adapt": 1.0}})
    with pytest.raises(ValueError, match="init_window"):
        quadland.LanderConfig({"init_window": 100.0})
    # None clears an optional field only
    with pytest.raises(TypeError, match="init_window"):
        quadland.LanderConfig({"init_window": None})
    with pytest.raises(TypeError, match="arc.mass"):
        quadland.LanderConfig({"arc": {"mass": None}})
    with pytest.raises(ValueError, match="unknown key `arc.bogus`"):
        quadland.LanderConfig({"arc": {"bogus": None}})
    # a bound broken by a patched value names the patched key
    with pytest.raises(ValueError, match="`limits.v_max`.*must be finite and > 0"):
        quadland.LanderConfig({"limits": {"v_max": -1.0}})
