"""Studies over many runs: Monte Carlo over random roads, the spectral path, design sweeps.

:mod:`.monte_carlo` runs realisations in the core; :mod:`.spectral` the linearised
expectation; :mod:`.design` describes full-factorial designs (plain data); :mod:`.run`
runs them, persisted by :mod:`.persist` and optionally on Dask (:mod:`.dask`);
:mod:`.regression` fits response surfaces; :mod:`.stats` summarises.
"""

from __future__ import annotations

from .design import (
    Design,
    Factor,
    design_from_dict,
    design_from_toml,
    frame_driver_geometry,
    seed001_road,
    table8_design,
)
from .engine import monte_carlo
from .result import COMFORT_FIGURES, HOLDING_FIGURES, MonteCarloResult
from .run import SweepResult, design_sweep, run_batch
from .spectral import spectral_a_w
from .stats import summarise

__all__ = [
    "monte_carlo",
    "MonteCarloResult",
    "COMFORT_FIGURES",
    "HOLDING_FIGURES",
    "spectral_a_w",
    "summarise",
    "Design",
    "Factor",
    "design_from_dict",
    "design_from_toml",
    "frame_driver_geometry",
    "seed001_road",
    "table8_design",
    "design_sweep",
    "run_batch",
    "SweepResult",
]
