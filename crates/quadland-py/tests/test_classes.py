"""PlatformState, TrajectoryGenerator, ArcController, Lander and LanderConfig from Python."""

import math

import numpy as np
import pytest

import quadland
from conftest import G, Plant


def platform_at(t, A=0.1, w=2 * math.pi * 0.3, phi=0.0):
    return quadland.PlatformState(A * math.sin(w * t + phi), A * math.cos(w * t + phi), w)


def test_platform_state():
    p = quadland.PlatformState(0.3, 0.4, 2.0)
    assert p.zd == 0.3 and p.amplitude == pytest.approx(0.5)
    assert p.zd_dot == pytest.approx(0.8) and p.zd_ddot == pytest.approx(-1.2)
    assert p.phase == pytest.approx(math.atan2(0.3, 0.4))
    q = p.advanced(0.25)
    assert q.zd == pytest.approx(0.5 * math.sin(p.phase + 0.5))
    assert q.omega == 2.0


def test_generator_bounds_lands_and_matches_plan():
    v_max, a_min, a_max, dt = 1.5, -4.0, 4.0, 0.01
    gen = quadland.TrajectoryGenerator(v_max, a_min, a_max)
    r0 = gen.start(2.0, 0.0, platform_at(0.0))
    assert r0.z == 2.0 and r0.z_dot == 0.0 and r0.phase == "accelerate"
    plan = gen.plan(platform_at(0.0))
    assert plan.phase == "accelerate"
    assert 0 < plan.accel_end <= plan.decel_start <= plan.touchdown
    eps = 1e-9
    n = 0
    while not gen.landed and n < 2000:
        t = n * dt
        r = gen.step(dt, platform_at(t))  # estimate at the start of the step
        n += 1
        assert abs(r.z_dot) <= v_max + eps
        assert a_min - eps <= r.z_ddot <= a_max + eps
        assert r.z >= platform_at(n * dt).zd - 1e-6  # never below the platform
    assert gen.landed and gen.phase == "landed"
    # lands at the planned instant, to within one step
    assert abs(n * dt - plan.touchdown) <= dt
    t_td, gap, v_rel = gen.touchdown
    assert abs(t_td - plan.touchdown) < 1e-6
    assert abs(v_rel) < 1e-6 and abs(gap) < 1e-6
    # once landed it follows the platform
    r = gen.step(dt, platform_at(n * dt))
    assert r.z == pytest.approx(platform_at((n + 1) * dt).zd, abs=1e-9)


def test_generator_decel_reserve_plans_with_the_reduced_deceleration():
    # With a reserve r the landing is planned with (1 - r)·a_max: it takes longer than the
    # pure bang-bang plan, and still keeps z_ddot within [a_min, a_max] and lands softly.
    p0 = platform_at(0.0)
    plain = quadland.TrajectoryGenerator(1.5, -4.0, 4.0)
    plain.start(2.0, 0.0, p0)
    reserved = quadland.TrajectoryGenerator(1.5, -4.0, 4.0, decel_reserve=0.2)
    reserved.start(2.0, 0.0, p0)
    assert reserved.plan(p0).touchdown > plain.plan(p0).touchdown
    n = 0
    while not reserved.landed and n < 2000:
        r = reserved.step(0.01, platform_at(n * 0.01))
        n += 1
        assert -4.0 - 1e-9 <= r.z_ddot <= 4.0 + 1e-9
    assert reserved.landed
    assert abs(reserved.touchdown[2]) < 1e-6
    with pytest.raises(ValueError, match="decel_reserve"):
        quadland.TrajectoryGenerator(1.5, -4.0, 4.0, decel_reserve=0.7)


def test_generator_infeasible_and_not_started():
    gen = quadland.TrajectoryGenerator(1.5, -4.0, 4.0)
    with pytest.raises(RuntimeError, match="start"):
        gen.step(0.01, platform_at(0.0))
    fast = quadland.PlatformState(1.0, 0.0, 1.6)  # A*omega = 1.6 > v_max
    with pytest.raises(quadland.InfeasibleError, match="peak speed"):
        gen.start(2.0, 0.0, fast)
    assert issubclass(quadland.InfeasibleError, ValueError)
    with pytest.raises(quadland.InfeasibleError, match="below"):
        gen.start(-1.0, 0.0, platform_at(0.0))
    assert not gen.active


def test_arc_tracks_a_hold_reference():
    arc = quadland.ArcController()
    assert arc.theta_hat == pytest.approx(0.5)
    m, dt = 0.5, 0.01
    plant = Plant(m=m, z0=0.8, amplitude=0.0)
    ref = quadland.Reference(1.0)
    lo, hi = arc.theta_bounds
    for _ in range(1000):
        u = arc.step(dt, ref, plant.z, plant.v)
        assert 0.0 <= u <= 2 * m * G + 1e-12
        assert lo - 1e-12 <= arc.theta_hat <= hi + 1e-12
        plant.step(dt, u)
    assert abs(plant.z - 1.0) < 5e-3
    out = arc.last_output
    assert out is not None and abs(out.w1) < 5e-3 and out.u == pytest.approx(u)


def test_lander_lands_on_a_heaving_platform():
    # The paper's platform (A = 0.1 m, 0.3 Hz), 100 Hz control, 50 Hz range with 1 cm noise,
    # accelerometer noise 0.05 m/s² (seeded), as in the Rust whole-system test.
    r = np.random.default_rng(1)
    cfg = quadland.LanderConfig()
    lander = quadland.Lander(cfg)
    plant = Plant(m=cfg.mass, z0=3.0, amplitude=0.1, freq_hz=0.3)
    lander.request_landing()
    dt, accel, changes = 0.01, 0.0, []
    for k in range(3000):
        y = plant.gap() + r.normal(0, 0.01) if k % 2 == 0 else None
        cmd = lander.step(dt, accel + r.normal(0, 0.05), y)
        assert math.isfinite(cmd.thrust)
        if cmd.change is not None:
            changes.append(cmd.change)
        accel = plant.step(dt, cmd.thrust)
        if lander.mode == "off":
            break
    assert lander.mode == "off", changes
    assert [c[1] for c in changes] == ["landing", "touchdown", "off"], changes
    assert plant.contact is not None
    assert abs(plant.contact[1]) <= 0.1, plant.contact  # gentle touchdown
    assert plant.min_gap > 0.0
    d = lander.diagnostics()
    assert d.estimator_ready and isinstance(d.estimate, quadland.MotionEstimate)
    assert cmd.thrust == cfg.to_dict()["idle_thrust"]
    # modes and reasons are enum members that compare equal to their strings
    from_, to, reason = changes[0]
    assert (from_, to) == (quadland.Mode.HOVER, quadland.Mode.LANDING)
    assert reason is quadland.Reason.LANDING_STARTED and isinstance(reason, str)
    assert isinstance(lander.mode, quadland.Mode) and f"{lander.mode}" == "off"
    assert lander.attempts == 1


def test_command_and_diagnostics_mirror_the_core():
    lander = quadland.Lander()
    assert lander.diagnostics() is None  # before the first step
    lander.request_landing()
    cmd = lander.step(0.01, 0.0, 3.0)
    assert cmd.mode is quadland.Mode.HOVER and cmd.change is None
    assert not hasattr(cmd, "estimate")  # the rest of the step is diagnostics()
    d = lander.diagnostics()
    assert d.waiting is quadland.Waiting.COLLECTING_HOVER_DATA and d.waiting == "collecting hover data"
    assert not d.estimator_ready and d.innovation is None
    assert d.reference.phase is quadland.Phase.HOLD and d.reference.z == d.estimate.z
    assert d.control is not None and d.control.u == cmd.thrust
    est = d.estimate.to_dict()
    assert est["z"] == d.estimate.z and est["platform"]["omega"] == d.estimate.platform.omega
    # The relative-state observer is seeded by the first range sample: y exactly, at rest.
    rel = d.relative
    assert isinstance(rel, quadland.RelativeState)
    assert rel.y == 3.0 and rel.y_dot == 0.0 and rel.sigma_y > 0.0
    without = quadland.Lander()
    without.step(0.01, 0.0, None)
    assert without.diagnostics().relative is None  # no range sample yet
    assert quadland.Reference(1.0, phase="coast").phase is quadland.Phase.COAST
    assert quadland.Reference(1.0, phase=quadland.Phase.FLARE).phase == "flare"


def test_enum_values_are_the_core_strings():
    assert [m.value for m in quadland.Mode] == ["hover", "landing", "touchdown", "off", "abort"]
    assert quadland.Phase("decelerate") is quadland.Phase.DECELERATE
    assert quadland.Reason.INFEASIBLE_PLATFORM_TOO_FAST == "platform peak speed A * omega >= v_max"
    assert quadland.Waiting.INFEASIBLE_PLATFORM_TOO_FAST == quadland.Reason.INFEASIBLE_PLATFORM_TOO_FAST
    assert len({r.value for r in quadland.Reason}) == len(quadland.Reason)  # no aliases


def test_enums_hold_every_core_variant():
    # The members are enumerated from the core enums themselves (their serde Deserialize);
    # `_unlisted` names any variant that could not be (one carrying data that is not an
    # enum): none may be, or its value would reach Python as a bare string.
    for cls in (quadland.Mode, quadland.Phase, quadland.Reason, quadland.Waiting):
        assert cls._unlisted == (), (cls.__name__, cls._unlisted)
    # nested variants: every InfeasibleReason is both a Reason and a Waiting member
    infeasible = [m for m in quadland.Reason if m.name.startswith("INFEASIBLE_")]
    assert len(infeasible) == 6
    for m in infeasible:
        assert quadland.Waiting[m.name] == m
    # every HoverFitFailed(_) has one text: one member, named without the payload
    assert quadland.Waiting.HOVER_FIT_FAILED == "hover fit failed, still collecting"
    assert not [m for m in quadland.Waiting if m.name.startswith("HOVER_FIT_FAILED_")]
    assert quadland.Reason.ESTIMATOR_FAULT == "estimator numerical fault"


def test_lander_config_roundtrip_and_partial_dict():
    d = quadland.LanderConfig().to_dict()
    assert d["arc"]["mass"] == 0.5 and d["estimator"]["gate"] == 16.0
    assert quadland.LanderConfig.from_dict(d) == quadland.LanderConfig()
    c = quadland.LanderConfig({"arc": {"mass": 0.6, "u_max": 12.0}, "estimator": {"gate": None}})
    assert c.mass == 0.6 and c.u_max == 12.0 and c.gate is None
    assert c.to_dict()["limits"] == d["limits"]
    lander = quadland.Lander({"limits": {"v_max": 1.0}})
    assert lander.config.v_max == 1.0 and lander.mode == "hover"
