"""escooter_rs: vertical ride dynamics of electric kick scooters, with a Rust core.

>>> import escooter_rs as es
>>> run = es.simulate(es.preset("cano2024"), es.obstacle("A"), speed_kmh=19, duration_s=1.0)
>>> float(abs(run["deck_az"]).max()) > 1.0
True

The package's floor plan (docs/architecture.md): :mod:`.model`, :mod:`.simulate` and
:mod:`.iso2631` (weighting and comfort) at the top; :mod:`.road` (one module per road
kind), :mod:`.recording` (users' recordings), :mod:`.sweep` (Monte Carlo, spectral path,
design sweeps), :mod:`.diagnosis` (mismatch diagnosis), :mod:`.studies` (the papers'
reproduction and the main job) and :mod:`.cli` (the ``escooter`` command line).
"""

from __future__ import annotations

from . import (
    _core,
    sensitivity,  # the subpackage; its entry points are sensitivity_analysis and optimise_design
)
from .diagnosis import diagnose
from .errors import EscooterError, IntegrationError, ParameterError, RecordingFormatError
from .iso2631 import (
    TABLE3_FACTORS,
    WEIGHTINGS,
    ComfortMeter,
    ComfortResult,
    WeightingFilter,
    combined_value,
    comfort,
    comfort_classes,
    comfort_colour,
    frequency_weighted,
    health_zone,
    health_zone_bounds,
    weighting_magnitude,
    weighting_sos,
)
from .model import (
    PRESETS,
    BiodynamicRider,
    HandArm,
    HandlebarFlex,
    ModelInfo,
    Point,
    RiderPitch,
    RigidPart,
    ScooterModel,
    Tire,
    Wheel,
    apparent_mass,
    biodynamic_rider,
    preset,
    rigid_rider,
)
from .recording import Recording, read_recording
from .road import (
    ISO8608_CLASSES,
    Iso8608Road,
    Obstacle,
    Profile,
    Road,
    bench_wheel_load_n,
    classify,
    envelope,
    envelope_footprint,
    measured_envelope,
    obstacle,
    parse_road,
    read_profile_csv,
    run_grids,
    sample_road,
    welch_psd,
)
from .sensitivity import optimise_design, sensitivity_analysis
from .simulation import SENSOR_CHANNELS, SimulationResult, WheelHolding, simulate
from .sweep import (
    Design,
    Factor,
    MonteCarloResult,
    SweepResult,
    design_from_toml,
    design_sweep,
    monte_carlo,
    spectral_a_w,
    table8_design,
)

__version__: str = _core.__version__

__all__ = [
    "__version__",
    # errors
    "EscooterError",
    "IntegrationError",
    "ParameterError",
    "RecordingFormatError",
    # model
    "PRESETS",
    "BiodynamicRider",
    "HandArm",
    "HandlebarFlex",
    "ModelInfo",
    "Point",
    "RiderPitch",
    "RigidPart",
    "ScooterModel",
    "Tire",
    "Wheel",
    "apparent_mass",
    "biodynamic_rider",
    "preset",
    "rigid_rider",
    # roads
    "ISO8608_CLASSES",
    "Iso8608Road",
    "Obstacle",
    "Profile",
    "Road",
    "bench_wheel_load_n",
    "classify",
    "envelope",
    "envelope_footprint",
    "measured_envelope",
    "obstacle",
    "parse_road",
    "read_profile_csv",
    "run_grids",
    "sample_road",
    "welch_psd",
    # one run
    "SENSOR_CHANNELS",
    "SimulationResult",
    "WheelHolding",
    "simulate",
    # comfort (ISO 2631-1)
    "TABLE3_FACTORS",
    "WEIGHTINGS",
    "ComfortMeter",
    "ComfortResult",
    "WeightingFilter",
    "combined_value",
    "comfort",
    "comfort_classes",
    "comfort_colour",
    "frequency_weighted",
    "health_zone",
    "health_zone_bounds",
    "weighting_magnitude",
    "weighting_sos",
    # recordings
    "Recording",
    "read_recording",
    # many runs
    "MonteCarloResult",
    "monte_carlo",
    "spectral_a_w",
    "Design",
    "Factor",
    "SweepResult",
    "design_from_toml",
    "design_sweep",
    "table8_design",
    # sensitivity and optimisation
    "sensitivity",
    "sensitivity_analysis",
    "optimise_design",
    # diagnosis
    "diagnose",
]
