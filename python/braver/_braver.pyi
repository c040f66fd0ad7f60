"""Type stubs of the Rust extension ``braver._braver`` (see python/src/*.rs for each docstring)."""

from os import PathLike
from typing import Any, Callable, Mapping, Optional, Sequence, TypedDict, Union

import numpy as np
import numpy.typing as npt

_Path = Union[str, "PathLike[str]"]
_Num = Union[float, int]
_Coeffs = Union[Sequence[float], npt.ArrayLike]
_Arrays = dict[str, Any]

STATE_NAMES: list[str]
INPUT_NAMES: list[str]
LINEAR_STATE_NAMES: list[str]
BRAVER_TOML: str

class _Trim(TypedDict):
    """What `Aircraft.trim` returns (SI units, radians)."""

    airspeed_mps: float
    flight_path_rad: float
    alpha_rad: float
    theta_rad: float
    elevator_rad: float
    aileron_rad: float
    throttle: float
    thrust_n: float
    rotor_speed_radps: float
    lift_coefficient: float
    dynamic_pressure_pa: float
    residual: float

class _SteadyTrim(_Trim):
    """What `Aircraft.trim_steady` returns: the trim's keys and the turn's."""

    bank_rad: float
    turn_rate_radps: float
    turn_radius_m: Optional[float]
    rudder_rad: float
    load_factor: float

class Aircraft:
    def __init__(self, path: Optional[_Path] = None) -> None: ...
    def airframe(self) -> dict[str, Any]: ...
    def derivatives(self) -> dict[str, float]: ...
    def derivatives_at(self, airspeed_mps: float) -> dict[str, Any]: ...
    def surface_moment_per_rad(self, dynamic_pressure_pa: float) -> tuple[float, float, float]: ...
    def trim(self, airspeed_mps: float, flight_path_rad: float = 0.0) -> _Trim: ...
    def modes(self, airspeed_mps: float) -> dict[str, Any]: ...
    def handling_qualities(
        self, airspeeds_mps: Union[float, Sequence[float]], phase: str = "B"
    ) -> list[dict[str, Any]]: ...
    def linearize(self, airspeed_mps: float) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]: ...
    def trim_steady(self, airspeed_mps: float, flight_path_rad: float = 0.0, bank_rad: float = 0.0) -> _SteadyTrim: ...
    def linear_model(
        self, airspeed_mps: float, flight_path_rad: float = 0.0, bank_rad: float = 0.0
    ) -> dict[str, Any]: ...
    def sweep(
        self,
        airspeeds_mps: Union[float, Sequence[float]],
        flight_paths_rad: Optional[Union[float, Sequence[float]]] = None,
        banks_rad: Optional[Union[float, Sequence[float]]] = None,
        modes: bool = True,
    ) -> list[dict[str, Any]]: ...

class Simulator:
    def __init__(
        self,
        scenario: Optional[str] = None,
        *,
        airframe: Optional[_Path] = None,
        gains: Optional[Mapping[str, Union[float, str]]] = None,
        estimator: Optional[Mapping[str, Union[float, bool]]] = None,
        duration_s: Optional[float] = None,
        airspeed_mps: Optional[float] = None,
        bank_deg: Optional[float] = None,
        pitch_deg: Optional[float] = None,
        pilot: Optional[str] = None,
        climb_m: Optional[float] = None,
        heading_deg: Optional[float] = None,
        wind_ned_mps: Optional[Sequence[float]] = None,
        turbulence_w20_mps: Optional[float] = None,
        seed: Optional[int] = None,
        rotational_gusts: Optional[bool] = None,
        physics_rate_hz: Optional[int] = None,
        control_rate_hz: Optional[int] = None,
        integrator: Optional[str] = None,
        sensors: Optional[bool] = None,
        sensor_model: Optional[str] = None,
        barometer: Optional[bool] = None,
    ) -> None: ...
    def reset(self) -> None: ...
    def step(self, n: int = 1, controls: Optional[Mapping[str, float]] = None) -> Optional[dict[str, Any]]: ...
    def run(self, duration_s: Optional[float] = None) -> _Arrays: ...
    @property
    def time_s(self) -> float: ...
    @property
    def steps_taken(self) -> int: ...
    @property
    def state(self) -> dict[str, Any]: ...
    def set_state(self, state: Mapping[str, Any]) -> None: ...
    @property
    def controls(self) -> dict[str, float]: ...
    @property
    def gains(self) -> dict[str, Union[float, str]]: ...
    @property
    def estimator(self) -> dict[str, Union[float, bool]]: ...
    @property
    def trim_controls(self) -> dict[str, float]: ...
    def range_reference_m(self, t_s: float) -> Optional[float]: ...

def simulate(
    scenario: Optional[str] = None,
    *,
    log_path: Optional[_Path] = None,
    airframe: Optional[_Path] = None,
    mission: Optional[Any] = None,
    gains: Optional[Mapping[str, Union[float, str]]] = None,
    estimator: Optional[Mapping[str, Union[float, bool]]] = None,
    duration_s: Optional[float] = None,
    airspeed_mps: Optional[float] = None,
    bank_deg: Optional[float] = None,
    pitch_deg: Optional[float] = None,
    pilot: Optional[str] = None,
    climb_m: Optional[float] = None,
    heading_deg: Optional[float] = None,
    wind_ned_mps: Optional[Sequence[float]] = None,
    turbulence_w20_mps: Optional[float] = None,
    seed: Optional[int] = None,
    rotational_gusts: Optional[bool] = None,
    physics_rate_hz: Optional[int] = None,
    control_rate_hz: Optional[int] = None,
    integrator: Optional[str] = None,
    sensors: Optional[bool] = None,
    sensor_model: Optional[str] = None,
    barometer: Optional[bool] = None,
) -> _Arrays: ...
def replay(
    log_path: _Path,
    airspeed_mps: float = 7.0,
    roll_gains: Optional[tuple[float, float]] = None,
    pitch_gains: Optional[tuple[float, float]] = None,
    airframe: Optional[_Path] = None,
    gains: Optional[Mapping[str, Union[float, str]]] = None,
    estimator: Optional[Mapping[str, Union[float, bool]]] = None,
) -> _Arrays: ...
def scenarios() -> list[dict[str, Any]]: ...
def _monte_carlo_range(
    scenario: str,
    is_toml: bool,
    specs: Sequence[str],
    seed: int,
    start: int,
    stop: int,
    workers: Optional[int] = None,
    progress: Optional[Callable[[int], Any]] = None,
    airframe: Optional[_Path] = None,
) -> _Arrays: ...
def _fly_params(scenario: str, is_toml: bool, params: Mapping[str, Any], airframe: Optional[_Path] = None) -> _Arrays: ...

# braver.control's core (wrapped in braver/control.py).
def tf_margins(num: _Coeffs, den: _Coeffs) -> dict[str, Any]: ...
def tf_bode(num: _Coeffs, den: _Coeffs, omega_radps: npt.ArrayLike) -> _Arrays: ...
def tf_step(num: _Coeffs, den: _Coeffs, t_final_s: _Num, n: int) -> _Arrays: ...
def tf_impulse(num: _Coeffs, den: _Coeffs, t_final_s: _Num, n: int) -> _Arrays: ...
def tf_step_info(num: _Coeffs, den: _Coeffs, t_final_s: _Num, n: int) -> dict[str, Any]: ...
def tf_discretize(
    num: _Coeffs, den: _Coeffs, rate_hz: float, method: str = "tustin", prewarp_radps: Optional[float] = None
) -> dict[str, Any]: ...
def sosfilt(
    sos: npt.ArrayLike, x: npt.ArrayLike, min: float = ..., max: float = ..., anti_windup: bool = True
) -> npt.NDArray[np.float64]: ...
def butter_lowpass(order: int, cutoff_hz: float, rate_hz: float) -> npt.NDArray[np.float64]: ...
def range_compensator() -> tuple[list[float], list[float]]: ...
def range_loop(mass_kg: float) -> tuple[list[float], list[float]]: ...
def range_discrete_margins(
    mass_kg: _Num, rate_hz: _Num, method: str = "tustin", delay_samples: Optional[int] = None
) -> dict[str, Any]: ...

class RangeController:
    def __init__(self, rate_hz: float, thrust_max_n: float, method: str = "tustin", anti_windup: bool = True) -> None: ...
    def step(self, range_ref_m: float, range_m: float) -> float: ...
    def bumpless_start(self, thrust_n: float) -> None: ...
    def reset(self) -> None: ...
    @property
    def saturated(self) -> bool: ...

# braver.io's core (wrapped in braver/io.py).
def io_parse(data: bytes, protocol: str, chunk: Optional[int] = None, accel_scale_mg: Optional[float] = None) -> Any: ...
def io_encode_ubx(message: Mapping[str, Any]) -> bytes: ...
def io_encode_nmea(message: Mapping[str, Any]) -> bytes: ...
def io_encode_chr6dm(message: Mapping[str, Any]) -> bytes: ...
def io_ubx_startup_config(meas_rate_ms: int, has_pvt: bool = True) -> bytes: ...
def io_chr6dm_startup_commands(mask: int, rate_hz: _Num) -> bytes: ...
def io_write_log(
    path: _Path,
    records: list[Any],
    chunk_interval_ms: int = 500,
    chunk_max_messages: int = 0,
    compress: bool = True,
) -> dict[str, Any]: ...
def io_read_log(path: _Path, max_messages: Optional[int] = None) -> dict[str, Any]: ...
def io_iter_log(path: _Path) -> LogMessages: ...

class LogMessages:
    def __iter__(self) -> LogMessages: ...
    def __next__(self) -> dict[str, Any]: ...
    @property
    def complete(self) -> bool: ...
    @property
    def stopped_by(self) -> Optional[str]: ...
    @property
    def messages(self) -> int: ...
def io_ms4525_decode(
    data: bytes, p_min_psi: Optional[float] = None, p_max_psi: Optional[float] = None, type_b: bool = False
) -> dict[str, Any]: ...
def io_true_airspeed_mps(dp_pa: _Num, p_static_pa: _Num, temp_k: _Num) -> float: ...
def flight_options() -> list[dict[str, Any]]: ...
def scenario(name: str) -> dict[str, Any]: ...
