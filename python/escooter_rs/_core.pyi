# Hand-written stubs of the compiled module escooter_rs._core.
from typing import Any, final

import numpy as np
import numpy.typing as npt

__version__: str
build_profile: str
SENSOR_CHANNELS: list[str]
#: The figure table: one dict per Monte-Carlo figure (name, unit, source, over_speeds, spectral).
FIGURES: list[dict[str, Any]]
COMFORT_FIGURES: list[str]
HOLDING_FIGURES: list[str]
WHEELS: list[str]
WEIGHTINGS: list[str]
PRESET_NAMES: list[str]

def preset_json(
    name: str,
    *,
    contact: str = "unilateral",
    rider_mass_kg: float | None = None,
    pressure_bar: float | None = None,
    rider: str | None = None,
) -> str: ...
def model_info(model_json: str) -> dict[str, Any]: ...
def simulate(
    model_json: str,
    road_json: str,
    profile_x_m: npt.NDArray[np.float64] | None,
    profile_h_m: npt.NDArray[np.float64] | None,
    *,
    dt_s: float,
    duration_s: float,
    speed_mps: float,
    front_start_x_m: float = 0.0,
    output_every: int = 1,
    record_states: bool = False,
    initial_displacement: list[float] | None = None,
    initial_velocity: list[float] | None = None,
    acquisition_rate_hz: float | None = None,
    acquisition_start_step: int = 0,
    speed_profile_t_s: npt.NDArray[np.float64] | None = None,
    speed_profile_mps: npt.NDArray[np.float64] | None = None,
    envelope_json: str | None = None,
) -> dict[str, Any]: ...
def acquire_batch(
    models_json: list[str],
    roads: list[tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]],
    jobs: list[tuple[int, int, float, float, float, float, int, int]],
    *,
    n_threads: int | None = None,
    allow_linear_path: bool = True,
    sensors: list[tuple[float, float] | None] | None = None,
) -> dict[str, Any]: ...
def frequency_response(
    model_json: str, speed_mps: float, frequency_hz: npt.NDArray[np.float64]
) -> dict[str, tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]]: ...
def apparent_mass(rider_json: str, frequency_hz: npt.NDArray[np.float64]) -> dict[str, npt.NDArray[np.float64]]: ...

# --- road (ISO 8608, enveloping) ---
_F64 = npt.NDArray[np.float64]

def iso8608_class_gd_n0(road_class: str, class_value: str = "mean") -> float: ...
def iso8608_phi0_from_gd_n0(gd_n0_m3: float, waviness: float) -> float: ...
def iso8608_gd_n0_from_phi0(phi0_m3: float, waviness: float) -> float: ...
def iso8608_classify_gd_n0(gd_n0_m3: float) -> str: ...
def iso8608_lines(spec_json: str) -> tuple[_F64, _F64]: ...
def iso8608_phases(spec_json: str, seed: int, realisation: int) -> _F64: ...
def iso8608_sample(
    spec_json: str,
    seed: int,
    realisations: list[int],
    *,
    start_x_m: float,
    dx_m: float,
    count: int,
    method: str = "fast",
    n_threads: int | None = None,
) -> tuple[_F64, _F64]: ...
def iso8608_eval(spec_json: str, seed: int, realisation: int, x_m: _F64) -> tuple[_F64, _F64]: ...
def road_height_slope(
    road_json: str, profile_x_m: _F64 | None, profile_h_m: _F64 | None, x_m: _F64
) -> tuple[_F64, _F64]: ...
def bench_wheel_load_n(deck_load_kg: float) -> float: ...
def envelope_footprint(
    *, radius_m: float, load_n: float, pressure_bar: float | None = None, law_json: str | None = None
) -> tuple[float, float]: ...
def envelope(
    road_json: str,
    profile_x_m: _F64 | None,
    profile_h_m: _F64 | None,
    x_m: _F64,
    *,
    radius_m: float,
    load_n: float,
    pressure_bar: float | None = None,
    law_json: str | None = None,
    tread_step_m: float | None = None,
) -> _F64: ...
def envelope_road(
    model_json: str,
    road_json: str,
    profile_x_m: _F64 | None,
    profile_h_m: _F64 | None,
    *,
    x_lo_m: float,
    x_hi_m: float,
    envelope_json: str = "{}",
) -> dict[str, Any]: ...
def measured_envelope(points_x_m: _F64, points_rise_m: _F64, x_m: _F64) -> _F64: ...

# --- comfort (ISO 2631-1) ---
def weighting_magnitude(f_hz: npt.NDArray[np.float64], weighting: str) -> npt.NDArray[np.float64]: ...
def weighting_sos(weighting: str, fs_hz: float) -> tuple[npt.NDArray[np.float64], str, float, float]: ...
def frequency_weighted(a: npt.NDArray[np.float64], fs_hz: float, weighting: str) -> npt.NDArray[np.float64]: ...
def comfort_figures(
    a: npt.NDArray[np.float64], fs_hz: float, weighting: str, *, integration_time_s: float = 1.0
) -> dict[str, Any]: ...
def comfort_trace(
    a: npt.NDArray[np.float64], fs_hz: float, weighting: str, *, integration_time_s: float = 1.0
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]: ...
def comfort_classes(a_w_ms2: float) -> list[str]: ...
def comfort_colour(a_w_ms2: float) -> str: ...
def health_zone(a_w_ms2: float, exposure_s: float) -> str: ...
def health_zone_bounds(exposure_s: float) -> tuple[float, float]: ...
def combined_value(a_w_ms2: list[float], k: list[float]) -> float: ...
@final
class ComfortMeter:
    def __new__(cls, weighting: str, fs_hz: float, *, integration_time_s: float = 1.0) -> ComfortMeter: ...
    def push(self, chunk: npt.NDArray[np.float64]) -> None: ...
    def figures(self) -> dict[str, Any]: ...

@final
class WeightingFilter:
    def __new__(cls, weighting: str, fs_hz: float) -> WeightingFilter: ...
    def process(self, chunk: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]: ...
    def reset(self) -> None: ...

# --- sweeps (Monte Carlo) ---
def monte_carlo(
    models_json: list[str],
    road_json: str,
    *,
    seed: int,
    speeds_mps: list[float],
    n_realisations: int,
    length_m: float,
    dt_s: float,
    weighting: str = "Wk",
    channels: list[str] | None = None,
    integration_time_s: float = 1.0,
    n_threads: int | None = None,
    chunk: int = 64,
    allow_linear_path: bool = True,
    progress: Any = None,
    realisation_offset: int = 0,
    settle_s: float = 0.0,
    road_holding: bool = True,
    envelope_json: str | None = None,
    envelopes_json: list[str | None] | None = None,
) -> dict[str, Any]: ...
