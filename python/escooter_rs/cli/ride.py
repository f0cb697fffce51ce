"""``escooter ride RIDE``: one ride's comfort and road roughness, segment by segment, on a map.

RIDE is a phone logger's recording of one ride: the folder holding ``*_Acc.csv`` and
``*_GNSS.csv`` (``*_Gyro.csv`` optional) on one clock, or those files. The vertical is found
from gravity; the ride is cut into segments of --segment-m metres along the GNSS track (or
--segment-s seconds), each with its ISO 2631-1 a_w, MTVV, VDV, crest factor, horizontals and
vector sum, speed, position and seed 001's comfort colour, and, through the scooter model's
linearised response to an ISO 8608 road, its roughness Gd(n0), class and 95 % interval.
Written to --out: segments.csv, segments.parquet, segments.geojson and ride.html (one page
that works offline). See docs/recordings.md, "A ride" and "Road roughness from a ride".
"""

from __future__ import annotations

import argparse
import logging
from pathlib import Path
from typing import Any

from ..errors import ParameterError
from ..recording.triaxial import DEFAULT_MAX_JITTER_FRAC
from ..ride.analyse import analyse_ride
from ..ride.report import write_ride
from ..ride.roughness import response_curve
from ..ride.segments import Segmentation
from ..ride.track import DISTANCE_SOURCES
from ..simulation import SENSOR_CHANNELS
from .options import add_command, add_json_argument, add_model_arguments, emit_json, model_from_args, model_label, say

log = logging.getLogger(__name__)

SENSORS = tuple(c.removesuffix("_az") for c in SENSOR_CHANNELS)


def add_ride_arguments(p: argparse.ArgumentParser) -> None:
    """Options of how one ride is cut and estimated, shared by ``ride`` and ``rides``."""
    g = p.add_argument_group("segments")
    g.add_argument("--segment-m", type=float, metavar="M", help="segment length along the GNSS track, m (default 20)")
    g.add_argument("--segment-s", type=float, metavar="S", help="segments of S seconds instead of --segment-m")
    g.add_argument(
        "--distance-from",
        choices=DISTANCE_SOURCES,
        default="auto",
        help=(
            "distance along the track from the GNSS speed column or from the positions (auto: the speed where the "
            "file has it)"
        ),
    )
    g.add_argument(
        "--min-speed-kmh",
        type=float,
        default=3.0,
        metavar="KMH",
        help="no roughness estimate for a segment slower than this, km/h",
    )
    t = p.add_argument_group("accelerometer file")
    t.add_argument(
        "--resample-hz",
        type=float,
        metavar="F",
        help="put the accelerations on a uniform F Hz grid (default: their mean rate when jittered)",
    )
    t.add_argument(
        "--max-jitter-frac",
        type=float,
        default=DEFAULT_MAX_JITTER_FRAC,
        help="largest RMS jitter of the time steps (fraction of the median step) resampled without asking",
    )
    r = p.add_argument_group("roughness (ISO 8608, through the model's linearised response)")
    r.add_argument(
        "--sensor",
        choices=SENSORS,
        default="handlebar",
        help="where the phone was on the scooter: the model's sensor channel it is compared with",
    )
    r.add_argument(
        "--no-roughness", action="store_true", help="comfort figures only, no roughness estimate (and no model)"
    )
    add_model_arguments(p)


def segmentation_from_args(args: argparse.Namespace) -> Segmentation:
    if args.segment_m is not None and args.segment_s is not None:
        raise ParameterError("give --segment-m or --segment-s, not both", "segment_m", "both", "one of them")
    if args.segment_s is not None:
        return Segmentation(segment_m=None, segment_s=args.segment_s)
    return Segmentation(segment_m=20.0 if args.segment_m is None else args.segment_m)


def curve_maker(args: argparse.Namespace) -> Any:
    """The model's response curve for a recording's band (None: no roughness); the model is
    built, and so checked, before any file is read."""
    if args.no_roughness:
        return None
    model = model_from_args(args)
    channel = f"{args.sensor}_az"
    return lambda band_edge_hz, speeds_kmh: response_curve(
        model, channel, speeds_kmh=speeds_kmh, band_edge_hz=band_edge_hz
    )


def add_parser(sub: Any) -> None:
    p = add_command(
        sub,
        "ride",
        help="one ride's comfort and road roughness per segment, as a table, GeoJSON and an offline HTML map",
        description=__doc__,
        examples=[
            "escooter ride --generate my_ride            # writes a simulated ride in the logger's format",
            "escooter ride my_ride --out my_ride_map     # then open my_ride_map/ride.html",
            "escooter ride 20210827_142100/ --segment-m 50 --json",
            "escooter ride ride_Acc.csv ride_GNSS.csv --segment-s 5 --no-roughness",
        ],
    )
    p.add_argument(
        "ride",
        nargs="*",
        metavar="RIDE",
        help="the ride's folder, or its files (*_Acc.csv, *_GNSS.csv, optional *_Gyro.csv)",
    )
    p.add_argument("--out", metavar="DIR", help="folder for the outputs (default: ride-NAME in the current folder)")
    p.add_argument(
        "--no-parquet", action="store_true", help="do not write segments.parquet (it needs pyarrow, the 'sweep' extra)"
    )
    add_ride_arguments(p)
    gen = p.add_argument_group("a simulated ride (for trying the command)")
    gen.add_argument(
        "--generate",
        metavar="DIR",
        help="write a ride simulated over an ISO 8608 road into DIR in the logger's format, and stop",
    )
    gen.add_argument("--road-class", default="B", help="--generate: ISO 8608 class of the road (A-H)")
    gen.add_argument("--speeds-kmh", default="6,8", metavar="V,V,...", help="--generate: speeds of its legs, km/h")
    gen.add_argument("--leg-m", type=float, default=150.0, metavar="M", help="--generate: length of each leg, m")
    add_json_argument(p, "the ride's summary and segments")
    p.set_defaults(func=run)


def _speeds(text: str) -> list[float]:
    try:
        v = [float(x) for x in text.split(",") if x.strip()]
    except ValueError:
        v = []
    if not v or any(not x > 0 for x in v):
        raise ParameterError(
            f"invalid --speeds-kmh {text!r}: give positive speeds in km/h, e.g. 6,8", "speeds_kmh", text, "V,V,... > 0"
        )
    return v


def _generate(args: argparse.Namespace) -> int:
    from ..ride.synthetic import write_simulated_ride

    model = model_from_args(args)
    files = write_simulated_ride(
        args.generate,
        road_class=args.road_class,
        speeds_kmh=_speeds(args.speeds_kmh),
        leg_m=args.leg_m,
        model=model,
        channel=f"{args.sensor}_az",
    )
    say(
        args,
        f"wrote a ride simulated over an ISO 8608 class {args.road_class} road: "
        f"{', '.join(str(p) for p in files.all())}",
    )
    emit_json(
        args,
        {
            "generated": [str(p) for p in files.all()],
            "road_class": args.road_class,
            "speeds_kmh": _speeds(args.speeds_kmh),
        },
    )
    return 0


def run(args: argparse.Namespace) -> int:
    if args.generate:
        if args.ride:
            raise ParameterError(
                "--generate writes a ride and stops: give it without RIDE",
                "generate",
                args.generate,
                "--generate DIR alone",
            )
        return _generate(args)
    if not args.ride:
        raise ParameterError(
            "give the ride's folder or files (RIDE), or --generate DIR for a simulated one", "ride", "nothing", "RIDE"
        )
    seg = segmentation_from_args(args)
    result = analyse_ride(
        args.ride[0] if len(args.ride) == 1 else args.ride,
        segmentation=seg,
        curve=curve_maker(args),
        distance_from=args.distance_from,
        min_speed_kmh=args.min_speed_kmh,
        resample_hz=args.resample_hz,
        max_jitter_frac=args.max_jitter_frac,
    )
    label = "" if args.no_roughness else model_label(args) + f", sensor {args.sensor}"
    out = Path(args.out or f"ride-{result.name}")
    paths = write_ride(result, out, model_label=label, parquet=not args.no_parquet)
    s = result.summary()
    say(
        args,
        f"ride {result.name}: {s['segments']} segments of {seg.label()}, {s['distance_m']:.0f} m in "
        f"{s['duration_s']:.0f} s",
    )
    say(
        args,
        f"  a_w over the ride {s['a_w_ms2']:.3f} m/s²{' (band-limited)' if result.band_limited else ''}; sensor "
        f"tilted {result.tilt_deg:.1f}°",
    )
    say(args, "  share of time: " + ", ".join(f"{c} {100 * v:.0f} %" for c, v in s["share_of_time_by_colour"].items()))
    if s["iso8608_classes"]:
        say(
            args,
            "  ISO 8608 classes of the segments: "
            + ", ".join(f"{k} {v}" for k, v in sorted(s["iso8608_classes"].items()))
            + f" ({label})",
        )
        n_cav = int((result.segments["caveat"] != "").sum())
        if n_cav:
            say(args, f"  {n_cav} segment(s) with a caveat (see the 'caveat' column)")
    for note in result.notes:
        log.debug("note: %s", note)
    say(args, "  wrote " + ", ".join(str(p) for p in paths.values()))
    emit_json(
        args,
        {
            "summary": s,
            "model": label,
            "outputs": {k: str(v) for k, v in paths.items()},
            "segments": result.segments.to_dict(orient="records"),
        },
    )
    return 0
