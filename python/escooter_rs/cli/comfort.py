"""``escooter comfort``: ISO 2631-1 figures of recorded channels (phone apps, loggers, case runs).

What the reader assumed (separator, decimal mark, preamble, time unit, units, gravity
removed, resampling) is printed with the figures; see docs/recordings.md. A file with x, y
and z acceleration columns and neither --column nor --axes is read as three axes: the
vertical is found from gravity (the tilt is printed), Wk on it, Wd on the two horizontals,
and their vector sum.
"""

from __future__ import annotations

import argparse
import logging
import sys
from typing import Any

import numpy as np

from .._validate import kmh_to_mps
from ..errors import ParameterError
from ..iso2631 import K_FACTORS, WEIGHTINGS, combined_value, comfort, comfort_classes, comfort_colour
from ..recording import Recording, read_recordings
from ..recording.figures import is_full_band, weighted_signal
from ..recording.gravity import gravity_align
from ..recording.lowrate import band_limited_comfort, full_band_rate_hz
from ..recording.read import _read_bytes
from ..recording.triaxial import DEFAULT_MAX_JITTER_FRAC, NoAxesError, read_triaxial
from ..sweep.result import COMFORT_FIGURES
from .options import add_command, check_json_target, emit_json, json_to_stdout, say

log = logging.getLogger(__name__)

#: The keys of ``--json`` for one channel with its full ISO 2631-1 value, in order: the core's
#: comfort figures, then the classification and the record's settings.
JSON_KEYS = (*COMFORT_FIGURES, "comfort_classes", "colour", "weighting", "fs_hz")
#: Weightings for which ISO 2631-1 Annex C's comfort reactions (and seed 001's colours) hold.
#: Wf is the motion-sickness weighting (its dose, MSDV, has no comfort scale).
COMFORT_SCALE_WEIGHTINGS = ("Wk", "Wd", "Wc", "We", "Wj", "Wb")
#: Weighting per axis for a standing or seated person's feet/seat (ISO 2631-1 Table 1).
AXIS_WEIGHTING = {"x": "Wd", "y": "Wd", "z": "Wk"}


def add_parser(sub: Any) -> None:
    """Register ``comfort``."""
    p = add_command(
        sub,
        "comfort",
        help="ISO 2631-1 comfort figures of recordings (CSV from phones, loggers, cases)",
        description=__doc__,
        examples=[
            "escooter comfort recording.csv --column deck_az --json",
            "escooter comfort phone.csv --column az --units g --resample-hz 200",
            "escooter comfort phone_Acc.csv                # three axes: the vertical from gravity",
            "escooter comfort ride.csv --axes x=ax,y=ay,z=az --k-factors health",
            "escooter comfort a.csv b.csv - < c.csv",
            "escooter comfort ride.csv --window-m 20 --speed-kmh 18 --ride-csv windows.csv --ride-plot ride.png",
        ],
    )
    p.add_argument(
        "recordings", nargs="+", metavar="RECORDING", help="delimited text file(s); '-' reads standard input"
    )
    g = p.add_argument_group("channels")
    g.add_argument(
        "--column",
        help=(
            "acceleration column: name, name without its unit, or 1-based index (default deck_az, or the only "
            "non-time column)"
        ),
    )
    g.add_argument(
        "--axes",
        metavar="x=COL,y=COL,z=COL",
        help="several axes: x and y weighted Wd, z Wk, combined to the vector sum a_v",
    )
    g.add_argument(
        "--k-factors",
        choices=tuple(K_FACTORS),
        default="comfort",
        help="ISO 2631-1 k factors of the vector sum: comfort (1,1,1) or health seated (1.4,1.4,1)",
    )
    g.add_argument(
        "--weighting", default="Wk", help=f"frequency weighting of --column: {', '.join(WEIGHTINGS)} (default Wk)"
    )
    g.add_argument(
        "--integration-time-s", type=float, default=1.0, help="running-RMS integration time for MTVV (default 1 s)"
    )
    t = p.add_argument_group("time base and units")
    t.add_argument("--fs-hz", type=float, help="sample rate (Hz); default: from the time column")
    t.add_argument(
        "--time-column", default="auto", help="time column (default: found by name: t_s, time, timestamp, ...)"
    )
    t.add_argument(
        "--time-unit",
        choices=("s", "ms", "us", "ns"),
        help="unit of a numeric time column (default: the header's, else from the step size)",
    )
    t.add_argument(
        "--units", choices=("m/s2", "g"), help="unit of the acceleration values (default: the header's, else m/s2)"
    )
    t.add_argument(
        "--keep-dc",
        action="store_true",
        help="keep the mean (gravity, offsets) instead of removing it before weighting",
    )
    t.add_argument(
        "--resample-hz",
        type=float,
        metavar="F",
        help="put irregular time stamps on a uniform F Hz grid (cubic spline; docs/recordings.md)",
    )
    t.add_argument("--max-gap-s", type=float, help="longest gap resampling may bridge (default 4 median steps)")
    t.add_argument(
        "--max-jitter-frac",
        type=float,
        default=DEFAULT_MAX_JITTER_FRAC,
        help=(
            "three axes: largest RMS jitter of the time steps, as a fraction of the median step, put on a uniform "
            f"grid without asking (default {DEFAULT_MAX_JITTER_FRAC:g})"
        ),
    )
    f = p.add_argument_group("file layout (detected unless given)")
    f.add_argument("--sep", help="field separator: ',', ';', tab, '|' or space")
    f.add_argument("--decimal", choices=(".", ","), help="decimal mark")
    f.add_argument("--skip-rows", type=int, help="lines before the header line")
    r = p.add_argument_group("whole ride")
    r.add_argument("--window-s", type=float, help="a_w per window of this many seconds along the recording")
    r.add_argument("--window-m", type=float, help="a_w per window of this many metres (needs --speed-kmh)")
    r.add_argument("--speed-kmh", type=float, help="constant speed for --window-m (km/h)")
    r.add_argument("--ride-csv", metavar="OUT.csv", help="write the window table")
    r.add_argument("--ride-plot", metavar="OUT.png", help="plot a_w per window, coloured by seed 001 Table 12")
    p.add_argument(
        "--json",
        nargs="?",
        const="-",
        metavar="FILE",
        help="write the figures as JSON to FILE (default: standard output)",
    )
    p.add_argument("--plot", metavar="OUT.png", help="draw raw and weighted signals and the running RMS (one channel)")
    p.set_defaults(func=run)


def _parse_axes(spec: str) -> list[tuple[str, str]]:
    out = []
    for part in [s.strip() for s in spec.split(",") if s.strip()]:
        ax, eq, col = part.partition("=")
        ax = ax.strip().lower()
        if not eq or ax not in AXIS_WEIGHTING or not col.strip():
            raise ParameterError(
                f"invalid option --axes {spec!r}: each part must be x=COLUMN, y=COLUMN or z=COLUMN",
                "--axes",
                spec,
                "x=COL,y=COL,z=COL",
            )
        out.append((ax, col.strip()))
    if len({a for a, _ in out}) != len(out):
        raise ParameterError(
            f"invalid option --axes {spec!r}: an axis is given twice", "--axes", spec, "each of x, y, z at most once"
        )
    return out


def _figures(rec: Recording, weighting: str, integration_time_s: float) -> dict[str, Any]:
    """Figures of one channel: the ISO 2631-1 value, or a band-limited one marked as such.

    The label follows the rate the channel was recorded at, not the one it was resampled to
    (:func:`~escooter_rs.recording.figures.is_full_band`)."""
    w = weighting
    scale = w in COMFORT_SCALE_WEIGHTINGS
    src = rec.source_fs_hz
    if is_full_band(rec.fs_hz, w, src):
        r = comfort(rec.a_ms2, rec.fs_hz, w, integration_time_s=integration_time_s)
        d = r.to_dict()
        out = {k: d[k] for k in JSON_KEYS}
        out["weighting"] = r.weighting
        if not scale:
            out["comfort_classes"], out["colour"] = None, None
        out["_extra"] = {
            "duration_s": float(r.duration_s),
            "mtvv_ratio": float(r.mtvv_ratio),
            "vdv_ratio": float(r.vdv_ratio),
            "additional": bool(r.additional_measures_required),
            "full": True,
        }
        return out
    b = band_limited_comfort(rec.a_ms2, rec.fs_hz, w, integration_time_s=integration_time_s, source_rate_hz=src)
    need = full_band_rate_hz(w)
    if src is not None and src < rec.fs_hz:
        why = (
            f"recorded at {src:.6g} Hz (resampled to {rec.fs_hz:g} Hz, which adds no bandwidth), below the {need:g} "
            f"Hz {w} needs"
        )
    else:
        why = f"{rec.fs_hz:.6g} Hz is below the {need:g} Hz {w} needs"
    out = {
        "a_w_band_limited_ms2": b.a_w_ms2,
        "mtvv_band_limited_ms2": b.mtvv_ms2,
        "vdv_band_limited_ms175": b.vdv_ms175,
        "crest_factor_band_limited": b.crest_factor,
        "band_hz": list(b.band_hz),
        "iso2631_value": False,
        "comfort_classes": None,
        "colour": None,
        "weighting": w,
        "fs_hz": rec.fs_hz,
        "note": (
            f"NOT the full ISO 2631-1 value: {why}; {w} applied up to {b.band_hz[1]:.1f} Hz only (a lower bound of a_w)"
        ),
        "_extra": {"duration_s": b.duration_s, "full": False, "band": b},
    }
    if src is not None:
        out["source_rate_hz"] = src
    return out


def _print_channel(args: argparse.Namespace, label: str, f: dict[str, Any]) -> None:
    ex = f["_extra"]
    if ex["full"]:
        say(args, f"{label}: {f['weighting']} at {f['fs_hz']:g} Hz, {ex['duration_s']:.3f} s")
        say(args, f"  a_w   {f['a_w_ms2']:9.4f} m/s^2")
        say(args, f"  MTVV  {f['mtvv_ms2']:9.4f} m/s^2  (ratio {ex['mtvv_ratio']:.2f}, limit 1.5)")
        say(args, f"  VDV   {f['vdv_ms175']:9.4f} m/s^1.75  (ratio {ex['vdv_ratio']:.2f}, limit 1.75)")
        say(
            args,
            f"  crest {f['crest_factor']:9.2f}" + ("  > 9: report MTVV/VDV with a_w" if f["crest_factor"] > 9 else ""),
        )
        if f["comfort_classes"] is None:
            say(
                args,
                f"  comfort: none ({f['weighting']} has no comfort scale in ISO 2631-1: Wf is for motion sickness)",
            )
        else:
            say(args, f"  comfort: {' / '.join(f['comfort_classes'])}  colour: {f['colour']}")
        if ex["additional"]:
            say(args, "  note: the basic method may underestimate here (ISO 2631-1 6.3.3): quote MTVV and VDV as well")
    else:
        lo, hi = f["band_hz"]
        say(
            args,
            f"{label}: {f['weighting']} at {f['fs_hz']:g} Hz, {ex['duration_s']:.3f} s -- BAND-LIMITED "
            f"{lo:g}-{hi:.1f} Hz",
        )
        say(args, f"  a_w (band-limited, NOT ISO 2631-1)  {f['a_w_band_limited_ms2']:9.4f} m/s^2   (a lower bound)")
        say(args, f"  MTVV (band-limited)                 {f['mtvv_band_limited_ms2']:9.4f} m/s^2")
        say(args, f"  VDV (band-limited)                  {f['vdv_band_limited_ms175']:9.4f} m/s^1.75")
        say(args, f"  {f['note']}; no comfort class or colour is given for it")


def _public(f: dict[str, Any]) -> dict[str, Any]:
    return {k: v for k, v in f.items() if not k.startswith("_")}


def _three_axes(path: str, data: bytes, args: argparse.Namespace) -> dict[str, Any] | None:
    """Figures of a file read as three axes with the vertical from gravity; ``None`` if it has no x, y, z columns."""
    tc = args.time_column
    if tc in ("none", "") and args.fs_hz is None:
        raise ParameterError(
            "--time-column none needs --fs-hz F (the sample rate)", "--fs-hz", "None", "a sample rate in Hz"
        )
    try:
        tri = read_triaxial(
            path,
            data=data,
            time_column=None if tc in ("auto", "none", "") else tc,
            fs_hz=args.fs_hz,
            time_unit=args.time_unit,
            units=args.units,
            resample_hz=args.resample_hz,
            max_jitter_frac=args.max_jitter_frac,
            max_gap_s=args.max_gap_s,
            sep=args.sep,
            decimal=args.decimal,
            skip_rows=args.skip_rows,
        )
    except NoAxesError:
        return None
    g = gravity_align(tri.acc_ms2, fs_hz=tri.rate_hz)
    notes = list(tri.notes)
    notes.append(
        f"vertical: the mean acceleration vector ({g.gravity_ms2:.4g} m/s^2, gravity) is up; it is the sensor's "
        f"{g.up_axis} axis tilted by {g.tilt_deg:.1f} deg; gravity removed; horizontals in the plane normal to it, "
        f"turned from the sensor's {g.horizontal_axes[0]} and {g.horizontal_axes[1]} axes (docs/recordings.md)"
    )
    if g.orientation_spread_deg is not None:
        notes.append(
            f"orientation assumed fixed: the mean up of 10 s blocks is within {g.orientation_spread_deg:.1f} deg of "
            "the whole record's (braking and accelerating tilt it too)"
        )
    src = tri.source_rate_hz

    def rec(a: np.ndarray, name: str) -> Recording:
        return Recording(
            a_ms2=np.ascontiguousarray(a), fs_hz=tri.rate_hz, file=tri.file, column=name, t_s=tri.t_s, source_fs_hz=src
        )

    h_names = tuple(f"horizontal ({ax})" for ax in g.horizontal_axes)
    recs = [
        rec(g.vertical_ms2, "vertical"),
        rec(g.horizontal_ms2[:, 0], h_names[0]),
        rec(g.horizontal_ms2[:, 1], h_names[1]),
    ]
    chans = {
        "vertical": _figures(recs[0], "Wk", args.integration_time_s) | {"column": "vertical"},
        h_names[0]: _figures(recs[1], "Wd", args.integration_time_s) | {"column": h_names[0]},
        h_names[1]: _figures(recs[2], "Wd", args.integration_time_s) | {"column": h_names[1]},
    }
    kx, ky, kz = K_FACTORS[args.k_factors]
    full = all(c["_extra"]["full"] for c in chans.values())
    key = "a_w_ms2" if full else "a_w_band_limited_ms2"
    a_v = combined_value([chans[h_names[0]][key], chans[h_names[1]][key], chans["vertical"][key]], [kx, ky, kz])
    return {
        "file": tri.file,
        "notes": notes,
        "warnings": list(tri.warnings),
        "gravity": {
            "gravity_ms2": g.gravity_ms2,
            "up_axis": g.up_axis,
            "tilt_deg": g.tilt_deg,
            "horizontal_axes": list(g.horizontal_axes),
            "orientation_spread_deg": g.orientation_spread_deg,
        },
        "axes": chans,
        "vector_sum": {
            "a_v_ms2" if full else "a_v_band_limited_ms2": a_v,
            "k_factors": {h_names[0]: kx, h_names[1]: ky, "vertical": kz},
            "k_set": args.k_factors,
            "comfort_classes": list(comfort_classes(a_v)) if full else None,
            "colour": comfort_colour(a_v) if full else None,
        },
        "_recs": recs,
        "_three_axes": True,
    }


def _one_file(path: str, args: argparse.Namespace) -> dict[str, Any]:
    axes = _parse_axes(args.axes) if args.axes else None
    columns = [c for _, c in axes] if axes else (None if args.column is None else [args.column])
    data: bytes | None = None
    if columns is None:
        data, path = _read_bytes(path)
        three = _three_axes(path, data, args)
        if three is not None:
            return three
    recs = read_recordings(
        path,
        columns,
        time_column=None if args.time_column in ("none", "") else args.time_column,
        fs_hz=args.fs_hz,
        time_unit=args.time_unit,
        units=args.units,
        keep_dc=args.keep_dc,
        resample_hz=args.resample_hz,
        max_gap_s=args.max_gap_s,
        sep=args.sep,
        decimal=args.decimal,
        skip_rows=args.skip_rows,
        data=data,
    )
    notes = list(dict.fromkeys(n for r in recs for n in r.notes))
    warns = list(dict.fromkeys(w for r in recs for w in r.warnings))
    result: dict[str, Any] = {"file": recs[0].file, "notes": notes, "warnings": warns}
    if axes:
        chans = {}
        for (ax, _), rec in zip(axes, recs):
            chans[ax] = _figures(rec, AXIS_WEIGHTING[ax], args.integration_time_s) | {"column": rec.column}
        result["axes"] = chans
        full = all(c["_extra"]["full"] for c in chans.values())
        k = dict(zip("xyz", K_FACTORS[args.k_factors]))
        key = "a_w_ms2" if full else "a_w_band_limited_ms2"
        a_v = combined_value([c[key] for c in chans.values()], [k[a] for a in chans])
        result["vector_sum"] = {
            "a_v_ms2" if full else "a_v_band_limited_ms2": a_v,
            "k_factors": {a: k[a] for a in chans},
            "k_set": args.k_factors,
            "comfort_classes": list(comfort_classes(a_v)) if full else None,
            "colour": comfort_colour(a_v) if full else None,
        }
    else:
        result["channel"] = _figures(recs[0], args.weighting, args.integration_time_s) | {"column": recs[0].column}
    result["_recs"] = recs
    return result


def run(args: argparse.Namespace) -> int:
    check_json_target(args)
    if sum(p == "-" for p in args.recordings) > 1:
        raise ParameterError("standard input ('-') can be read once", "recordings", "-", "at most one '-'")
    if (args.ride_csv or args.ride_plot) and not (args.window_s or args.window_m):
        raise ParameterError(
            "--ride-csv/--ride-plot need --window-s or --window-m", "--window-s", "None", "a window length"
        )
    results = [_one_file(p, args) for p in args.recordings]
    for res in results:
        _ride(res, args)
    if args.plot:
        if len(results) != 1 or "channel" not in results[0]:
            raise ParameterError("--plot draws one channel of one file", "--plot", args.plot, "one file, --column")
        _plot(results[0]["_recs"][0], results[0]["channel"], args.integration_time_s, args.plot)
    if args.json is not None:
        docs = [_json_document(res, len(results) == 1) for res in results]
        emit_json(args, docs[0] if len(docs) == 1 else docs)
        if json_to_stdout(args):
            # What was assumed goes to standard error: standard output is the document.
            for res in results:
                for n in res["notes"]:
                    print(f"{res['file']}: {n}", file=sys.stderr)
                for w in res["warnings"]:
                    print(f"{res['file']}: WARNING: {w}", file=sys.stderr)
            return 0
    for res in results:
        _print_result(args, res)
    if args.plot:
        say(args, f"wrote {args.plot}")
    return 0


def _json_document(res: dict[str, Any], single: bool) -> dict[str, Any]:
    """A file's JSON document: the figures alone for one full-band channel of one file, else all of it."""
    if "channel" in res and single and res["channel"]["_extra"]["full"]:
        return {k: res["channel"][k] for k in JSON_KEYS}
    d = {"file": res["file"], "notes": res["notes"], "warnings": res["warnings"]}
    if "channel" in res:
        d["channel"] = _public(res["channel"])
    else:
        if "gravity" in res:
            d["gravity"] = res["gravity"]
        d["axes"] = {a: _public(c) for a, c in res["axes"].items()}
        d["vector_sum"] = res["vector_sum"]
    if res.get("ride") is not None:
        d["ride"] = res["ride"]
    return d


def _print_result(args: argparse.Namespace, res: dict[str, Any]) -> None:
    """A file's warnings, assumptions and figures as text."""
    for w in res["warnings"]:
        say(args, f"WARNING: {w}")
    say(args, f"{res['file']}")
    for n in res["notes"]:
        say(args, f"  assumed: {n}")
    if "channel" in res:
        _print_channel(args, f"[{res['channel']['column']}]", res["channel"])
    else:
        _print_axes(args, res)
    if res.get("ride"):
        _print_ride(args, res)


def _print_axes(args: argparse.Namespace, res: dict[str, Any]) -> None:
    """Each axis's figures and their vector sum."""
    three = res.get("_three_axes", False)
    for ax, c in res["axes"].items():
        _print_channel(args, ax if three else f"{ax} [{c['column']}]", c)
    v = res["vector_sum"]
    k = ", ".join(f"k {a} = {kk:g}" if three else f"k{a} = {kk:g}" for a, kk in v["k_factors"].items())
    if "a_v_ms2" in v:
        say(
            args,
            f"vector sum a_v = {v['a_v_ms2']:.4f} m/s^2 ({v['k_set']}: {k})  comfort: "
            f"{' / '.join(v['comfort_classes'])}  colour: {v['colour']}",
        )
    else:
        say(args, f"vector sum a_v (band-limited, NOT ISO 2631-1) = {v['a_v_band_limited_ms2']:.4f} m/s^2 ({k})")


def _weighted(rec: Recording, fig: dict[str, Any], integration_time_s: float) -> tuple[np.ndarray, np.ndarray]:
    if not fig["_extra"]["full"]:
        b = fig["_extra"]["band"]
        return b.weighted, b.running_rms
    ws = weighted_signal(
        rec.a_ms2, rec.fs_hz, fig["weighting"], source_rate_hz=rec.source_fs_hz, integration_time_s=integration_time_s
    )
    return ws.weighted_ms2, ws.running_rms_ms2


def _ride(res: dict[str, Any], args: argparse.Namespace) -> None:
    res["ride"] = None
    if not (args.window_s or args.window_m):
        return
    from ..recording.ride import plot_ride, ride_windows, write_ride_csv

    if res.get("_three_axes"):
        rec, fig = res["_recs"][0], res["axes"]["vertical"]
    elif "channel" not in res:
        raise ParameterError(
            "the whole-ride table is for one channel (--column), not --axes", "--window-s", "with --axes", "--column"
        )
    else:
        rec, fig = res["_recs"][0], res["channel"]
    y, running = _weighted(rec, fig, args.integration_time_s)
    speed = None if args.speed_kmh is None else kmh_to_mps(args.speed_kmh)
    colours = fig["_extra"]["full"] and fig["weighting"] in COMFORT_SCALE_WEIGHTINGS
    wins = ride_windows(y, rec.fs_hz, window_s=args.window_s, window_m=args.window_m, speed_mps=speed, colours=colours)
    res["ride"] = [w.__dict__ for w in wins]
    res["_wins"] = wins
    if args.ride_csv:
        write_ride_csv(args.ride_csv, wins)
    if args.ride_plot:
        note = "" if fig["_extra"]["full"] else fig["note"]
        plot_ride(
            args.ride_plot,
            wins,
            running_rms=running,
            fs_hz=rec.fs_hz,
            title=f"{rec.file} [{rec.column}], {fig['weighting']}",
            note=note,
        )


def _print_ride(args: argparse.Namespace, res: dict[str, Any]) -> None:
    wins = res["_wins"]
    by_m = wins and wins[0].start_m is not None
    say(args, f"  whole ride: {len(wins)} windows")
    say(args, f"  {'from':>9} {'to':>9}  {'a_w m/s^2':>10}  colour")
    for w in wins:
        lo, hi, u = (w.start_m, w.end_m, "m") if by_m else (w.start_s, w.end_s, "s")
        say(args, f"  {lo:8.2f}{u} {hi:8.2f}{u}  {w.a_w_ms2:10.4f}  {w.colour or '-'}")


def _plot(rec: Recording, fig: dict[str, Any], integration_time_s: float, out: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    weighted, running = _weighted(rec, fig, integration_time_s)
    t = np.arange(rec.a_ms2.size) / rec.fs_hz
    f, ax = plt.subplots(2, 1, sharex=True, figsize=(9, 5.5))
    ax[0].plot(
        t,
        rec.a_ms2,
        lw=0.6,
        color="0.5",
        label=f"raw {rec.column}" + (" (mean removed)" if rec.dc_removed_ms2 is not None else ""),
    )
    ax[0].plot(
        t,
        weighted,
        lw=0.8,
        color="C0",
        label=f"{fig['weighting']}-weighted" + ("" if fig["_extra"]["full"] else " (band-limited)"),
    )
    ax[0].set_ylabel("acceleration (m/s²)")
    ax[0].legend(loc="upper right")
    ax[1].plot(t, running, color="C1", label=f"running RMS, τ = {integration_time_s:g} s")
    ax[1].axhline(float(np.sqrt(np.mean(weighted**2))), color="C0", ls="--", lw=0.8, label="a_w")
    ax[1].set_xlabel("t (s)")
    ax[1].set_ylabel("m/s²")
    ax[1].legend(loc="upper right")
    f.suptitle(f"{rec.file}" + ("" if fig["_extra"]["full"] else " — band-limited, not ISO 2631-1"))
    f.tight_layout()
    f.savefig(out, dpi=120)
    plt.close(f)
