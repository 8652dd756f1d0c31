"""The simulator bindings: simulate, sweep, scenarios, read_log (+ the mcap package)."""

import json
import math
import pathlib

import numpy as np
import pytest

import quadland

TOPICS = {"/truth", "/sensors", "/estimate", "/reference", "/control", "/mode"}
# Foxglove's 3-D scene (protobuf logs only).
SCENE_TOPICS = {"/tf", "/scene"}


@pytest.fixture(scope="module")
def default_run():
    return quadland.simulate()


def test_scenarios():
    names = quadland.scenarios()
    assert names[0] == "fig6-oscillating"
    assert {"fig3-divergence", "fig4-ground-effect", "fig5-estimation", "ship-heave"} <= set(names)
    text = quadland.scenario_toml("fig6-oscillating")
    assert 'name = "fig6-oscillating"' in text and "[lander.limits]" in text


def test_default_scenario_lands(default_run):
    r = default_run
    s = r.summary
    assert s["landed"] is True
    assert abs(s["touchdown_velocity"]) <= 0.1
    assert s["final_mode"] in ("touchdown", "off")
    # without a seed, the scenario's own (as the CLI)
    tomllib = pytest.importorskip("tomllib")
    assert r.scenario == "fig6-oscillating"
    assert r.seed == tomllib.loads(quadland.scenario_toml("fig6-oscillating"))["seed"]
    assert isinstance(s["abort_reasons"], list)


def test_result_signals(default_run):
    r = default_run
    for name in ("t", "z", "zd", "z_hat", "zd_hat", "z_ref", "u", "theta_hat", "mode", "phase"):
        assert name in r.signals
        a = r[name]
        assert isinstance(a, np.ndarray) and a.dtype == np.float64 and a.shape == (len(r),)
        np.testing.assert_array_equal(getattr(r, name), a)
    assert np.all(np.diff(r.t) > 0)
    assert set(np.unique(r.mode).astype(int)) <= set(r.mode_names)
    assert r.mode_names[0] == "hover" and r.phase_names[0] == "accelerate"
    assert r.mode_names[int(r.mode[-1])] == r.summary["final_mode"]
    with pytest.raises(KeyError, match="no signal"):
        r["nope"]
    with pytest.raises(AttributeError):
        r.nope
    assert "z_ref" in dir(r)
    # summary is a copy
    r.summary["landed"] = None
    assert r.summary["landed"] is True
    assert "landed=True" in repr(r)


def test_to_pandas(default_run):
    pd = pytest.importorskip("pandas")
    df = default_run.to_pandas()
    assert isinstance(df, pd.DataFrame)
    assert len(df) == len(default_run)
    assert set(default_run.signals) <= set(df.columns)
    assert df["mode_name"].iloc[0] == "hover"


def test_reproducible_and_seed_matters():
    a = quadland.simulate("fig5-estimation", seed=3)
    b = quadland.simulate("fig5-estimation", seed=3)
    c = quadland.simulate("fig5-estimation", seed=4)
    np.testing.assert_array_equal(a.z_hat, b.z_hat)
    assert not np.array_equal(a.rel_distance, c.rel_distance, equal_nan=True)


def test_overrides_change_landing_time(default_run):
    slow = quadland.simulate(overrides={"lander.limits.v_max": 0.5})
    assert slow.summary["landed"]
    assert slow.summary["landing_time"] > default_run.summary["landing_time"] + 0.5


def test_sweep_overrides():
    # The same override path as simulate(): every run of the sweep gets the override.
    base = quadland.sweep("fig6-oscillating", 2, seed=3)
    short = quadland.sweep("fig6-oscillating", 2, seed=3, overrides={"duration": 5.0})
    np.testing.assert_array_equal(base["seed"], short["seed"])  # the same runs
    assert np.all(base["sim_time"] > 5.0)  # the default runs last longer
    assert np.all(short["sim_time"] <= 5.0 + 1e-9)
    with pytest.raises(ValueError, match="lander.limits.nope"):
        quadland.sweep("fig6-oscillating", 2, overrides={"lander.limits.nope": 1.0})


def test_bad_overrides():
    with pytest.raises(ValueError, match="lander.limits.nope"):
        quadland.simulate(overrides={"lander.limits.nope": 1.0})
    with pytest.raises(ValueError, match="lander.limits.v_max"):
        quadland.simulate(overrides={"lander.limits.v_max": -1.0})
    with pytest.raises(ValueError, match="lander.limits.v_max"):
        quadland.simulate(overrides={"lander.limits.v_max": math.nan})
    with pytest.raises(TypeError, match="lander.limits.v_max"):
        quadland.simulate(overrides={"lander.limits.v_max": object()})
    with pytest.raises(TypeError, match="lander.limits.v_max"):
        quadland.simulate(overrides={"lander.limits.v_max": "fast"})
    with pytest.raises(TypeError):
        quadland.simulate(overrides=[("lander.limits.v_max", 1.0)])
    with pytest.raises(TypeError):
        quadland.simulate(overrides={1: 1.0})


def test_bad_arguments(tmp_path):
    with pytest.raises(ValueError, match="no-such-scenario"):
        quadland.simulate("no-such-scenario")
    with pytest.raises(FileNotFoundError):
        quadland.simulate(str(tmp_path / "missing.toml"))
    with pytest.raises(TypeError):
        quadland.simulate(42)
    with pytest.raises(TypeError, match="seed"):
        quadland.simulate(seed=1.5)
    with pytest.raises(TypeError, match="seed"):
        quadland.simulate(seed=True)
    with pytest.raises(ValueError, match="seed"):
        quadland.simulate(seed=-1)
    with pytest.raises(TypeError, match="log"):
        quadland.simulate(log=3)
    bad = tmp_path / "bad.toml"
    bad.write_text("name = 'x'\n[lander.limits]\nv_max = -2.0\n")
    with pytest.raises(ValueError, match="lander.limits.v_max"):
        quadland.simulate(bad)
    with pytest.raises(ValueError, match="n"):
        quadland.sweep("fig6-oscillating", 0)
    with pytest.raises(ValueError, match="n"):
        quadland.sweep("fig6-oscillating", -3)
    with pytest.raises(TypeError, match="n"):
        quadland.sweep("fig6-oscillating", 2.0)
    with pytest.raises(ValueError, match="threads"):
        quadland.sweep("fig6-oscillating", 2, threads=0)
    with pytest.raises(ValueError, match="nope"):
        quadland.sweep("nope", 2)
    with pytest.raises(FileNotFoundError):
        quadland.read_log(tmp_path / "missing.mcap")
    junk = tmp_path / "junk.mcap"
    junk.write_bytes(b"not an mcap file at all")
    with pytest.raises(ValueError):
        quadland.read_log(junk)


def test_scenario_file_roundtrip(tmp_path):
    path = tmp_path / "mine.toml"
    path.write_text(quadland.scenario_toml("fig5-estimation"))
    a = quadland.simulate(path, seed=2)
    b = quadland.simulate(str(path), seed=2)
    c = quadland.simulate("fig5-estimation", seed=2)
    np.testing.assert_array_equal(a.z, b.z)
    np.testing.assert_array_equal(a.z, c.z)


@pytest.fixture(scope="module")
def logged(tmp_path_factory):
    path = tmp_path_factory.mktemp("log") / "run.mcap"
    r = quadland.simulate(seed=5, log=path)
    return r, path


@pytest.fixture(scope="module")
def logged_saturating(tmp_path_factory):
    # Motors with 6.5 N (hover needs 4.9 N, the planned deceleration 7.1 N): the ARC
    # saturates during the landing, so /control's `saturated` flag is exercised both ways.
    path = tmp_path_factory.mktemp("log") / "sat.mcap"
    over = {"lander.arc.u_max": 6.5, "plant.u_max": 6.5, "duration": 35.0}
    return quadland.simulate(seed=5, log=path, overrides=over), path


def check_log_against_run(r, path):
    """Every field of every topic of the MCAP log against the run's arrays (the proposed
    controller logs every topic but /mode at every control step, /mode at each change).

    Equal means bit-equal: the log holds protobuf doubles (or JSON written with float round
    trip), and the trace and the log take the same values. Where the trace has NaN for "does not exist" (no UKF yet,
    no ARC output), the log writes a placeholder, which is checked too."""
    tomllib = pytest.importorskip("tomllib")
    scenario = tomllib.loads(quadland.log_info(path)["attachments"]["scenario.toml"].decode())
    log = quadland.read_log(path)
    assert set(log) == TOPICS
    n = len(r)
    for topic, fields in log.items():
        if topic != "/mode":
            assert {len(v) for v in fields.values()} == {n}, topic
            np.testing.assert_array_equal(fields["t"], r.t, err_msg=topic)

    truth = log["/truth"]
    assert set(truth) == {"t", "z", "z_dot", "zd", "zd_dot", "contact"}
    for f in ("z", "z_dot", "zd", "zd_dot"):
        np.testing.assert_array_equal(truth[f], r[f], err_msg=f)
    contact = truth["contact"]
    assert contact.dtype == bool
    if r.summary["landed"]:
        # Resting on the deck, the plant holds z = z_d (1 nm: rounding of metre-sized
        # values is ~1e-16 m, any real gap or penetration is many orders larger).
        assert np.all(np.abs(r.z[contact] - r.zd[contact]) <= 1e-9)
        # `contact` is "resting on the deck"; the summary's landing time ends at the
        # first touch: resting cannot start before it (a bounce can delay it).
        first = r.t[np.argmax(contact)]
        t_touch = r.summary["trigger_time"] + r.summary["landing_time"]
        assert first >= t_touch - 1e-9
    else:
        assert not contact.any()

    sensors = log["/sensors"]
    assert set(sensors) == {"t", "rel_distance", "accel"}
    np.testing.assert_array_equal(sensors["rel_distance"], r.rel_distance)  # null ↔ NaN
    np.testing.assert_array_equal(sensors["accel"], r.accel_meas)

    est = log["/estimate"]
    assert set(est) == {"t", "x", "p_diag", "nis", "z", "z_dot", "zd", "zd_dot", "zd_ddot", "rel", "rel_dot",
                        "rel_sigma_dot", "rel_jerk_gain", "rel_noise_scale"}
    # σ(ẏ), the whiteness gain k ≥ 1 and the noise scale λ ≥ 0.01 (RELATIVE_OBSERVER_MIN_SCALE)
    # exist exactly where the observer has a state
    has_rel = np.isfinite(est["rel"])
    assert (np.isfinite(est["rel_sigma_dot"]) == has_rel).all()
    assert (np.isfinite(est["rel_noise_scale"]) == has_rel).all()
    assert (est["rel_sigma_dot"][has_rel] >= 0).all() and (est["rel_jerk_gain"][has_rel] >= 1).all()
    assert (est["rel_noise_scale"][has_rel] >= 0.01).all()
    # the relative-state observer's estimate (null ↔ NaN before its first range sample)
    np.testing.assert_array_equal(est["rel"], r.rel_hat)
    np.testing.assert_array_equal(est["rel_dot"], r.rel_dot_hat)
    assert est["x"].shape == (n, 5) and est["p_diag"].shape == (n, 5)
    ready = np.isfinite(r.zd_hat)  # the UKF runs
    assert ready.any() and not ready.all()
    np.testing.assert_array_equal(est["z"], r.z_hat)
    np.testing.assert_array_equal(est["z_dot"], r.z_dot_hat)
    np.testing.assert_array_equal(est["nis"], r.nis)  # null ↔ NaN
    x = est["x"][ready]
    np.testing.assert_array_equal(est["zd"][ready], r.zd_hat[ready])
    np.testing.assert_array_equal(est["zd_dot"][ready], r.zd_dot_hat[ready])
    # x = [z, z_dot, s, c, omega] (eq. 18) and the estimate of eq. (19) from it
    np.testing.assert_array_equal(x[:, 0], r.z_hat[ready])
    np.testing.assert_array_equal(x[:, 1], r.z_dot_hat[ready])
    np.testing.assert_array_equal(x[:, 2], r.zd_hat[ready])
    np.testing.assert_array_equal(x[:, 4], r.omega_hat[ready])
    np.testing.assert_array_equal(x[:, 3] * x[:, 4], r.zd_dot_hat[ready])
    # z̈_d = −s·ω²: the core may multiply in another order, a few ulps apart
    zdd = -x[:, 2] * x[:, 4] ** 2
    assert np.all(np.abs(est["zd_ddot"][ready] - zdd) <= 4 * np.finfo(float).eps * np.abs(zdd))
    assert np.all(est["p_diag"][ready] > 0)  # a covariance diagonal
    # before the UKF runs: no state, no covariance, no platform knowledge (placeholders 0)
    for f in ("x", "p_diag", "zd", "zd_dot", "zd_ddot"):
        assert np.all(est[f][~ready] == 0.0), f

    ref = log["/reference"]
    assert set(ref) == {"t", "z", "z_dot", "z_ddot", "phase"}
    np.testing.assert_array_equal(ref["z"], r.z_ref)
    np.testing.assert_array_equal(ref["z_dot"], r.z_ref_dot)
    np.testing.assert_array_equal(ref["z_ddot"], r.z_ref_ddot)
    assert list(ref["phase"]) == [r.phase_names[int(p)] for p in r.phase]
    assert set(ref["phase"]) <= {x.value for x in quadland.Phase}

    ctl = log["/control"]
    assert set(ctl) == {"t", "u", "theta_hat", "w1", "w2", "saturated"}
    np.testing.assert_array_equal(ctl["u"], r.u)
    ran = np.isfinite(r.theta_hat)  # the ARC produced the thrust
    for f in ("theta_hat", "w1", "w2"):
        np.testing.assert_array_equal(ctl[f][ran], r[f][ran], err_msg=f)
        assert np.all(ctl[f][~ran] == 0.0), f
    u_min, u_max = scenario["lander"]["arc"]["u_min"], scenario["lander"]["arc"]["u_max"]
    at_limit = ran & ((r.u == u_min) | (r.u == u_max))
    np.testing.assert_array_equal(ctl["saturated"], at_limit)

    mode = log["/mode"]
    assert set(mode) == {"t", "mode", "reason"}
    k = np.flatnonzero(np.diff(r.mode) != 0) + 1  # the steps whose mode differs
    np.testing.assert_array_equal(mode["t"], r.t[k])
    assert list(mode["mode"]) == [r.mode_names[int(m)] for m in r.mode[k]]
    assert set(mode["reason"]) <= {x.value for x in quadland.Reason}  # each a core reason
    reasons = [quadland.Reason(x) for x in mode["reason"]]
    assert r.mode_names[int(r.mode[-1])] == r.summary["final_mode"]
    aborts = [f"t={t:.2f}: {x}" for t, m, x in zip(mode["t"], mode["mode"], reasons) if m == "abort"]
    assert aborts == r.summary["abort_reasons"]
    return log


def test_read_log_roundtrip(logged):
    r, path = logged
    log = check_log_against_run(r, path)
    # The truth, logged at the start of each control step, rests ("contact") once the
    # thrust no longer holds the vehicle off the deck. At the touch the thrust is still
    # about the weight; it ramps to idle over `touchdown_ramp` (0.5 s), so resting starts
    # after the touch and at the latest one control period (0.01 s) after the ramp ends.
    first = r.t[np.argmax(log["/truth"]["contact"])]
    t_touch = r.summary["trigger_time"] + r.summary["landing_time"]
    assert 0.0 <= first - t_touch <= 0.5 + 0.01 + 1e-9
    # the default run passes through every phase but "landed" (the flare ends it)
    assert set(log["/reference"]["phase"]) == {"hold", "accelerate", "coast", "decelerate", "flare"}
    assert list(log["/mode"]["mode"]) == ["landing", "touchdown", "off"]
    assert not log["/control"]["saturated"].any()


def test_read_log_roundtrip_saturating(logged_saturating):
    r, path = logged_saturating
    log = check_log_against_run(r, path)
    assert log["/control"]["saturated"].any()


def test_read_log_check_fails_on_any_changed_field(logged, monkeypatch):
    # The round-trip check can fail: for every field of every topic, one changed element
    # (a float moved by one part in 10^6, a flag flipped, a name replaced) is caught. The
    # exceptions: the run's arrays carry no covariance, so /estimate p_diag is only
    # checked for its sign (> 0 with the UKF, 0 before) and a small change passes; nor
    # do they carry the relative observer's σ(ẏ), whiteness gain and noise scale, which the
    # log test above checks for presence and range only.
    r, path = logged
    log = quadland.read_log(path)
    unchecked = {("/estimate", "p_diag"), ("/estimate", "rel_sigma_dot"), ("/estimate", "rel_jerk_gain"),
                 ("/estimate", "rel_noise_scale")}
    changed = 0
    for topic, fields in log.items():
        for field in fields:
            if (topic, field) in unchecked:
                continue
            bad = {t: {f: a.copy() for f, a in fs.items()} for t, fs in log.items()}
            a = bad[topic][field]
            # an element that is a real value (not NaN) and, for floats, not a 0 placeholder
            flat = a.reshape(len(a), -1)
            if a.dtype == bool:
                i = 0
                flat[i, 0] = not flat[i, 0]
            elif a.dtype == object:
                i = len(a) - 1
                a[i] = a[i] + "?"
            else:
                i = np.flatnonzero(np.isfinite(flat[:, 0]) & (flat[:, 0] != 0))[-1]
                flat[i, 0] = flat[i, 0] * (1 + 1e-6)
            monkeypatch.setattr(quadland, "read_log", lambda _p, bad=bad: bad)
            with pytest.raises(AssertionError):
                check_log_against_run(r, path)
            changed += 1
    assert changed == sum(len(f) for f in log.values()) - len(unchecked) == 33


def test_log_info(logged):
    r, path = logged
    info = quadland.log_info(str(path))
    assert info["metadata"]["scenario"] == "fig6-oscillating"
    assert info["metadata"]["seed"] == "5"
    toml_text = info["attachments"]["scenario.toml"].decode()
    assert 'name = "fig6-oscillating"' in toml_text


def check_with_mcap_package(r, path, encoding):
    """The log through the third-party `mcap` reader: channels, schemas, metadata,
    attachment, and /truth's time stamps against the run."""
    reader_mod = pytest.importorskip("mcap.reader")
    with open(path, "rb") as f:
        reader = reader_mod.make_reader(f)
        summary = reader.get_summary()
        assert summary is not None
        topics = {c.topic for c in summary.channels.values()}
        assert topics == (TOPICS | SCENE_TOPICS if encoding == "protobuf" else TOPICS)
        for ch in summary.channels.values():
            schema = summary.schemas[ch.schema_id]
            if encoding == "json":
                assert ch.message_encoding == "json"
                assert schema.encoding == "jsonschema"
                json.loads(schema.data)
            else:
                assert ch.message_encoding == "protobuf"
                assert schema.encoding == "protobuf"
                want = "foxglove." if ch.topic in SCENE_TOPICS else "quadland."
                assert schema.name.startswith(want), (ch.topic, schema.name)
        meta = [m for m in reader.iter_metadata() if m.name == "quadland"]
        assert len(meta) == 1
        assert meta[0].metadata["scenario"] == "fig6-oscillating"
        assert meta[0].metadata["seed"] == "5"
        atts = {a.name: a for a in reader.iter_attachments()}
        assert "scenario.toml" in atts
        assert b"fig6-oscillating" in bytes(atts["scenario.toml"].data)


def test_log_with_mcap_package(logged):
    r, path = logged
    check_with_mcap_package(r, path, "protobuf")


def test_every_message_decodes_with_mcap_protobuf_support(logged):
    # The third-party decoder (mcap-protobuf-support, Google's protobuf runtime) builds the
    # message classes from the schemas in the file: every message of every topic decodes,
    # /truth's fields equal the run's, and the scene topics are Foxglove's messages.
    reader_mod = pytest.importorskip("mcap.reader")
    decoder_mod = pytest.importorskip("mcap_protobuf.decoder")
    r, path = logged
    counts = {}
    truths = []
    with open(path, "rb") as f:
        reader = reader_mod.make_reader(f, decoder_factories=[decoder_mod.DecoderFactory()])
        for schema, channel, message, decoded in reader.iter_decoded_messages():
            counts[channel.topic] = counts.get(channel.topic, 0) + 1
            assert type(decoded).DESCRIPTOR.full_name == schema.name
            if channel.topic == "/truth":
                assert message.log_time == round(decoded.t * 1e9)
                truths.append(decoded)
            elif channel.topic == "/tf":
                assert {t.parent_frame_id for t in decoded.transforms} == {"world"}
                assert {t.child_frame_id for t in decoded.transforms} <= {"deck", "vehicle", "reference"}
            elif channel.topic == "/scene":
                assert {e.id for e in decoded.entities} == {"deck", "vehicle", "reference"}
    assert set(counts) == TOPICS | SCENE_TOPICS
    assert counts["/truth"] == len(r) and counts["/scene"] == 1
    assert [m.t for m in truths] == list(r.t)
    assert [m.z for m in truths] == list(r.z)


def test_json_log(tmp_path):
    # A user who wants JSON asks for it: JSON Schemas, JSON messages, no scene topics, and
    # the crate's reader gives the same columns as for the protobuf log.
    path = tmp_path / "run.json.mcap"
    r = quadland.simulate(seed=5, log=path, log_format="json")
    check_with_mcap_package(r, path, "json")
    reader_mod = pytest.importorskip("mcap.reader")
    with open(path, "rb") as f:
        n = 0
        for schema, channel, message in reader_mod.make_reader(f).iter_messages(topics=["/truth"]):
            assert message.log_time == round(json.loads(message.data)["t"] * 1e9)
            n += 1
    assert n == len(r)
    check_log_against_run(r, path)
    with pytest.raises(ValueError, match="log_format"):
        quadland.simulate(seed=5, log=tmp_path / "x.mcap", log_format="xml")


def test_log_path_types(tmp_path):
    p = tmp_path / "sub" / "dir" / "a.mcap"
    quadland.simulate("fig5-estimation", log=str(p), overrides={"duration": 2.0})
    assert p.is_file()
    assert len(quadland.read_log(pathlib.Path(p))["/truth"]["t"]) == 200


OUTCOMES = {"soft", "firm", "hard", "declined", "aborted", "unfinished", "non_finite"}
ENVELOPES = {"inside", "up_to_twice", "outside"}
SOFT, FIRM = 0.15, 0.3  # quadland_sim::sweep::{SOFT, FIRM}, m/s


def test_sweep_small():
    a = quadland.sweep("fig6-oscillating", 4, seed=7, threads=2)
    b = quadland.sweep("fig6-oscillating", 4, seed=7, threads=1)
    # the row: index, seed, the drawn inputs (flattened in), the deck's significant motion,
    # envelope, outcome, reason, then the summary
    for key in ("index", "seed", "hs", "tp", "gamma", "amplitude_scale", "freq_scale",
                "accel_bias", "latency", "dropout_prob", "burst_prob", "burst_len", "mass",
                "rotor_radius", "control_rate_hz", "sig_deck_speed", "sig_deck_accel",
                "envelope", "outcome", "reason", "landed", "landing_time",
                "touchdown_velocity", "final_mode", "attempts", "contacts",
                "worst_contact_speed", "contacts_outside_landing"):
        assert key in a, key
        assert len(a[key]) == 4
    assert a["landed"].dtype == bool and a["amplitude_scale"].dtype == np.float64
    assert a["burst_len"].dtype == np.int64 and a["outcome"].dtype == object
    np.testing.assert_array_equal(a["index"], np.arange(4))
    for key in a:
        if a[key].dtype == object:
            assert list(a[key]) == list(b[key])
        else:
            np.testing.assert_array_equal(a[key], b[key])
    # fig6 is a sinusoid deck: H_s, T_p, gamma are not drawn (NaN); amplitude and frequency
    # are scaled inside the default ranges of SweepConfig
    assert np.all(np.isnan(a["hs"])) and np.all(np.isnan(a["tp"]))
    assert np.all((0 <= a["amplitude_scale"]) & (a["amplitude_scale"] <= 4))
    assert np.all((1 / 3 <= a["freq_scale"]) & (a["freq_scale"] <= 5 / 3))
    assert np.all(np.abs(a["accel_bias"]) <= 0.3)
    c = quadland.sweep("fig6-oscillating", 4, seed=8)
    assert not np.array_equal(a["amplitude_scale"], c["amplitude_scale"])
    assert set(a["outcome"]) <= OUTCOMES and set(a["envelope"]) <= ENVELOPES
    check_outcomes(a)


def check_outcomes(a):
    """The outcome column agrees with the summary columns it is defined from (the classes
    of quadland_sim::sweep::Outcome), and so does `reason`: empty for a landing, the
    contact for a hard one, else what the lander was waiting for or its last reason."""
    for i in range(len(a["index"])):
        o, r = a["outcome"][i], a["reason"][i]
        if o == "non_finite":
            continue
        if a["contacts"][i] == 0:
            assert o == {"hover": "declined", "abort": "aborted"}.get(a["final_mode"][i], "unfinished")
        elif a["contacts_outside_landing"][i] > 0 or not a["worst_contact_speed"][i] <= FIRM:
            assert o == "hard"
        else:
            assert o == ("soft" if a["worst_contact_speed"][i] <= SOFT else "firm")
        if o in ("soft", "firm"):
            assert r == ""
        elif o == "hard":
            assert r.startswith("contact"), r
        else:
            assert r == (a["final_waiting"][i] or a["last_reason"][i])


def test_sweep_sea_campaign_draws_the_sea():
    # a JONSWAP deck: H_s and T_p drawn in the campaign's ranges, amplitude/freq scales unused
    tomllib = pytest.importorskip("tomllib")  # Python >= 3.11
    ranges = tomllib.loads(quadland.scenario_toml("sea-campaign"))["sweep"]
    a = quadland.sweep("sea-campaign", 3, seed=2, overrides={"duration": 5.0})
    (h0, h1), (t0, t1) = ranges["hs"], ranges["tp"]
    assert np.all((h0 <= a["hs"]) & (a["hs"] <= h1)) and np.all((t0 <= a["tp"]) & (a["tp"] <= t1))
    assert len(set(a["hs"])) == 3  # each run draws its own sea
    assert np.all(a["sig_deck_speed"] > 0)
    assert set(a["outcome"]) <= OUTCOMES and set(a["envelope"]) <= ENVELOPES
    check_outcomes(a)


def test_to_pandas_without_pandas(default_run, monkeypatch):
    import sys

    monkeypatch.setitem(sys.modules, "pandas", None)
    with pytest.raises(ImportError, match="needs pandas"):
        default_run.to_pandas()


def test_override_value_types():
    r = quadland.simulate(
        "fig5-estimation",
        overrides={"duration": 1, "sensors.distance.noise_std": np.float64(0.01)},
    )
    assert len(r) == 100
    with pytest.raises(ValueError, match="sensors.range_noise_std"):
        quadland.simulate(overrides={"sensors.range_noise_std": 0.01})


def test_gil_released_during_sweep():
    import threading

    done = threading.Event()

    def work():
        quadland.sweep("fig6-oscillating", 24, seed=1, threads=1)
        done.set()

    th = threading.Thread(target=work)
    th.start()
    ticks = 0
    while not done.is_set():
        ticks += 1
    th.join()
    # With the GIL held for the whole sweep this loop could only run a handful of times.
    assert ticks > 1000
