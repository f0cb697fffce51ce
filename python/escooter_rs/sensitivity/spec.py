"""A sensitivity or optimisation study as plain data, from Python or a TOML spec.

:class:`Study` says how one design point is evaluated (base model, road, speeds and their time
shares, method, realisations, outputs) and over which :class:`~.space.ParameterSpace`;
:func:`study_from_dict` / :func:`study_from_toml` read a spec (see ``examples/*sensitivity*.toml``
and ``examples/*optimise*.toml``). Every error names the TOML key path (``parameters.frame_mass_kg.low``,
``study.method``, ``constraints[1].max``) before any work starts.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from .. import _validate as check
from .._text import load_toml
from ..errors import ParameterError
from ..model import ScooterModel, preset
from ..road.iso8608 import Iso8608Road
from ..sweep.design import MODEL_KEYS, base_model, seed001_road
from ..sweep.engine import METHODS
from .outputs import SPECTRAL_FIGURES, WEIGHTED, Output, function_output, parse_output
from .space import Parameter, ParameterSpace

__all__ = [
    "Study",
    "SobolSettings",
    "MorrisSettings",
    "study_from_dict",
    "study_from_toml",
    "load_spec",
    "EVALUATORS",
    "flatten_keys",
]

#: ``model``: the scooter model (the default); ``ishigami``: the test function with known indices;
#: ``eq13``: seed 001's fitted eq. 13 of the frame's mass geometry (:mod:`.functions`) — both run
#: through the same code path as the model.
EVALUATORS = ("model", "ishigami", "eq13")


def sobol_base_sample(name: str, n: Any) -> int:
    """``n`` checked as a Sobol' base sample (an integer >= 2 and a power of 2), the error naming ``name``."""
    n = check.integer(name, n, minimum=2)
    if n & (n - 1):
        raise ParameterError(
            f"invalid parameter `{name}` = {n}: the Sobol' base sample must be a power of 2, e.g. "
            f"{1 << (n.bit_length() - 1)} or {1 << n.bit_length()} (Sobol' sequences lose their balance otherwise)",
            name,
            str(n),
            "a power of 2",
        )
    return n


@dataclass(frozen=True)
class SobolSettings:
    """Saltelli sampling (SALib ``sample.sobol``) and SALib's Sobol estimators.

    ``n_base`` = N, a power of 2: N (d + 2) evaluations (N (2d + 2) with ``second_order``).
    ``bootstrap``: SALib's resamples of the design rows (the sampling CI); ``mc_bootstrap``:
    resamples of the realisations (the Monte-Carlo CI, method ``mc`` only)."""

    n_base: int = 512
    second_order: bool = False
    seed: int = 1
    bootstrap: int = 200
    mc_bootstrap: int = 100

    def check(self, where: str = "sobol") -> None:
        sobol_base_sample(f"{where}.n_base", self.n_base)
        check.integer(f"{where}.seed", self.seed, minimum=0, maximum=2**32 - 1)
        check.integer(f"{where}.bootstrap", self.bootstrap, minimum=10)
        check.integer(f"{where}.mc_bootstrap", self.mc_bootstrap, minimum=10)


@dataclass(frozen=True)
class MorrisSettings:
    """Morris screening (SALib ``sample.morris`` / ``analyze.morris``): ``trajectories`` × (d + 1) evaluations."""

    trajectories: int = 20
    levels: int = 4
    seed: int = 1
    bootstrap: int = 200
    mc_bootstrap: int = 100

    def check(self, where: str = "morris") -> None:
        check.integer(f"{where}.trajectories", self.trajectories, minimum=2)
        lv = check.integer(f"{where}.levels", self.levels, minimum=2)
        if lv % 2:
            raise ParameterError(
                f"invalid parameter `{where}.levels` = {lv}: must be even (Morris' step Δ = p / (2 (p − 1)))",
                f"{where}.levels",
                str(lv),
                "an even integer >= 2",
            )
        check.integer(f"{where}.seed", self.seed, minimum=0, maximum=2**32 - 1)
        check.integer(f"{where}.bootstrap", self.bootstrap, minimum=10)
        check.integer(f"{where}.mc_bootstrap", self.mc_bootstrap, minimum=10)


@dataclass(frozen=True)
class Study:
    """How a design point is evaluated, and over which parameters.

    ``method``: ``spectral`` (the exact expectation of a linear model, refused for a non-linear
    one), ``linearised`` (the expectation of the model linearised about equilibrium, with each
    wheel's Gaussian lift-off probability reported) or ``mc`` (``n_realisations`` road realisations
    of the model itself, the same at every point: common random numbers).
    ``speed_weights``: time shares of the speeds (normalised to sum 1); with them every output is
    also given for the ride over that distribution (:mod:`.outputs`).
    """

    space: ParameterSpace
    outputs: tuple[Output, ...] = (Output("deck_az", "a_w_ms2"),)
    base: ScooterModel = field(default_factory=lambda: preset("cano2024"))
    road: Iso8608Road = field(default_factory=seed001_road)
    speeds_kmh: tuple[float, ...] = (10.0, 15.0, 20.0, 25.0)
    speed_weights: tuple[float, ...] | None = None
    method: str = "linearised"
    n_realisations: int = 16
    seed: int = 1
    realisation_offset: int = 0
    length_m: float = 300.0
    dt_s: float = 1e-3
    weighting: str = "Wk"
    settle_s: float = 0.0
    batch_points: int = 256
    evaluator: str = "model"

    def validate(self) -> None:
        """Everything checkable without running: ParameterError naming the spec key."""
        check.one_of("study.evaluator", self.evaluator, EVALUATORS)
        self.space.check(self.base, model=self.evaluator != "ishigami")
        self._check_outputs()
        if self.evaluator == "ishigami":
            return
        speeds = check.speeds_kmh("study.speeds_kmh", self.speeds_kmh)
        if len(set(speeds)) != len(speeds):
            raise ParameterError(
                f"a speed is given twice: {list(speeds)}", "study.speeds_kmh", repr(list(speeds)), "distinct speeds"
            )
        if self.speed_weights is not None:
            self._check_speed_weights(len(speeds))
        if self.evaluator == "eq13":
            self._check_eq13_parameters()
            return
        self._check_method()
        self._check_runs(speeds)

    def _check_outputs(self) -> None:
        """At least one output, none given twice."""
        if not self.outputs:
            raise ParameterError(
                'no outputs: give e.g. outputs = ["deck_az.a_w_ms2"] in [study]',
                "study.outputs",
                "[]",
                "one or more outputs",
            )
        names = [o.name for o in self.outputs]
        if len(set(names)) != len(names):
            raise ParameterError(f"an output is given twice: {names}", "study.outputs", repr(names), "distinct outputs")

    def _check_speed_weights(self, n_speeds: int) -> None:
        """One time share >= 0 per speed, with a positive sum."""
        weights = self.speed_weights or ()
        if len(weights) != n_speeds:
            raise ParameterError(
                f"{len(weights)} speed_weights for {n_speeds} speeds",
                "study.speed_weights",
                repr(list(weights)),
                f"{n_speeds} time shares",
            )
        for w in weights:
            check.non_negative("study.speed_weights", w)
        if not sum(weights) > 0:
            raise ParameterError(
                "speed_weights are all zero",
                "study.speed_weights",
                repr(list(weights)),
                "time shares >= 0 with a positive sum",
            )

    def _check_eq13_parameters(self) -> None:
        """Eq. 13's parameters only: it is a function of the frame's mass geometry."""
        from .functions import EQ13_PARAMETERS

        bad = [n for n in self.space.names if n not in EQ13_PARAMETERS]
        if bad:
            raise ParameterError(
                f"eq. 13 is a function of the frame's mass geometry only: {bad} are not its variables",
                "parameters",
                repr(bad),
                ", ".join(EQ13_PARAMETERS),
            )

    def _check_method(self) -> None:
        """The method and the outputs it can give."""
        check.one_of("study.method", self.method, METHODS)
        if self.method in ("spectral", "linearised"):
            for o in self.outputs:
                if o.figure not in SPECTRAL_FIGURES:
                    raise ParameterError(
                        f"output {o.name!r} needs the time history: method {self.method!r} gives only "
                        f"{', '.join(SPECTRAL_FIGURES)} (use method 'mc')",
                        "study.outputs",
                        repr(o.name),
                        f"figures {', '.join(SPECTRAL_FIGURES)} with method {self.method!r}",
                    )

    def _check_runs(self, speeds: Sequence[float]) -> None:
        """The run settings of the model evaluator: realisations, seed, batches, length, step, road."""
        check.integer("study.n_realisations", self.n_realisations, minimum=2 if self.method == "mc" else 1)
        check.integer("study.seed", self.seed, minimum=0, maximum=2**63 - 1)
        check.integer("study.realisation_offset", self.realisation_offset, minimum=0)
        check.integer("study.batch_points", self.batch_points, minimum=1)
        check.positive("study.length_m", self.length_m)
        check.positive("study.dt_s", self.dt_s)
        check.non_negative("study.settle_s", self.settle_s)
        self.road.spec()
        for v in speeds:
            steps = round(self.length_m / check.kmh_to_mps(v) / self.dt_s)
            if not 1 <= steps <= 1e9:
                raise ParameterError(
                    f"invalid parameter `study.dt_s` = {self.dt_s}: {steps} steps at {v:g} km/h (1 to 1e9 allowed)",
                    "study.dt_s",
                    repr(self.dt_s),
                    "1 to 1e9 steps per run",
                )
            if not self.settle_s < self.length_m / check.kmh_to_mps(v):
                raise ParameterError(
                    f"invalid parameter `study.settle_s` = {self.settle_s}: longer than a run at {v:g} km/h",
                    "study.settle_s",
                    repr(self.settle_s),
                    "shorter than every run",
                )

    @property
    def weights(self) -> tuple[float, ...] | None:
        """The time shares normalised to sum 1 (None without a distribution)."""
        if self.speed_weights is None:
            return None
        total = float(sum(self.speed_weights))
        return tuple(float(w) / total for w in self.speed_weights)

    @property
    def labels(self) -> tuple[str, ...]:
        """The conditions every output is given for: each speed (``"25"``), then ``"weighted"``."""
        if self.evaluator == "ishigami":
            return ("all",)
        out = tuple(f"{v:g}" for v in self.speeds_kmh)
        return out + ((WEIGHTED,) if self.speed_weights is not None else ())

    @property
    def is_expectation(self) -> bool:
        return self.evaluator != "model" or self.method != "mc"

    def to_dict(self) -> dict[str, Any]:
        return {
            "parameters": self.space.to_dict(),
            "outputs": [o.name for o in self.outputs],
            "base": self.base.to_dict(),
            "road": dataclasses.asdict(self.road),
            "speeds_kmh": [float(v) for v in self.speeds_kmh],
            "speed_weights": None if self.speed_weights is None else [float(w) for w in self.speed_weights],
            "method": self.method,
            "n_realisations": int(self.n_realisations),
            "seed": int(self.seed),
            "realisation_offset": int(self.realisation_offset),
            "length_m": float(self.length_m),
            "dt_s": float(self.dt_s),
            "weighting": self.weighting,
            "settle_s": float(self.settle_s),
            "batch_points": int(self.batch_points),
            "evaluator": self.evaluator,
        }

    def fingerprint(self) -> str:
        return hashlib.sha256(json.dumps(self.to_dict(), sort_keys=True).encode()).hexdigest()


_STUDY_KEYS = {f.name for f in dataclasses.fields(Study)} - {"space", "outputs", "base", "road"} | {"outputs"}
#: Sections a spec may have: the study's, the analyses' and the optimisation's (read by :mod:`.problem`).
SECTIONS = (
    "study",
    "road",
    "parameters",
    "sobol",
    "morris",
    "objective",
    "constraints",
    "pareto",
    "optimiser",
    "reevaluate",
)


def flatten_keys(d: Mapping[str, Any], is_leaf: Any, prefix: str = "") -> dict[str, Any]:
    """TOML's dotted keys (``tire_front.k_n_per_m = [...]``) arrive nested: flatten them to key paths."""
    out: dict[str, Any] = {}
    for k, v in d.items():
        name = f"{prefix}{k}"
        if isinstance(v, Mapping) and not is_leaf(v):
            out.update(flatten_keys(v, is_leaf, name + "."))
        else:
            out[name] = v
    return out


def _is_parameter_leaf(v: Mapping[str, Any]) -> bool:
    # A table naming any of a range's keys is one parameter's range (checked whole by Parameter.from_spec).
    return bool(set(v) & {"low", "high", "levels", "reference", "percent"})


def settings_from_table(cls: Any, section: Any, where: str) -> Any:
    """A settings dataclass ``cls`` from the spec's table [``where``], its keys and values checked (None: no table)."""
    if section is None:
        return None
    if not isinstance(section, Mapping):
        raise ParameterError(f"[{where}] must be a table", where, repr(section), "a table")
    known = {f.name for f in dataclasses.fields(cls)}
    bad = sorted(set(section) - known)
    if bad:
        raise ParameterError(
            f"unknown key(s) {bad} in [{where}] (known: {', '.join(sorted(known))})",
            f"{where}.{bad[0]}",
            repr(bad),
            ", ".join(sorted(known)),
        )
    s = cls(**dict(section))
    s.check(where)
    return s


def study_from_dict(spec: Mapping[str, Any], *, base_dir: str | Path | None = None) -> tuple[Study, dict[str, Any]]:
    """The :class:`Study` a parsed spec describes, and the spec's other sections (sobol, morris,
    objective, constraints, pareto, optimiser, reevaluate) with [sobol]/[morris] already checked
    as :class:`SobolSettings` / :class:`MorrisSettings`."""
    unknown = sorted(set(spec) - set(SECTIONS))
    if unknown:
        raise ParameterError(
            f"unknown section(s) {unknown} in the spec (known: {', '.join(SECTIONS)})",
            unknown[0],
            repr(unknown),
            " | ".join(SECTIONS),
        )
    study = dict(spec.get("study", {}))
    choice = {k: study.pop(k) for k in MODEL_KEYS if k in study}
    bad = sorted(set(study) - _STUDY_KEYS)
    if bad:
        known = ", ".join((*MODEL_KEYS, *sorted(_STUDY_KEYS)))
        raise ParameterError(
            f"unknown key(s) {bad} in [study]: `study.{bad[0]}` (known: {known})", f"study.{bad[0]}", repr(bad), known
        )
    evaluator = study.get("evaluator", "model")
    outputs = study.pop("outputs", ["deck_az.a_w_ms2"])
    if isinstance(outputs, str) or not isinstance(outputs, Sequence):
        raise ParameterError(
            '`study.outputs` must be a list of outputs such as ["deck_az.a_w_ms2"]',
            "study.outputs",
            repr(outputs),
            "a list",
        )
    if evaluator == "model":
        parsed = tuple(parse_output(o, f"study.outputs[{i}]") for i, o in enumerate(outputs))
    else:
        # A test function has one output, named after it.
        parsed = (function_output(str(evaluator)),)
    for k in ("speeds_kmh", "speed_weights"):
        if k in study:
            if isinstance(study[k], str) or not isinstance(study[k], Sequence):
                raise ParameterError(
                    f"`study.{k}` must be a list of numbers", f"study.{k}", repr(study[k]), "a list of numbers"
                )
            study[k] = tuple(study[k])
    road_spec = dict(spec.get("road", {}))
    road_fields = {f.name for f in dataclasses.fields(Iso8608Road)}
    bad = sorted(set(road_spec) - road_fields)
    if bad:
        raise ParameterError(
            f"unknown key(s) {bad} in [road]: `road.{bad[0]}` (known: {', '.join(sorted(road_fields))})",
            f"road.{bad[0]}",
            repr(bad),
            ", ".join(sorted(road_fields)),
        )
    if road_spec and "road_class" not in road_spec and ("phi0_m3" in road_spec or "gd_n0_m3" in road_spec):
        road_spec["road_class"] = None
    road = seed001_road(**road_spec) if road_spec else seed001_road()
    base = base_model(choice, base_dir) if evaluator != "ishigami" else preset("cano2024")
    params_spec = spec.get("parameters", {})
    if not isinstance(params_spec, Mapping):
        raise ParameterError("[parameters] must be a table of name = range", "parameters", repr(params_spec), "a table")
    params = tuple(Parameter.from_spec(n, v) for n, v in flatten_keys(params_spec, _is_parameter_leaf).items())
    s = Study(space=ParameterSpace(params), outputs=parsed, base=base, road=road, **study)
    s.validate()
    rest: dict[str, Any] = {k: spec[k] for k in SECTIONS if k in spec and k not in ("study", "road", "parameters")}
    rest["sobol"] = settings_from_table(SobolSettings, spec.get("sobol"), "sobol")
    rest["morris"] = settings_from_table(MorrisSettings, spec.get("morris"), "morris")
    return s, rest


def load_spec(path: str | Path) -> dict[str, Any]:
    """A TOML spec as plain data; errors name the file (and the line of a syntax error)."""
    p = Path(path)
    if not p.exists():
        raise ParameterError(f"spec file {str(p)!r} not found", "spec", str(p), "an existing TOML file")
    spec = load_toml(p, "study spec")
    if not spec:
        raise ParameterError(f"spec file {str(p)!r} is empty", "spec", str(p), "a study spec")
    return spec


def study_from_toml(path: str | Path) -> tuple[Study, dict[str, Any]]:
    """Read a TOML study spec (:func:`study_from_dict`)."""
    p = Path(path)
    return study_from_dict(load_spec(p), base_dir=p.parent)
