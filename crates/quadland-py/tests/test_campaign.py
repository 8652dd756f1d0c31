"""Campaigns on executors (issue: sweeps past one machine) and interruptible native calls.

Run i of a campaign depends only on (seed, i), so a campaign cut into chunks and run on a
process pool or a Dask cluster must give *identical* arrays to the local sweep: equality
here is exact, with no tolerance, because the same f64 arithmetic runs on the same inputs.
"""

from __future__ import annotations

import concurrent.futures as cf
import os
import re
import signal
import subprocess
import sys
import textwrap
import time

import numpy as np
import pytest

import quadland

# The paper's default scenario: a run is about 25 ms, so 200 runs take seconds.
SCENARIO = "fig6-oscillating"
N = 200
SEED = 7


def assert_identical(a: dict, b: dict) -> None:
    assert list(a) == list(b), "same columns in the same order"
    for k in a:
        x, y = a[k], b[k]
        assert x.dtype == y.dtype, k
        assert x.shape == y.shape, k
        if x.dtype == object:
            assert list(x) == list(y), k
        else:
            # Bitwise equality; NaN (an input not drawn, a time never reached) equals NaN.
            np.testing.assert_array_equal(x, y, err_msg=k, strict=True)


@pytest.fixture(scope="module")
def local() -> dict:
    return quadland.sweep(SCENARIO, N, seed=SEED)


def test_the_local_sweep_is_in_run_order(local: dict) -> None:
    assert list(local["index"]) == list(range(N))
    assert len(set(local["seed"].tolist())) == N


def test_a_process_pool_gives_the_local_result(local: dict) -> None:
    with cf.ProcessPoolExecutor(max_workers=2) as ex:
        got = quadland.sweep(SCENARIO, N, seed=SEED, executor=ex)
    assert_identical(local, got)


def test_a_dask_local_cluster_gives_the_local_result(local: dict) -> None:
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    ) as cluster, distributed.Client(cluster) as client:
        got = quadland.sweep(SCENARIO, N, seed=SEED, executor=client.get_executor())
    assert_identical(local, got)


@pytest.mark.parametrize("chunk_size", [1, 7, N])
def test_the_chunking_does_not_change_the_result(local: dict, chunk_size: int) -> None:
    # Threads suffice here: the native chunk releases the GIL.
    n = 24
    with cf.ThreadPoolExecutor(max_workers=2) as ex:
        got = quadland.sweep(SCENARIO, n, seed=SEED, executor=ex, chunk_size=chunk_size)
    assert_identical({k: v[:n] for k, v in local.items()}, got)


class SpyExecutor(cf.Executor):
    """A thread pool that records what is submitted to it."""

    def __init__(self, workers: int = 1) -> None:
        self.inner = cf.ThreadPoolExecutor(max_workers=workers)
        self.futures: list = []

    def submit(self, fn, /, *args, **kwargs):  # type: ignore[override]
        f = self.inner.submit(fn, *args, **kwargs)
        self.futures.append(f)
        return f

    def shutdown(self, wait: bool = True, *, cancel_futures: bool = False) -> None:
        self.inner.shutdown(wait=wait, cancel_futures=cancel_futures)


def test_what_travels_is_plain_data() -> None:
    spy = SpyExecutor()
    quadland.sweep(SCENARIO, 4, seed=SEED, executor=spy, chunk_size=2,
                   overrides={"lander.limits.v_max": 1.5})
    spy.shutdown()
    assert len(spy.futures) == 2
    text, n, seed = quadland._quadland._sweep_plan(
        SCENARIO, 4, seed=SEED, overrides={"lander.limits.v_max": 1.5}
    )
    assert (n, seed) == (4, SEED)
    assert re.search(r"v_max = 1\.5\b", text), "the overrides travel inside the TOML text"


@pytest.mark.parametrize(
    "overrides",
    [{"lander.limits.v_max": -1.0}, {"no.such.key": 1}, {"sweep.latency": [0.05, 0.01]}],
)
def test_a_bad_override_fails_fast_with_the_local_error(overrides: dict) -> None:
    with pytest.raises(ValueError) as local_err:
        quadland.sweep(SCENARIO, 10, seed=SEED, overrides=overrides)
    spy = SpyExecutor()
    with pytest.raises(ValueError) as exec_err:
        quadland.sweep(SCENARIO, 10, seed=SEED, overrides=overrides, executor=spy)
    spy.shutdown()
    assert str(exec_err.value) == str(local_err.value)
    assert spy.futures == [], "nothing is submitted for a campaign that cannot run"


def test_a_run_that_fails_in_a_worker_raises_the_same_exception_naming_the_run() -> None:
    # A latency drawn above what the sensor's buffer holds (1024 samples at 100 Hz: 10.2 s)
    # passes the campaign's checks but fails that run's set-up, inside the worker.
    ov = {"sweep.latency": [0.0, 20.0]}
    with pytest.raises(ValueError) as local_err:
        quadland.sweep(SCENARIO, 8, seed=SEED, overrides=ov)
    with cf.ProcessPoolExecutor(max_workers=2) as ex:
        with pytest.raises(ValueError) as exec_err:
            quadland.sweep(SCENARIO, 8, seed=SEED, overrides=ov, executor=ex, chunk_size=1)
    pat = re.compile(r"^run (\d+): (.*)$")
    m_local, m_exec = pat.match(str(local_err.value)), pat.match(str(exec_err.value))
    assert m_local and m_exec, (str(local_err.value), str(exec_err.value))
    assert int(m_exec.group(1)) < 8
    # Which failing run is reported first may differ; what failed is the same kind.
    assert "latency" in m_local.group(2) and "latency" in m_exec.group(2)


def test_progress_is_reported_up_to_n() -> None:
    seen_local: list = []
    quadland.sweep(SCENARIO, 12, seed=SEED, progress=lambda d, n: seen_local.append((d, n)))
    seen_exec: list = []
    with cf.ThreadPoolExecutor(max_workers=2) as ex:
        quadland.sweep(SCENARIO, 12, seed=SEED, executor=ex, chunk_size=5,
                       progress=lambda d, n: seen_exec.append((d, n)))
    for seen in (seen_local, seen_exec):
        done = [d for d, _ in seen]
        assert done == sorted(done) and done[-1] == 12
        assert all(n == 12 for _, n in seen)
    # One report per chunk (5, 5, 2 runs) as each completes: the chunks finish in any
    # order (concurrent.futures.as_completed), so the increments are the chunk sizes in
    # some order (5, 7, 12 is as right as 5, 10, 12).
    done = [d for d, _ in seen_exec]
    assert sorted(b - a for a, b in zip([0] + done, done)) == [2, 5, 5]


def test_an_interrupt_cancels_the_outstanding_chunks() -> None:
    # A KeyboardInterrupt in the client while it waits (raised here from the progress
    # callback, where Ctrl-C would land) cancels every chunk that has not started.
    spy = SpyExecutor(workers=1)

    def interrupt(done: int, n: int) -> None:
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        quadland.sweep(SCENARIO, 40, seed=SEED, executor=spy, chunk_size=2, progress=interrupt)
    spy.shutdown(wait=True)
    assert len(spy.futures) == 20
    cancelled = sum(f.cancelled() for f in spy.futures)
    ran = sum(f.done() and not f.cancelled() for f in spy.futures)
    assert cancelled >= 15 and cancelled + ran == 20, (cancelled, ran)


@pytest.mark.parametrize(
    "kwargs, err",
    [
        ({"chunk_size": 0}, ValueError),
        ({"chunk_size": 2.5}, TypeError),
        ({"executor": "dask"}, TypeError),
        ({"progress": "yes"}, TypeError),
    ],
)
def test_bad_campaign_arguments_are_typed_errors(kwargs: dict, err: type) -> None:
    if "executor" not in kwargs and "progress" not in kwargs:
        kwargs = {**kwargs, "executor": SpyExecutor()}
    with pytest.raises(err):
        quadland.sweep(SCENARIO, 4, seed=SEED, **kwargs)


# ----------------------------------------------------------------------------------------
# Ctrl-C in long native calls: a real SIGINT to a real Python process.
# ----------------------------------------------------------------------------------------


def _interrupt_after_start(code: str) -> tuple:
    """Runs `code` in a child Python, waits for it to print READY and then 0.5 s more (so
    that the native call is under way), sends SIGINT and returns (seconds from the signal
    to the exit, returncode, stderr)."""
    child = subprocess.Popen(
        [sys.executable, "-c", textwrap.dedent(code)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        assert child.stdout is not None
        assert child.stdout.readline().strip() == "READY"
        time.sleep(0.5)
        assert child.poll() is None, "the call is still running when the signal comes"
        t0 = time.monotonic()
        os.kill(child.pid, signal.SIGINT)
        _, stderr = child.communicate(timeout=30)
        return time.monotonic() - t0, child.returncode, stderr
    finally:
        if child.poll() is None:
            child.kill()
            child.wait()


def test_ctrl_c_interrupts_a_long_local_sweep() -> None:
    dt, rc, err = _interrupt_after_start(
        """
        import quadland
        print("READY", flush=True)
        quadland.sweep("fig6-oscillating", 10**7)
        print("FINISHED", flush=True)
        """
    )
    assert "KeyboardInterrupt" in err and rc != 0, err
    # The poll is every 50 ms and a run stops at its next step; 1 s (the requirement)
    # leaves room for the interpreter's exit on a loaded 2-core machine.
    assert dt < 1.0, dt


def test_ctrl_c_interrupts_a_long_simulation_and_leaves_a_complete_log(tmp_path) -> None:
    # The landing request moved to the end: with the scenario's own request (at 1 000 s)
    # the run lands and ends at 1 004 s whatever the duration, 0.6 s of wall time since the
    # hover step got cheaper, so the child could finish before the signal (it did once).
    # Hovering, the 10⁵ s take about 35 s.
    log = tmp_path / "long.mcap"
    dt, rc, err = _interrupt_after_start(
        f"""
        import quadland
        print("READY", flush=True)
        quadland.simulate("fig5-estimation", log={str(log)!r},
                          overrides={{"duration": 100000.0, "land_request_at": 100000.0}})
        """
    )
    assert "KeyboardInterrupt" in err and rc != 0, err
    assert dt < 1.0, dt
    # Nothing half-written: the log is a complete MCAP (footer and summary) of the run so
    # far, which the reader opens.
    topics = quadland.read_log(log)
    assert len(topics["/truth"]["t"]) > 0
