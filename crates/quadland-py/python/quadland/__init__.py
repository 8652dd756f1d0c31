"""quadland: fast, safe and precise quadrotor landing on a heaving platform.

The algorithms are Rust (``quadland-core``, ``quadland-sim``); this package is a thin pyo3
binding: the core classes (``Lander``, ``PlatformUkf``, ``TrajectoryGenerator``,
``ArcController``, ..., the enums ``Mode``, ``Phase``, ``Reason``, ``Waiting``) and the simulator (``simulate``, ``sweep``, ``scenarios``,
``scenario_toml``, ``read_log``, ``log_info``).
"""

from ._quadland import *  # noqa: F401,F403
from ._quadland import __version__  # noqa: F401

__all__ = [
    "ArcController",
    "ArcOutput",
    "Command",
    "Diagnostics",
    "InfeasibleError",
    "Innovation",
    "Lander",
    "LanderConfig",
    "Mode",
    "MotionEstimate",
    "Phase",
    "Plan",
    "PlatformState",
    "PlatformUkf",
    "Reason",
    "Reference",
    "SimResult",
    "TrajectoryGenerator",
    "Waiting",
    "__version__",
    "log_info",
    "read_log",
    "scenario_toml",
    "scenarios",
    "simulate",
    "sweep",
]
