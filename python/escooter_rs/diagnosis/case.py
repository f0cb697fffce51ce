"""Read and validate a case folder (FORMAT.md, schema ``escooter-case/1``).

Every error is a :class:`RecordingFormatError` naming the file and the field
(JSON key or CSV column and row), so an engineer can fix the file directly.
"""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .._text import load_json, read_text
from .._validate import kmh_to_mps
from ..errors import RecordingFormatError
from ..model import ScooterModel
from ..road import Profile, read_profile_csv
from ..simulation import SENSOR_CHANNELS

SCHEMA = "escooter-case/1"


#: ISO 8608 class letters a run on a road that was not measured may name.
ISO8608_CLASSES = "ABCDEFGH"


@dataclass(frozen=True)
class RoadStatistics:
    """What is roughly known about a road nobody measured (FORMAT.md, "Runs on a road that was not measured")."""

    iso8608_class: str
    waviness: float
    band_cycle_per_m: tuple[float, float]


@dataclass(frozen=True)
class Run:
    """One run: recorded channels (only those present), its road and the nominal time base.

    A run on a measured road has ``road`` and ``front_wheel_start_x_m``; a run on a road nobody
    measured has neither and carries ``road_statistics`` instead (``measured`` tells which).
    """

    id: str
    data_path: Path
    road: Profile | None
    speed_kmh: float
    sample_rate_hz: float
    front_wheel_start_x_m: float | None
    channels: dict[str, np.ndarray]
    road_description: str = ""
    road_statistics: RoadStatistics | None = None

    @property
    def measured(self) -> bool:
        """True when the run's road profile is known (a road file under the track)."""
        return self.road is not None

    @property
    def n_samples(self) -> int:
        return len(next(iter(self.channels.values())))

    @property
    def t_s(self) -> np.ndarray:
        return np.arange(self.n_samples) / self.sample_rate_hz


@dataclass(frozen=True)
class Case:
    name: str
    path: Path
    baseline: dict[str, Any]
    model: ScooterModel
    runs: list[Run]
    warnings: list[str] = field(default_factory=list)

    @property
    def channels(self) -> list[str]:
        """Channels present in at least one run, in FORMAT order."""
        return [c for c in SENSOR_CHANNELS if any(c in r.channels for r in self.runs)]


def _err(file: Path, msg: str, column: str | None = None, row: int | None = None) -> RecordingFormatError:
    return RecordingFormatError(f"{file}: {msg}", file=str(file), column=column, row=row)


def _number(file: Path, d: dict[str, Any], key: str, where: str, *, positive: bool = False) -> float:
    if key not in d:
        raise _err(file, f"missing field `{where}{key}`", column=f"{where}{key}")
    v = d[key]
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) or (positive and v <= 0):
        raise _err(
            file,
            f"field `{where}{key}` = {v!r} must be a finite number{' > 0' if positive else ''}",
            column=f"{where}{key}",
        )
    return float(v)


def _check_baseline(file: Path, b: Any) -> None:
    if not isinstance(b, dict):
        raise _err(file, "missing or invalid field `baseline` (an object)", column="baseline")
    kind = b.get("rider_model", "rigid")
    if kind not in ("rigid", "biodynamic"):
        raise _err(
            file,
            f"field `baseline.rider_model` = {kind!r} must be 'rigid' or 'biodynamic'",
            column="baseline.rider_model",
        )
    rider_keys = (
        ("mass_kg", "cog_z_m", "iyy_cog_kgm2")
        if kind == "rigid"
        else ("m_a_kg", "m_b_kg", "k_a_n_per_m", "k_b_n_per_m", "c_a_ns_per_m", "c_b_ns_per_m")
    )
    need = {
        "frame": ("mass_kg", "cog_x_m", "cog_z_m", "iyy_cog_kgm2"),
        "front_wheel": ("x_m", "z_m", "mass_kg"),
        "rear_wheel": ("x_m", "z_m", "mass_kg"),
        "tire_front": ("k_n_per_m", "c_ns_per_m"),
        "tire_rear": ("k_n_per_m", "c_ns_per_m"),
        "rider": rider_keys,
    }
    for block, keys in need.items():
        sub = b.get(block)
        if not isinstance(sub, dict):
            raise _err(file, f"missing field `baseline.{block}` (an object)", column=f"baseline.{block}")
        for k in keys:
            _number(file, sub, k, f"baseline.{block}.")
    for t in ("tire_front", "tire_rear"):
        law = b[t].get("law", "linear")
        if law != "linear":
            raise _err(
                file,
                f"field `baseline.{t}.law` = {law!r}: the baseline tyre law must be 'linear'",
                column=f"baseline.{t}.law",
            )
        contact = b[t].get("contact", "bilateral")
        if contact not in ("bilateral", "unilateral"):
            raise _err(
                file,
                f"field `baseline.{t}.contact` = {contact!r} must be 'bilateral' or 'unilateral'",
                column=f"baseline.{t}.contact",
            )


def _road_statistics(file: Path, rm: dict[str, Any], where: str) -> RoadStatistics:
    """Validate a run's ``road_statistics`` block (class letter, waviness, spatial band)."""
    st = rm.get("road_statistics")
    key = f"{where}road_statistics"
    if not isinstance(st, dict):
        raise _err(
            file,
            f"field `{where}road` is absent, so `{key}` must be an object {{iso8608_class, waviness, "
            f"band_cycle_per_m}} (a run needs a road file or the statistics of a road nobody measured)",
            column=key,
        )
    cls = st.get("iso8608_class")
    if not isinstance(cls, str) or len(cls) != 1 or cls.upper() not in ISO8608_CLASSES:
        raise _err(
            file,
            f"field `{key}.iso8608_class` = {cls!r} must be one ISO 8608 class letter A-H",
            column=f"{key}.iso8608_class",
        )
    w = _number(file, st, "waviness", f"{key}.", positive=True)
    band = st.get("band_cycle_per_m")
    ok = (
        isinstance(band, list)
        and len(band) == 2
        and all(not isinstance(b, bool) and isinstance(b, (int, float)) and math.isfinite(b) for b in band)
    )
    if not ok or not 0 < band[0] < band[1]:
        raise _err(
            file,
            f"field `{key}.band_cycle_per_m` = {band!r} must be two numbers 0 < low < high (cycles per metre)",
            column=f"{key}.band_cycle_per_m",
        )
    return RoadStatistics(cls.upper(), w, (float(band[0]), float(band[1])))


def read_recording(path: Path, sample_rate_hz: float) -> tuple[dict[str, np.ndarray], list[str]]:
    """Channels of a run CSV. Absent channels are allowed (partial case); unknown or NaN cells are errors."""
    text = read_text(path, "recording")
    rows = list(csv.reader(text.splitlines()))
    if not rows:
        raise _err(path, "empty file (expected header t_s,front_hub_az,rear_hub_az,deck_az,handlebar_az)", row=1)
    header = [c.strip() for c in rows[0]]
    if not header or header[0] != "t_s":
        raise _err(
            path,
            f"first column must be `t_s` (got {header[0] if header else 'nothing'!r})",
            column=header[0] if header else None,
            row=1,
        )
    for c in header[1:]:
        if c not in SENSOR_CHANNELS:
            raise _err(path, f"unknown column `{c}` (channels: {', '.join(SENSOR_CHANNELS)})", column=c, row=1)
    if len(set(header)) != len(header):
        raise _err(path, "duplicate column in header", row=1)
    warnings = [
        f"{path.name}: channel `{c}` absent; diagnosed with the others" for c in SENSOR_CHANNELS if c not in header
    ]
    if len(header) < 2:
        raise _err(path, "no sensor channel in the header", row=1)
    data = []
    for i, r in enumerate(rows[1:], start=2):
        if not r or all(not c.strip() for c in r):
            continue
        if len(r) != len(header):
            raise _err(path, f"row {i}: {len(r)} values, the header has {len(header)} columns", row=i)
        vals = []
        for col, cell in zip(header, r):
            try:
                v = float(cell)
            except ValueError:
                raise _err(path, f"row {i}, column {col}: {cell!r} is not a number", column=col, row=i) from None
            if not math.isfinite(v):
                raise _err(
                    path,
                    f"row {i}, column {col}: sample {cell!r} is not finite (NaN/inf samples are not allowed)",
                    column=col,
                    row=i,
                )
            vals.append(v)
        data.append(vals)
    if len(data) < 20:
        raise _err(path, f"only {len(data)} samples (need at least 20)")
    a = np.array(data)
    k = np.arange(len(a))
    bad = np.flatnonzero(np.abs(a[:, 0] - k / sample_rate_hz) > 0.25 / sample_rate_hz)
    if bad.size:
        i = int(bad[0])
        raise _err(
            path,
            f"row {i + 2}, column t_s: {a[i, 0]} is not k / sample_rate_hz = {k[i] / sample_rate_hz}",
            column="t_s",
            row=i + 2,
        )
    return {c: a[:, j + 1].copy() for j, c in enumerate(header[1:])}, warnings


def load_case(case_dir: str | Path) -> Case:
    """Read ``case_dir/case.json`` and every run's recording and road; validate everything FORMAT.md fixes.

    A run without a ``road`` field is a run on a road nobody measured and must carry ``road_statistics``.
    """
    root = Path(case_dir)
    cj = root / "case.json"
    if not root.is_dir():
        raise RecordingFormatError(f"{root}: case folder not found", file=str(root))
    meta = load_json(cj, "case file")
    if not isinstance(meta, dict):
        raise _err(cj, "top level must be an object")
    if meta.get("schema") != SCHEMA:
        raise _err(
            cj,
            f"field `schema` = {meta.get('schema')!r}: unknown schema version (this reader knows {SCHEMA!r})",
            column="schema",
        )
    _check_baseline(cj, meta.get("baseline"))
    model = ScooterModel.from_case_baseline(meta["baseline"])
    runs_meta = meta.get("runs")
    if not isinstance(runs_meta, list) or not runs_meta:
        raise _err(cj, "field `runs` must be a non-empty list", column="runs")
    runs, warnings = [], []
    wb = model.wheelbase_m
    for i, rm in enumerate(runs_meta):
        where = f"runs[{i}]."
        if not isinstance(rm, dict):
            raise _err(cj, f"field `runs[{i}]` must be an object", column=f"runs[{i}]")
        measured = "road" in rm
        for key in ("id", "data") + (("road",) if measured else ()):
            if not isinstance(rm.get(key), str) or not rm[key]:
                raise _err(cj, f"missing field `{where}{key}` (a string)", column=f"{where}{key}")
        speed = _number(cj, rm, "speed_kmh", where, positive=True)
        fs = _number(cj, rm, "sample_rate_hz", where, positive=True)
        if not measured:
            # A road nobody measured (FORMAT.md): no road file, no start position, its statistics instead.
            stats = _road_statistics(cj, rm, where)
            channels, w = read_recording(root / rm["data"], fs)
            warnings += w
            runs.append(
                Run(
                    rm["id"],
                    root / rm["data"],
                    None,
                    speed,
                    fs,
                    None,
                    channels,
                    str(rm.get("road_description", "")),
                    stats,
                )
            )
            continue
        x0 = _number(cj, rm, "front_wheel_start_x_m", where)
        channels, w = read_recording(root / rm["data"], fs)
        warnings += w
        road = read_profile_csv(root / rm["road"])
        # The road must cover the rear contact at the start and the front contact at the end,
        # with margin for the unknown speed (+-5 %) and offset (+-0.2 s).
        n = len(next(iter(channels.values())))
        v = kmh_to_mps(speed)
        x_end = x0 + 1.05 * v * (n / fs + 0.2)
        x_start = x0 - wb - 0.2 * v
        rp = root / rm["road"]
        if road.x_m[0] > x_start:
            raise _err(
                rp,
                f"column x_m: the road starts at {road.x_m[0]:.3f} m, after the rear contact's start ({x_start:.3f} m "
                "= front_wheel_start_x_m − wheelbase − margin)",
                column="x_m",
                row=2,
            )
        if road.x_m[-1] < x_end:
            raise _err(
                rp,
                f"column x_m: the road ends at {road.x_m[-1]:.3f} m, before the front contact's end ({x_end:.3f} m at "
                "the run's duration + margin)",
                column="x_m",
                row=len(road.x_m) + 1,
            )
        runs.append(
            Run(rm["id"], root / rm["data"], road, speed, fs, x0, channels, str(rm.get("road_description", "")))
        )
    ids = [r.id for r in runs]
    if len(set(ids)) != len(ids):
        raise _err(cj, "run ids must be unique", column="runs[].id")
    return Case(str(meta.get("name", root.name)), root, meta["baseline"], model, runs, warnings)
