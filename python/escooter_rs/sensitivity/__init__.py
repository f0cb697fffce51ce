"""Which design parameters matter, and the best design: global sensitivity and constrained optimisation.

:mod:`.space` (parameters and ranges), :mod:`.outputs` (figures, speed distributions),
:mod:`.spec` (the study as plain data, TOML specs), :mod:`.evaluate` (evaluators: the model and
the known-answer test functions of :mod:`.functions`, locally or on Dask), :mod:`.sobol` and
:mod:`.morris` (SALib's samplers and estimators), :mod:`.mcerror` (bootstrap over realisations),
:mod:`.problem` and :mod:`.optimise` (scipy's differential evolution, Pareto front, re-evaluation),
:mod:`.report` (tables, JSON, plots). docs/sensitivity.md has the equations and the study of
seed 001's reference scooter.

>>> import escooter_rs as es
>>> from escooter_rs.sensitivity import Parameter, ParameterSpace, Study
>>> study = Study(ParameterSpace((Parameter("frame_mass_kg", 3.5, 14.0),)), speeds_kmh=(25.0,), method="linearised")
>>> r = es.sensitivity_analysis(study, settings=es.sensitivity_settings("sobol", n_base=64))   # doctest: +SKIP
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

from ..errors import ParameterError
from .evaluate import Evaluation, FunctionEvaluator, ModelEvaluator, PointFailure, evaluate_points, make_evaluator
from .functions import ishigami, ishigami_indices
from .morris import MorrisResult, morris_screening
from .optimise import OptimiseResult, optimise, pareto_mask
from .outputs import Output, parse_output
from .problem import Problem, problem_from_dict
from .sobol import SobolResult, sobol_indices
from .space import Parameter, ParameterSpace
from .spec import MorrisSettings, SobolSettings, Study, study_from_dict, study_from_toml

__all__ = [
    "sensitivity_analysis",
    "optimise_design",
    "sensitivity_settings",
    "Study",
    "Parameter",
    "ParameterSpace",
    "Output",
    "parse_output",
    "SobolSettings",
    "MorrisSettings",
    "SobolResult",
    "MorrisResult",
    "OptimiseResult",
    "Problem",
    "sobol_indices",
    "morris_screening",
    "optimise",
    "pareto_mask",
    "ModelEvaluator",
    "FunctionEvaluator",
    "Evaluation",
    "PointFailure",
    "evaluate_points",
    "make_evaluator",
    "ishigami",
    "ishigami_indices",
    "study_from_dict",
    "study_from_toml",
    "problem_from_dict",
]

ANALYSES = ("sobol", "morris")


def _check_analysis(analysis: str) -> None:
    """Refuse an ``analysis`` that is not one of :data:`ANALYSES`."""
    if analysis not in ANALYSES:
        raise ParameterError(
            f"invalid parameter `analysis` = {analysis!r}: must be one of {', '.join(ANALYSES)}",
            "analysis",
            repr(analysis),
            " | ".join(ANALYSES),
        )


def sensitivity_settings(analysis: str = "sobol", **settings: Any) -> SobolSettings | MorrisSettings:
    """Settings of an analysis: ``sensitivity_settings("sobol", n_base=1024)``."""
    _check_analysis(analysis)
    s = SobolSettings(**settings) if analysis == "sobol" else MorrisSettings(**settings)
    s.check(analysis)
    return s


def _study(spec: Study | str | Path | Mapping[str, Any]) -> tuple[Study, dict[str, Any]]:
    if isinstance(spec, Study):
        spec.validate()
        return spec, {}
    if isinstance(spec, (str, Path)):
        return study_from_toml(spec)
    if isinstance(spec, Mapping):
        return study_from_dict(spec)
    raise ParameterError(
        f"invalid parameter `spec`: {type(spec).__name__} (give a Study, a TOML spec path or a parsed spec)",
        "spec",
        type(spec).__name__,
        "Study | path | dict",
    )


def _client(client: Any, scheduler: str | None, timeout_s: float) -> tuple[Any, bool]:
    if client is not None and scheduler is not None:
        raise ParameterError(
            "give `client` or `scheduler`, not both", "scheduler", repr(scheduler), "one of client | scheduler"
        )
    if scheduler is None:
        return client, False
    from ..sweep.dask import connect

    return connect(scheduler, timeout_s=timeout_s), True


def sensitivity_analysis(
    spec: Study | str | Path | Mapping[str, Any],
    *,
    analysis: str | None = None,
    settings: SobolSettings | MorrisSettings | None = None,
    client: Any = None,
    scheduler: str | None = None,
    connect_timeout_s: float = 5.0,
    n_threads: int | None = None,
    progress: Callable[[int, int], None] | None = None,
) -> SobolResult | MorrisResult:
    """Global sensitivity of a study's outputs to its parameters.

    Parameters
    ----------
    spec : Study, path of a TOML spec, or a parsed spec
        What is evaluated (model, road, speeds and their time shares, method, outputs) and over
        which parameter ranges (``examples/seed001_sensitivity.toml``).
    analysis : {"sobol", "morris"}, optional
        Sobol' first-order and total indices, or Morris screening. Default: the spec's section
        ([sobol] or [morris]), else the type of ``settings``, else Sobol'.
    settings : SobolSettings or MorrisSettings, optional
        Sample size, seeds, bootstraps (default: the spec's section, else the defaults).
    client, scheduler : dask.distributed.Client or "tcp://HOST:PORT", optional
        Evaluate the sample's batches on a Dask cluster (same results).
    n_threads : int, optional
        Threads of the Monte-Carlo engine per batch (default all cores).
    progress : callable, optional
        ``f(points_done, points_total)`` after each batch.
    """
    study, rest = _study(spec)
    if analysis is None:
        if settings is not None:
            analysis = "morris" if isinstance(settings, MorrisSettings) else "sobol"
        else:
            analysis = "morris" if rest.get("morris") is not None and rest.get("sobol") is None else "sobol"
    _check_analysis(analysis)
    if settings is None:
        settings = rest.get(analysis) or (SobolSettings() if analysis == "sobol" else MorrisSettings())
    expected = SobolSettings if analysis == "sobol" else MorrisSettings
    if not isinstance(settings, expected):
        raise ParameterError(
            f"invalid parameter `settings`: {type(settings).__name__} for analysis {analysis!r}",
            "settings",
            type(settings).__name__,
            expected.__name__,
        )
    evaluator = make_evaluator(study)
    c, own = _client(client, scheduler, connect_timeout_s)
    try:
        kwargs = {"batch_points": study.batch_points, "client": c, "n_threads": n_threads, "progress": progress}
        if analysis == "sobol":
            return sobol_indices(evaluator, study.space, settings, **kwargs)  # type: ignore[arg-type]
        return morris_screening(evaluator, study.space, settings, **kwargs)  # type: ignore[arg-type]
    finally:
        if own:
            c.close()


def optimise_design(
    spec: str | Path | Mapping[str, Any],
    *,
    client: Any = None,
    scheduler: str | None = None,
    connect_timeout_s: float = 5.0,
    n_threads: int | None = None,
    progress: Callable[[str], None] | None = None,
) -> OptimiseResult:
    """Minimise a spec's [objective] under its [[constraints]] (and its [pareto] front), then
    re-evaluate the optimum against the reference design by Monte Carlo with common random numbers."""
    if isinstance(spec, (str, Path)):
        study, rest = study_from_toml(spec)
    elif isinstance(spec, Mapping):
        study, rest = study_from_dict(spec)
    else:
        raise ParameterError(
            f"invalid parameter `spec`: {type(spec).__name__} (give a TOML spec path or a parsed spec)",
            "spec",
            type(spec).__name__,
            "path | dict",
        )
    problem = problem_from_dict(rest, study)
    c, own = _client(client, scheduler, connect_timeout_s)
    try:
        return optimise(study, problem, client=c, n_threads=n_threads, progress=progress)
    finally:
        if own:
            c.close()
