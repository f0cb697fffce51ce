"""ISO 8608 random roads as a sum of sines.

The heavy work is in Rust: realisations (many at once, in parallel) and the
exact fast evaluation on a grid. This module holds the dataclass, the run
grids the fast path tabulates, and the ``iso8608:...`` road syntax.

>>> import escooter_rs as es
>>> road = es.Iso8608Road("B")
>>> x_m, h_m = road.sample(length_m=100.0, dx_m=0.05, seed=1)
>>> x_m.shape == h_m.shape == (2001,)
True
"""

from __future__ import annotations

import json
import math
from collections.abc import Sequence
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from .. import _core
from .. import _validate as check
from ..errors import ParameterError
from .composite import Road

__all__ = ["Iso8608Road", "ISO8608_CLASSES", "N_SINES", "run_grids", "iso8608_from_spec"]

ISO8608_CLASSES = ("A", "B", "C", "D", "E", "F", "G", "H")
#: Seed 001 defaults, rad/m.
OMEGA_MIN_RAD_PER_M = 0.02 * math.pi
OMEGA_MAX_RAD_PER_M = 6.0 * math.pi
#: Default number of sines (repeat length 2π/ΔΩ = 1369 m over the default range; see docs/roads.md).
N_SINES = 4096
_CONVENTIONS = ("iso", "paper")


def _check_index(name: str, value: Any) -> int:
    return check.integer(name, value, minimum=0, maximum=2**64 - 1)


@dataclass(frozen=True)
class Iso8608Road:
    """An ISO 8608 random road: h(s) = Σ A_i sin(Ω_i s − φ_i), phases uniform in [0, 2π).

    Parameters
    ----------
    road_class : str or None
        ISO 8608 class A–H; its Gd(n0) is the geometric mean (``class_value="mean"``,
        e.g. B = 64e-6 m³), or ``"lower"`` / ``"upper"``. Ignored if ``phi0_m3`` or ``gd_n0_m3`` is given.
    phi0_m3 : float, optional
        Φ(Ω0) at Ω0 = 1 rad/m, m³ (m² per rad/m); seed 001 uses 2e-6.
    gd_n0_m3 : float, optional
        Gd(n0) at n0 = 0.1 cycle/m, m³ (m² per cycle/m).
    waviness : float
        Exponent w of Φ ∝ Ω^−w (default 2).
    omega_min_rad_per_m, omega_max_rad_per_m : float
        Ω1 and ΩN, rad/m (default 0.02π and 6π, seed 001; ΩN up to 400π).
    n_sines : int
        N (default 4096).
    convention : {"iso", "paper"}
        Amplitudes sqrt(2 Φ ΔΩ) (default; reproduces the PSD) or sqrt(Φ ΔΩ / π) (seed 001 eq. 8, variance 2π lower).
    seed, realisation : int
        Default seed and realisation index (each realisation is a pure function of both).
    """

    road_class: str | None = "B"
    phi0_m3: float | None = None
    gd_n0_m3: float | None = None
    waviness: float = 2.0
    class_value: str = "mean"
    omega_min_rad_per_m: float = OMEGA_MIN_RAD_PER_M
    omega_max_rad_per_m: float = OMEGA_MAX_RAD_PER_M
    n_sines: int = N_SINES
    convention: str = "iso"
    seed: int = 0
    realisation: int = 0

    def __post_init__(self) -> None:
        # Refused at construction, not at first use: a road that cannot be realised is never made.
        if self.road_class is not None and self.phi0_m3 is None and self.gd_n0_m3 is None:
            if not isinstance(self.road_class, str) or self.road_class.upper() not in ISO8608_CLASSES:
                raise ParameterError(
                    f"invalid parameter `road_class` = {check.show(self.road_class)}: must be one of "
                    f"{', '.join(ISO8608_CLASSES)}",
                    "road_class",
                    check.show(self.road_class),
                    " | ".join(ISO8608_CLASSES),
                )
        self.spec()
        _check_index("seed", self.seed)
        _check_index("realisation", self.realisation)

    # --- specification -------------------------------------------------
    @property
    def phi0(self) -> float:
        """Φ(Ω0 = 1 rad/m), m³, resolved from the class, Gd(n0) or Φ(Ω0)."""
        if not (isinstance(self.waviness, (int, float)) and math.isfinite(self.waviness)):
            raise ParameterError(
                f"invalid parameter `waviness` = {self.waviness!r}: must be finite",
                "waviness",
                repr(self.waviness),
                "finite",
            )
        if self.phi0_m3 is not None:
            return check.positive("phi0_m3", self.phi0_m3)
        if self.gd_n0_m3 is not None:
            return float(_core.iso8608_phi0_from_gd_n0(check.positive("gd_n0_m3", self.gd_n0_m3), float(self.waviness)))
        if not isinstance(self.road_class, str):
            raise ParameterError(
                "an Iso8608Road needs road_class, phi0_m3 or gd_n0_m3", "road_class", repr(self.road_class), "A–H"
            )
        return float(
            _core.iso8608_phi0_from_gd_n0(
                _core.iso8608_class_gd_n0(self.road_class, self.class_value), float(self.waviness)
            )
        )

    @property
    def gd_n0(self) -> float:
        """Gd(n0 = 0.1 cycle/m), m³."""
        return float(_core.iso8608_gd_n0_from_phi0(self.phi0, float(self.waviness)))

    def spec(self) -> dict[str, Any]:
        """The core's JSON spec (without seed)."""
        if self.convention not in _CONVENTIONS:
            raise ParameterError(
                f"invalid parameter `convention` = {self.convention!r}: must be iso or paper",
                "convention",
                repr(self.convention),
                "iso | paper",
            )
        if isinstance(self.n_sines, bool) or not isinstance(self.n_sines, (int, np.integer)) or self.n_sines < 1:
            raise ParameterError(
                f"invalid parameter `n_sines` = {self.n_sines!r}: must be an integer >= 1",
                "n_sines",
                repr(self.n_sines),
                "integer >= 1",
            )
        w1 = check.positive("omega_min_rad_per_m", self.omega_min_rad_per_m)
        wn = float(self.omega_max_rad_per_m)
        if not (math.isfinite(wn) and wn > w1):
            raise ParameterError(
                f"invalid parameter `omega_max_rad_per_m` = {wn!r}: must be > omega_min_rad_per_m = {w1}",
                "omega_max_rad_per_m",
                repr(wn),
                f"> {w1}",
            )
        return {
            "phi0_m3": self.phi0,
            "waviness": float(self.waviness),
            "omega_min_rad_per_m": w1,
            "omega_max_rad_per_m": wn,
            "n_sines": int(self.n_sines),
            "convention": self.convention,
        }

    def spec_json(self) -> str:
        return json.dumps(self.spec())

    @property
    def delta_omega_rad_per_m(self) -> float:
        """Line spacing ΔΩ, rad/m."""
        span = float(self.omega_max_rad_per_m) - float(self.omega_min_rad_per_m)
        return span / (self.n_sines - 1) if self.n_sines > 1 else span

    @property
    def repeat_length_m(self) -> float:
        """2π/ΔΩ, m: the profile (or its envelope) repeats over this length; keep it above the run length."""
        return 2 * math.pi / self.delta_omega_rad_per_m

    def psd(self, omega_rad_per_m: Any = None, *, n_cycle_per_m: Any = None) -> np.ndarray:
        """Target one-sided PSD: Φ(Ω) in m²/(rad/m), or Gd(n) in m²/(cycle/m) if ``n_cycle_per_m`` is given."""
        phi0, w = self.phi0, float(self.waviness)
        if n_cycle_per_m is not None:
            n = np.asarray(n_cycle_per_m, dtype=float)
            return 2 * np.pi * phi0 * (2 * np.pi * n) ** (-w)
        om = np.asarray(omega_rad_per_m, dtype=float)
        return phi0 * om ** (-w)

    def lines(self) -> tuple[np.ndarray, np.ndarray]:
        """(Ω_i in rad/m, A_i in m)."""
        return _core.iso8608_lines(self.spec_json())

    def variance_m2(self) -> float:
        """Variance of every realisation over a repeat length, Σ A_i²/2, m²."""
        _, a = self.lines()
        return float(0.5 * np.sum(a * a))

    def target_variance_m2(self) -> float:
        """∫ Φ dΩ over the band each line represents, [Ω1 − ΔΩ/2, ΩN + ΔΩ/2], m² (analytic)."""
        d = self.delta_omega_rad_per_m
        lo = max(float(self.omega_min_rad_per_m) - d / 2, 1e-12)
        hi = float(self.omega_max_rad_per_m) + d / 2
        w, phi0 = float(self.waviness), self.phi0
        if abs(w - 1) < 1e-12:
            return phi0 * math.log(hi / lo)
        return phi0 * (hi ** (1 - w) - lo ** (1 - w)) / (1 - w)

    # --- realisations --------------------------------------------------
    def sample(
        self,
        length_m: float,
        dx_m: float,
        seed: int | None = None,
        realisation: int | Sequence[int] | np.ndarray | None = None,
        *,
        start_x_m: float = 0.0,
        method: str = "fast",
        with_slope: bool = False,
        n_threads: int | None = None,
    ) -> Any:
        """Sample on ``x = start_x_m + k dx_m`` for ``0 <= k dx_m <= length_m``.

        Returns ``(x_m, h_m)`` (``h_m`` 2-D, one row per realisation, if ``realisation`` is a
        sequence), plus ``slope`` if ``with_slope``. ``method="fast"`` (chirp-z, exact) or
        ``"direct"`` (Σ of sines, reference). Realisations are generated in parallel in Rust.
        """
        length_m = check.positive("length_m", length_m)
        dx_m = check.positive("dx_m", dx_m)
        if not (isinstance(start_x_m, (int, float)) and math.isfinite(start_x_m)):
            raise ParameterError(
                f"invalid parameter `start_x_m` = {start_x_m!r}: must be finite", "start_x_m", repr(start_x_m), "finite"
            )
        count = int(math.floor(length_m / dx_m * (1 + 1e-12))) + 1
        seed_ = _check_index("seed", self.seed if seed is None else seed)
        single = realisation is None or np.isscalar(realisation)
        reals = (
            [self.realisation if realisation is None else realisation]
            if single
            else list(np.asarray(realisation).ravel())
        )
        reals = [_check_index("realisation", r) for r in reals]
        h, s = _core.iso8608_sample(
            self.spec_json(),
            seed_,
            reals,
            start_x_m=float(start_x_m),
            dx_m=dx_m,
            count=count,
            method=method,
            n_threads=n_threads,
        )
        x = float(start_x_m) + dx_m * np.arange(count)
        if single:
            h, s = h[0], s[0]
        return (x, h, s) if with_slope else (x, h)

    def evaluate(
        self, x_m: Any, seed: int | None = None, realisation: int | None = None
    ) -> tuple[np.ndarray, np.ndarray]:
        """(h_m, dh/dx) at arbitrary positions by direct summation."""
        x = np.ascontiguousarray(x_m, dtype=float).ravel()
        seed_ = _check_index("seed", self.seed if seed is None else seed)
        real = _check_index("realisation", self.realisation if realisation is None else realisation)
        return _core.iso8608_eval(self.spec_json(), seed_, real, x)

    def to_item(
        self, seed: int | None = None, realisation: int | None = None, grids: Sequence[dict[str, float]] = ()
    ) -> dict[str, Any]:
        """The core's composite-road item ``{"kind": "iso8608", ...}``."""
        item: dict[str, Any] = {"kind": "iso8608", **self.spec()}
        item["seed"] = _check_index("seed", self.seed if seed is None else seed)
        item["realisation"] = _check_index("realisation", self.realisation if realisation is None else realisation)
        if grids:
            item["grids"] = [dict(g) for g in grids]
        return item

    def to_road(
        self, seed: int | None = None, realisation: int | None = None, *, run_grids: Sequence[dict[str, float]] = ()
    ) -> Road:
        """As a :class:`Road` (add obstacles with ``+``); usable in :func:`escooter_rs.simulate`.

        ``run_grids`` (see :func:`run_grids`) tabulates the road by the fast path at the
        positions a run queries; without them the core sums the N sines at every query.
        """
        return Road(extra_items=(self.to_item(seed, realisation, run_grids),))

    def __add__(self, other: Any) -> Road:
        return self.to_road() + other

    def with_(self, **changes: Any) -> Iso8608Road:
        """A copy with fields changed."""
        return replace(self, **changes)


def run_grids(
    *, speed_kmh: float, dt_s: float, duration_s: float, wheelbase_m: float, front_start_x_m: float = 0.0
) -> list[dict[str, float]]:
    """The two grids (front, rear) of spacing v·dt/2 a constant-speed RK4 run queries."""
    v = check.kmh_to_mps(check.positive("speed_kmh", speed_kmh))
    dt = check.positive("dt_s", dt_s)
    n_steps = max(1, math.ceil(check.positive("duration_s", duration_s) / dt - 1e-9))
    count = 2 * n_steps + 2
    return [
        {"start_x_m": float(front_start_x_m), "dx_m": v * dt / 2, "count": count},
        {"start_x_m": float(front_start_x_m) - float(wheelbase_m), "dx_m": v * dt / 2, "count": count},
    ]


# --- the ``--road iso8608:...`` syntax --------------------------------------
_KEYS = {
    "phi0": "phi0_m3",
    "gd": "gd_n0_m3",
    "w": "waviness",
    "n": "n_sines",
    "omega_min": "omega_min_rad_per_m",
    "omega_max": "omega_max_rad_per_m",
    "seed": "seed",
    "realisation": "realisation",
    "convention": "convention",
    "value": "class_value",
}


def iso8608_from_spec(rest: str, spec: str) -> Iso8608Road:
    """The :class:`Iso8608Road` an ``iso8608:...`` road string describes.

    ``rest`` is what follows ``iso8608:``: a class letter (``B``) and/or ``key=value`` options,
    comma-separated; keys: phi0, gd, w, n, omega_min, omega_max, seed, realisation,
    convention (iso|paper), value (lower|mean|upper). ``spec`` is the whole string, for messages.
    """
    fields: dict[str, Any] = {}
    for part in [p.strip() for p in rest.split(",") if p.strip()]:
        if "=" not in part:
            if part.upper() not in ISO8608_CLASSES:
                raise ParameterError(
                    f"invalid road {spec!r}: unknown ISO 8608 class {part!r} (A–H)",
                    "road_class",
                    repr(part),
                    "A | B | C | D | E | F | G | H",
                )
            fields["road_class"] = part.upper()
            continue
        k, v = (t.strip() for t in part.split("=", 1))
        if k not in _KEYS:
            raise ParameterError(
                f"invalid road {spec!r}: unknown option {k!r} (allowed: {', '.join(_KEYS)})",
                "road",
                spec,
                ", ".join(_KEYS),
            )
        name = _KEYS[k]
        if name in ("convention", "class_value"):
            fields[name] = v
            continue
        try:
            num = float(v)
        except ValueError:
            raise ParameterError(
                f"invalid road {spec!r}: {k}={v!r} is not a number", name, repr(v), "a number"
            ) from None
        if name in ("n_sines", "seed", "realisation"):
            if not num.is_integer():
                raise ParameterError(
                    f"invalid road {spec!r}: {k}={v!r} must be an integer", name, repr(v), "an integer"
                )
            fields[name] = int(num)
        else:
            fields[name] = num
    if "road_class" not in fields and "phi0_m3" not in fields and "gd_n0_m3" not in fields:
        raise ParameterError(
            f"invalid road {spec!r}: give a class (iso8608:B) or phi0=/gd=",
            "road",
            spec,
            "iso8608:CLASS | iso8608:phi0=... | iso8608:gd=...",
        )
    road = Iso8608Road(**fields)
    road.spec()  # validate now, naming the parameter
    return road
