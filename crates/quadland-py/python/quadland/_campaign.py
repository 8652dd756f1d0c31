"""Campaigns: ``sweep`` on the local cores, or cut into chunks on any
``concurrent.futures.Executor`` (a process pool, a Dask cluster, Ray through a small adapter).

Run i of a campaign depends only on ``(seed, i)``, so how the runs are cut into chunks and
where the chunks run does not change the result: it is identical, array for array, to the
local sweep.
"""

from __future__ import annotations

import concurrent.futures
import math
from typing import Any, Callable, Dict, List, Mapping, Optional, Tuple, Union

import numpy as np
import numpy.typing as npt

from . import _quadland

__all__ = ["sweep"]

ProgressArg = Union[bool, Callable[[int, int], object], None]

#: Default number of chunks a campaign is cut into on an executor (see ``chunk_size``).
DEFAULT_CHUNKS = 100
#: Largest default chunk, runs.
MAX_DEFAULT_CHUNK = 256


def _run_chunk(
    scenario_toml: str, start: int, count: int, seed: int, threads: Optional[int]
) -> Dict[str, npt.NDArray[Any]]:
    """What a worker runs: runs ``start .. start + count`` of the campaign, natively, with the
    GIL released. Module level, so that every executor can pickle it by reference."""
    return _quadland._sweep_chunk(scenario_toml, start, count, seed, threads=threads)


class _Progress:
    """``progress`` as a callable ``(runs_done, n)``: a tqdm bar for ``True``, the user's
    callable as given, nothing for ``False``/``None``."""

    def __init__(self, progress: ProgressArg, n: int) -> None:
        self.n = n
        self.bar: Any = None
        self.fn: Optional[Callable[[int, int], object]] = None
        if progress is True:
            from tqdm.auto import tqdm  # type: ignore[import-untyped]

            self.bar = tqdm(total=n, unit="run", desc="sweep", smoothing=0.05)
        elif callable(progress):
            self.fn = progress
        elif progress not in (False, None):
            raise TypeError(
                "`progress` must be a bool or a callable (runs_done, n) "
                f"(got {type(progress).__name__})"
            )

    @property
    def active(self) -> bool:
        return self.bar is not None or self.fn is not None

    def __call__(self, done: int) -> None:
        if self.bar is not None:
            self.bar.update(done - self.bar.n)
        if self.fn is not None:
            self.fn(done, self.n)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()


def _chunks(n: int, chunk_size: Optional[int]) -> List[Tuple[int, int]]:
    if chunk_size is None:
        size = min(MAX_DEFAULT_CHUNK, max(1, math.ceil(n / DEFAULT_CHUNKS)))
    else:
        if isinstance(chunk_size, bool) or not isinstance(chunk_size, int):
            raise TypeError(
                f"`chunk_size` must be an int or None (got {type(chunk_size).__name__})"
            )
        if chunk_size < 1:
            raise ValueError(f"`chunk_size` must be >= 1 (got {chunk_size})")
        size = chunk_size
    return [(start, min(size, n - start)) for start in range(0, n, size)]


def _concat(parts: List[Dict[str, npt.NDArray[Any]]]) -> Dict[str, npt.NDArray[Any]]:
    return {key: np.concatenate([p[key] for p in parts]) for key in parts[0]}


def sweep(
    scenario: Any,
    n: int,
    *,
    seed: Optional[int] = None,
    threads: Optional[int] = None,
    overrides: Optional[Mapping[str, Any]] = None,
    executor: Optional[concurrent.futures.Executor] = None,
    chunk_size: Optional[int] = None,
    progress: ProgressArg = False,
) -> Dict[str, npt.NDArray[Any]]:
    """Monte Carlo: ``n`` randomized copies of ``scenario`` after ``overrides``, randomized as
    the CLI's ``quadland sweep`` does. Returns one numpy array per column of the sweep row
    (``index``, ``seed``, the drawn inputs, ``envelope``, ``outcome``, ``reason``, the run
    summary's fields; see ``quadland._quadland.sweep``), in run order.

    ``scenario`` is a built-in name or a path to a TOML file; ``overrides`` a dict
    ``{"dotted.key": value}`` as in ``simulate``. Run i's inputs depend only on
    ``(seed, i)`` (``seed`` None: 0), so the result depends on neither ``threads``, nor
    ``executor``, nor ``chunk_size``.

    Without ``executor`` the runs go to a local rayon pool of ``threads`` threads (None: one
    per core). With one (any ``concurrent.futures.Executor``: ``ProcessPoolExecutor``, a
    Dask ``Client.get_executor()``, Ray through the adapter in the README), the campaign is
    checked here first (a bad scenario or override raises the same error as locally, and
    nothing is submitted), then cut into chunks of ``chunk_size`` runs (None: about
    ``n/100``, at most 256). The scenario travels to the workers as TOML text, not as a
    path; each worker runs its chunk natively on ``threads`` threads (None there: 1, the
    executor provides the parallelism) with the GIL released. A run that fails in a worker
    raises the same exception type here, its message naming the run index.

    ``progress``: True shows a tqdm bar; a callable is called as ``progress(runs_done, n)``.

    Ctrl-C (``KeyboardInterrupt``) stops a local sweep within half a second; on an executor
    it cancels every chunk not yet running and re-raises.
    """
    bar = _Progress(progress, n if isinstance(n, int) else 0)
    try:
        if executor is None:
            return _quadland.sweep(
                scenario,
                n,
                seed=seed,
                threads=threads,
                overrides=overrides,
                progress=bar if bar.active else None,
            )
        return _sweep_on(executor, scenario, n, seed, threads, overrides, chunk_size, bar)
    finally:
        bar.close()


def _sweep_on(
    executor: concurrent.futures.Executor,
    scenario: Any,
    n: int,
    seed: Optional[int],
    threads: Optional[int],
    overrides: Optional[Mapping[str, Any]],
    chunk_size: Optional[int],
    bar: _Progress,
) -> Dict[str, npt.NDArray[Any]]:
    if not hasattr(executor, "submit"):
        raise TypeError(
            "`executor` must be a concurrent.futures.Executor (got "
            f"{type(executor).__name__})"
        )
    text, n, seed_ = _quadland._sweep_plan(
        scenario, n, seed=seed, threads=threads, overrides=overrides
    )
    chunks = _chunks(n, chunk_size)
    worker_threads = 1 if threads is None else threads
    futures: Dict[concurrent.futures.Future[Any], int] = {}
    parts: List[Optional[Dict[str, npt.NDArray[Any]]]] = [None] * len(chunks)
    try:
        for k, (start, count) in enumerate(chunks):
            fut = executor.submit(_run_chunk, text, start, count, seed_, worker_threads)
            futures[fut] = k
        done = 0
        for fut in concurrent.futures.as_completed(futures):
            k = futures[fut]
            parts[k] = fut.result()
            done += chunks[k][1]
            if bar.active:
                bar(done)
    except BaseException:
        for fut in futures:
            fut.cancel()
        raise
    return _concat([p for p in parts if p is not None])
