"""Type stubs for the native module quadland._quadland (pyo3)."""

import os
from enum import Enum
from typing import Any, Callable, Dict, List, Mapping, Optional, Tuple, Union, final

import numpy as np
import numpy.typing as npt

__all__ = [
    "ArcController",
    "ArcOutput",
    "Command",
    "Diagnostics",
    "InfeasibleError",
    "Innovation",
    "Lander",
    "LanderConfig",
    "LatencyEstimate",
    "Mode",
    "MotionEstimate",
    "Phase",
    "Plan",
    "PlatformState",
    "PlatformUkf",
    "Reason",
    "Reference",
    "RelativeState",
    "SimResult",
    "TrajectoryGenerator",
    "Waiting",
    "__version__",
    "_sweep_chunk",
    "_sweep_plan",
    "log_info",
    "read_log",
    "scenario_toml",
    "scenarios",
    "simulate",
    "sweep",
]

__version__: str

_F64 = npt.NDArray[np.float64]
_ArrayLike = npt.ArrayLike

class InfeasibleError(ValueError):
    """The landing is infeasible for the given state/estimate."""

# The core's enums; each value is the core's `as_str()` text, so members compare equal to
# the plain strings (`Mode.LANDING == "landing"`). At run time the members are enumerated
# from the core enums themselves; stubtest checks that this list matches them.

class Mode(str, Enum):
    HOVER = "hover"
    LANDING = "landing"
    TOUCHDOWN = "touchdown"
    OFF = "off"
    ABORT = "abort"

class Phase(str, Enum):
    ACCELERATE = "accelerate"
    COAST = "coast"
    DECELERATE = "decelerate"
    LANDED = "landed"
    HOLD = "hold"
    FLARE = "flare"
    TERMINAL = "terminal"

class Reason(str, Enum):
    LANDING_STARTED = "landing requested and estimate consistent"
    CONTACT = "contact with the platform"
    MOTORS_OFF = "thrust ramp complete"
    NIS_INCONSISTENT = "estimate inconsistent (mean NIS over threshold)"
    MEASUREMENT_TIMEOUT = "relative distance lost (timeout)"
    ESTIMATOR_FAULT = "estimator numerical fault"
    CLIMB_COMPLETE = "go-around complete, re-estimating"
    CLEARANCE_LOW = "measured clearance below the floor outside a landing"
    CONTACT_NOT_CONFIRMED = "contact not confirmed: airborne in the thrust ramp"
    RELATIVE_VELOCITY_LOST = "relative velocity became too uncertain to continue the landing"
    INFEASIBLE_DECELERATION_TOO_LOW = "a_max <= accel_margin * A * omega^2"
    INFEASIBLE_PLATFORM_TOO_FAST = "platform peak speed A * omega >= v_max"
    INFEASIBLE_BELOW_PLATFORM = "UAV below the predicted platform"
    INFEASIBLE_CANNOT_STOP_ABOVE_PLATFORM = "full deceleration cannot stop above the platform"
    INFEASIBLE_VELOCITY_OUT_OF_BOUNDS = "initial velocity outside |z_dot| <= v_max"
    INFEASIBLE_NUMERICAL_FAILURE = "non-finite intermediate result"

class Waiting(str, Enum):
    COLLECTING_HOVER_DATA = "collecting hover data"
    NO_MEASUREMENTS = "no relative distance"
    HOVER_FIT_FAILED = "hover fit failed, still collecting"
    NOT_CONSISTENT_HEIGHT_VARYING = "height estimate still varying"
    NOT_CONSISTENT_PLATFORM_UNCERTAIN = "platform height/phase uncertain"
    NOT_CONSISTENT_FREQUENCY_UNCERTAIN = "platform frequency uncertain"
    NOT_CONSISTENT_INNOVATIONS_INCONSISTENT = "innovations do not fit the deck model (mean NIS)"
    INFEASIBLE_DECELERATION_TOO_LOW = "a_max <= accel_margin * A * omega^2"
    INFEASIBLE_PLATFORM_TOO_FAST = "platform peak speed A * omega >= v_max"
    INFEASIBLE_BELOW_PLATFORM = "UAV below the predicted platform"
    INFEASIBLE_CANNOT_STOP_ABOVE_PLATFORM = "full deceleration cannot stop above the platform"
    INFEASIBLE_VELOCITY_OUT_OF_BOUNDS = "initial velocity outside |z_dot| <= v_max"
    INFEASIBLE_NUMERICAL_FAILURE = "non-finite intermediate result"
    WINDOW_OBSERVING_TOO_SHORT = "deck observed for too short a time"
    WINDOW_PREDICTION_WINDOW_NOT_FULL = "too few horizon-ahead predictions checked yet"
    WINDOW_PREDICTION_INCONSISTENT = "horizon-ahead deck predictions inconsistent"
    WINDOW_DECK_TOO_FAST = "predicted deck speed over the landing too high"
    WINDOW_DECK_ACCELERATION_TOO_HIGH = "predicted deck acceleration over the landing too high"
    WINDOW_DECK_NOT_QUIESCENT = "deck predicted to move fast at touchdown"
    RELATIVE_VELOCITY_UNCERTAIN = "relative velocity too uncertain for a soft contact"
    CONTROL_RATE_TOO_SLOW = "control rate too slow to land (below 50 Hz)"
    RANGE_LATENCY_UNKNOWN = "range latency still being measured (hover dither)"
    RANGE_LATENCY_OUT_OF_RANGE = "range latency measured beyond the 0.05 s compensated"

@final
class PlatformState:
    def __new__(cls, s: float, c: float, omega: float) -> PlatformState: ...
    @property
    def s(self) -> float: ...
    @property
    def c(self) -> float: ...
    @property
    def omega(self) -> float: ...
    @property
    def zd(self) -> float: ...
    @property
    def zd_dot(self) -> float: ...
    @property
    def zd_ddot(self) -> float: ...
    @property
    def amplitude(self) -> float: ...
    @property
    def phase(self) -> float: ...
    @property
    def peak_acceleration(self) -> float: ...
    @property
    def peak_speed(self) -> float: ...
    def advanced(self, tau: float) -> PlatformState: ...

@final
class Innovation:
    @property
    def residual(self) -> float: ...
    @property
    def variance(self) -> float: ...
    @property
    def nis(self) -> float: ...
    @property
    def accepted(self) -> bool: ...

@final
class LatencyEstimate:
    @property
    def latency(self) -> float: ...
    @property
    def sigma(self) -> float: ...
    @property
    def blocks(self) -> int: ...

@final
class RelativeState:
    @property
    def y(self) -> float: ...
    @property
    def y_dot(self) -> float: ...
    @property
    def deck_accel(self) -> float: ...
    @property
    def sigma_y(self) -> float: ...
    @property
    def sigma_y_dot(self) -> float: ...
    @property
    def jerk_gain(self) -> float: ...
    @property
    def noise_scale(self) -> float: ...

@final
class MotionEstimate:
    @property
    def z(self) -> float: ...
    @property
    def z_dot(self) -> float: ...
    @property
    def zd(self) -> float: ...
    @property
    def zd_dot(self) -> float: ...
    @property
    def zd_ddot(self) -> float: ...
    @property
    def amplitude(self) -> float: ...
    @property
    def phase(self) -> float: ...
    @property
    def omega(self) -> float: ...
    @property
    def sigma_z(self) -> float: ...
    @property
    def sigma_z_dot(self) -> float: ...
    @property
    def sigma_zd(self) -> float: ...
    @property
    def sigma_zd_dot(self) -> float: ...
    @property
    def sigma_zd_ddot(self) -> float: ...
    @property
    def sigma_amplitude(self) -> float: ...
    @property
    def sigma_phase(self) -> float: ...
    @property
    def sigma_omega(self) -> float: ...
    @property
    def accel_bias(self) -> float: ...
    @property
    def sigma_accel_bias(self) -> float: ...
    @property
    def platform(self) -> PlatformState: ...
    @property
    def relative_distance(self) -> float: ...
    def to_dict(self) -> Dict[str, Any]: ...

@final
class Reference:
    def __new__(
        cls,
        z: float,
        z_dot: float = 0.0,
        z_ddot: float = 0.0,
        phase: Union[Phase, str, None] = None,
    ) -> Reference: ...
    @property
    def z(self) -> float: ...
    @property
    def z_dot(self) -> float: ...
    @property
    def z_ddot(self) -> float: ...
    @property
    def phase(self) -> Phase: ...

@final
class Plan:
    @property
    def phase(self) -> Phase: ...
    @property
    def accel_end(self) -> float: ...
    @property
    def decel_start(self) -> float: ...
    @property
    def touchdown(self) -> float: ...

@final
class ArcOutput:
    @property
    def u(self) -> float: ...
    @property
    def u_unsaturated(self) -> float: ...
    @property
    def w1(self) -> float: ...
    @property
    def w2(self) -> float: ...
    @property
    def phi_hat(self) -> float: ...
    @property
    def theta_hat(self) -> float: ...
    @property
    def saturated(self) -> bool: ...
    @property
    def u_a(self) -> float: ...
    @property
    def u_s1(self) -> float: ...
    @property
    def u_s2(self) -> float: ...

@final
class PlatformUkf:
    """The UKF of §V on the 6-state x = [z, z_dot, s, c, omega, b] (eq. 18 plus the
    accelerometer bias b, m/s^2): x0 shape (6,), P0/Q (6, 6). A (5,) state is refused."""

    def __new__(
        cls,
        x0: _ArrayLike,
        P0: _ArrayLike,
        Q: _ArrayLike,
        R: Union[float, _ArrayLike],
        *,
        alpha: float = ...,
        beta: float = ...,
        kappa: float = ...,
        gate: Optional[float] = ...,
        latency: float = ...,
    ) -> PlatformUkf: ...
    @classmethod
    def from_noise_densities(
        cls,
        x0: _ArrayLike,
        P0: _ArrayLike,
        *,
        accel: float,
        platform: float,
        omega: float,
        R: Union[float, _ArrayLike],
        accel_bias: float = ...,
        platform_bandwidth: float = ...,
        alpha: float = ...,
        beta: float = ...,
        kappa: float = ...,
        gate: Optional[float] = ...,
        latency: float = ...,
    ) -> PlatformUkf: ...
    def predict(self, dt: float, accel: float) -> None: ...
    def update(self, rel_distance: float) -> Innovation: ...
    def estimate(self) -> MotionEstimate: ...
    def platform_state(self) -> PlatformState: ...
    @property
    def x(self) -> _F64: ...
    @property
    def P(self) -> _F64: ...
    @property
    def R(self) -> float: ...
    @property
    def gate(self) -> Optional[float]: ...
    @property
    def latency(self) -> float: ...
    def predict_platform(self, horizon: float) -> Tuple[PlatformState, float, float]: ...
    def process_noise(self, dt: float) -> _F64: ...
    def set_state(self, x: _ArrayLike, P: _ArrayLike) -> None: ...

@final
class TrajectoryGenerator:
    def __new__(
        cls,
        v_max: float,
        a_min: float,
        a_max: float,
        *,
        accel_margin: float = ...,
        touchdown_tolerance: float = ...,
        max_touchdown_speed: float = ...,
        decel_reserve: float = ...,
    ) -> TrajectoryGenerator: ...
    def start(self, z: float, z_dot: float, platform: PlatformState) -> Reference: ...
    def step(self, dt: float, platform: PlatformState) -> Reference: ...
    def plan(self, platform: PlatformState) -> Plan: ...
    def plan_from(self, z: float, z_dot: float, platform: PlatformState) -> Plan: ...
    def reset(self) -> None: ...
    @property
    def landed(self) -> bool: ...
    @property
    def active(self) -> bool: ...
    @property
    def phase(self) -> Phase: ...
    @property
    def reference(self) -> Reference: ...
    @property
    def elapsed(self) -> float: ...
    @property
    def touchdown(self) -> Optional[Tuple[float, float, float]]: ...

@final
class ArcController:
    def __new__(
        cls,
        mass: float = ...,
        k_g_max: float = ...,
        k1: float = ...,
        k2: float = ...,
        gamma: float = ...,
        epsilon: float = ...,
        u_min: float = ...,
        u_max: float = ...,
        theta_hat_init: Optional[float] = ...,
        adapt: bool = ...,
        mass_uncertainty: float = ...,
    ) -> ArcController: ...
    def step(self, dt: float, reference: Reference, z_hat: float, z_hat_dot: float) -> float: ...
    @property
    def theta_hat(self) -> float: ...
    @property
    def theta_bounds(self) -> Tuple[float, float]: ...
    @property
    def adapt(self) -> bool: ...
    @adapt.setter
    def adapt(self, on: bool) -> None: ...
    @property
    def last_output(self) -> Optional[ArcOutput]: ...
    def reset(self) -> None: ...

@final
class LanderConfig:
    def __new__(cls, d: Optional[Any] = None) -> LanderConfig: ...
    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> LanderConfig: ...
    def to_dict(self) -> dict[str, Any]: ...
    @property
    def mass(self) -> float: ...
    @property
    def v_max(self) -> float: ...
    @property
    def a_min(self) -> float: ...
    @property
    def a_max(self) -> float: ...
    @property
    def u_max(self) -> float: ...
    @property
    def range_sigma(self) -> float: ...
    @property
    def gate(self) -> Optional[float]: ...
    @property
    def init_window(self) -> float: ...
    @property
    def safe_height(self) -> float: ...
    @property
    def max_attempts(self) -> int: ...
    def __eq__(self, other: object, /) -> bool: ...

@final
class Command:
    @property
    def thrust(self) -> float: ...
    @property
    def mode(self) -> Mode: ...
    @property
    def change(self) -> Optional[Tuple[Mode, Mode, Reason]]: ...

@final
class Diagnostics:
    @property
    def waiting(self) -> Optional[Waiting]: ...
    @property
    def reference(self) -> Reference: ...
    @property
    def estimate(self) -> MotionEstimate: ...
    @property
    def estimator_ready(self) -> bool: ...
    @property
    def innovation(self) -> Optional[Innovation]: ...
    @property
    def nis_mean(self) -> float: ...
    @property
    def control(self) -> Optional[ArcOutput]: ...
    @property
    def relative(self) -> Optional[RelativeState]: ...
    @property
    def range_latency(self) -> float: ...
    @property
    def latency(self) -> Optional[LatencyEstimate]: ...

@final
class Lander:
    def __new__(cls, config: Union[LanderConfig, dict[str, Any], None] = None) -> Lander: ...
    def step(self, dt: float, accel: float, rel_distance: Optional[float] = None) -> Command: ...
    def diagnostics(self) -> Optional[Diagnostics]: ...
    def request_landing(self) -> None: ...
    def cancel_landing(self) -> None: ...
    @property
    def mode(self) -> Mode: ...
    @property
    def config(self) -> LanderConfig: ...
    @property
    def time(self) -> float: ...
    @property
    def estimator_ready(self) -> bool: ...
    @property
    def attempts(self) -> int: ...
    @property
    def landing_requested(self) -> bool: ...
    def estimate(self) -> MotionEstimate: ...

# ---------------------------------------------------------------------------------------
# simulator (quadland-sim)
# ---------------------------------------------------------------------------------------

_Scenario = Union[str, "os.PathLike[str]"]
_OverrideValue = Union[bool, int, float, str, None, List[Any], Tuple[Any, ...], Dict[str, Any]]

@final
class SimResult:
    """One run of simulate(): a float64 array per signal, the summary, name maps."""

    @property
    def signals(self) -> List[str]: ...
    @property
    def summary(self) -> Dict[str, Any]: ...
    @property
    def mode_names(self) -> Dict[int, str]: ...
    @property
    def phase_names(self) -> Dict[int, str]: ...
    @property
    def scenario(self) -> str: ...
    @property
    def seed(self) -> int: ...
    def to_pandas(self) -> Any: ...
    def __getitem__(self, key: str, /) -> _F64: ...
    def __getattr__(self, name: str) -> _F64: ...
    def __contains__(self, key: str, /) -> bool: ...
    def __len__(self) -> int: ...
    def __dir__(self) -> List[str]: ...

def simulate(
    scenario: Optional[_Scenario] = None,
    *,
    seed: Optional[int] = None,
    log: Optional[_Scenario] = None,
    overrides: Optional[Mapping[str, _OverrideValue]] = None,
    log_format: str = "protobuf",
) -> SimResult: ...
# sweep(): one array per column of quadland_sim::SweepRow, nested structs flattened in:
# index, seed, the drawn inputs (hs, tp, gamma — NaN for a deck that is not a sea —,
# amplitude_scale, freq_scale, accel_bias, latency, dropout_prob, burst_prob, burst_len,
# mass, rotor_radius, control_rate_hz), sig_deck_speed, sig_deck_accel, envelope
# ("inside" | "up_to_twice" | "outside"), outcome ("soft" | "firm" | "hard" | "declined" |
# "aborted" | "unfinished" | "non_finite"), reason, then the summary's fields.
def sweep(
    scenario: _Scenario,
    n: int,
    *,
    seed: Optional[int] = None,
    threads: Optional[int] = None,
    overrides: Optional[Mapping[str, _OverrideValue]] = None,
    progress: Optional[Callable[[int], object]] = None,
) -> Dict[str, npt.NDArray[Any]]: ...

# The executor path of quadland.sweep: the checked campaign as (TOML text, n, seed), and a
# worker's chunk (runs start .. start + n of it).
def _sweep_plan(
    scenario: _Scenario,
    n: int,
    *,
    seed: Optional[int] = None,
    threads: Optional[int] = None,
    overrides: Optional[Mapping[str, _OverrideValue]] = None,
) -> Tuple[str, int, int]: ...
def _sweep_chunk(
    scenario_toml: str,
    start: int,
    n: int,
    seed: int,
    *,
    threads: Optional[int] = None,
) -> Dict[str, npt.NDArray[Any]]: ...
def scenarios() -> List[str]: ...
def scenario_toml(scenario: _Scenario) -> str: ...
def read_log(path: _Scenario) -> Dict[str, Dict[str, npt.NDArray[Any]]]: ...
def log_info(path: _Scenario) -> Dict[str, Dict[str, Any]]: ...
