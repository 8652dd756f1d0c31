"""quadland: fast, safe and precise quadrotor landing on a heaving platform.

The algorithms are Rust (``quadland-core``); this package is a thin pyo3 binding.
"""

from ._quadland import *  # noqa: F401,F403
from ._quadland import __version__  # noqa: F401
