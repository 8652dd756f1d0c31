"""quadland: fast, safe and precise quadrotor landing on a heaving platform.

The algorithms are Rust (``quadland-core``, ``quadland-sim``); this package is a thin pyo3
binding: the core classes (``Lander``, ``PlatformUkf``, ``TrajectoryGenerator``,
``ArcController``, ...), the core's enums (``Mode``, ``Phase``, ``Reason``, ``Waiting``)
and the simulator (``simulate``, ``sweep``, ``scenarios``, ``scenario_toml``, ``read_log``,
``log_info``). The public names are those of the native module (its ``__all__``).
"""

from ._quadland import *  # noqa: F401,F403
from ._quadland import __version__  # noqa: F401
