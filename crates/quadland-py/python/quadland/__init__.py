"""quadland: fast, safe and precise quadrotor landing on a heaving platform.

The algorithms are Rust (``quadland-core``, ``quadland-sim``); this package is a thin pyo3
binding: the core classes (``Lander``, ``PlatformUkf``, ``TrajectoryGenerator``,
``ArcController``, ...), the core's enums (``Mode``, ``Phase``, ``Reason``, ``Waiting``)
and the simulator (``simulate``, ``sweep``, ``scenarios``, ``scenario_toml``, ``read_log``,
``log_info``). The public names are those of the native module (its ``__all__``), with
``sweep`` wrapped (``quadland._campaign``) to take an ``executor=`` (any
``concurrent.futures.Executor``: a process pool, a Dask cluster, Ray) and ``progress=``.
"""

from ._quadland import *  # noqa: F401,F403
from ._quadland import __version__  # noqa: F401
# The wrapper (executor=, progress=True) replaces the native sweep it calls.
from ._campaign import sweep  # type: ignore[assignment]  # noqa: F401
