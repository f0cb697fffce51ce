"""``escooter simulate``: one run of a model over a road; a CSV of every channel, road-holding figures.

With ``--case case.json --run RUN`` it simulates a recorded case's baseline on that run's
measured road, speed and start position, acquired as the case format says (integrate-and-
dump at the run's sample rate): the CSV has the recording's columns, so the two compare
row by row.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

import numpy as np

from .. import _validate as check
from ..errors import ParameterError
from ..road import parse_road
from ..road.composite import as_road
from ..simulation import SENSOR_CHANNELS, simulate
from .options import (
    add_command,
    add_envelope_arguments,
    add_json_argument,
    add_model_arguments,
    emit_json,
    envelope_from_args,
    model_from_args,
    model_label,
    say,
)


def add_parser(sub: Any) -> None:
    p = add_command(
        sub,
        "simulate",
        help="simulate one run and write a CSV",
        description=__doc__,
        examples=[
            "escooter simulate --speed-kmh 19 --road obstacle:A --duration-s 3 --out run.csv",
            "escooter simulate --preset seed000 --pressure-bar 2.0 --rider-mass-kg 75 --speed-kmh 17 --road "
            "profile:road.csv --json",
            "escooter simulate --case examples/cases/m01/case.json --run run1 --out run1_sim.csv",
        ],
    )
    add_model_arguments(p)
    p.add_argument(
        "--speed-kmh", type=float, metavar="KMH", help="forward speed, km/h (required unless --case gives it)"
    )
    p.add_argument(
        "--road",
        default="flat",
        help=(
            "road: flat | obstacle:A|B|C[,x=M] | profile:FILE.csv | iso8608:B[,seed=S] | iso8608:phi0=2e-6,w=2 "
            "(join with +)"
        ),
    )
    p.add_argument("--duration-s", type=float, default=3.0, metavar="S", help="duration, s")
    p.add_argument("--dt-s", type=float, default=1e-4, metavar="S", help="RK4 step, s")
    p.add_argument(
        "--output-dt-s", type=float, default=1e-3, metavar="S", help="output interval, s (a multiple of --dt-s)"
    )
    p.add_argument(
        "--start-x-m",
        type=float,
        metavar="M",
        help=(
            "front contact abscissa at t = 0, m (default 0; on a profile, so that the rear wheel starts on its "
            "first row)"
        ),
    )
    p.add_argument(
        "--case",
        metavar="CASE.json",
        help="simulate this case's baseline model (case format escooter-case/1) on one of its runs",
    )
    p.add_argument("--run", metavar="RUN", help="the run of --case (its id, e.g. run1)")
    p.add_argument(
        "--out", metavar="FILE.csv", help="CSV to write (t_s, sensor channels, tire forces, ...); - for standard output"
    )
    add_json_argument(p, "the road-holding figures")
    add_envelope_arguments(p)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    if args.case is not None or args.run is not None:
        return _run_case(args)
    if args.speed_kmh is None:
        raise ParameterError(
            "invalid parameter `speed_kmh`: required (km/h)", "speed_kmh", "missing", "a speed in km/h"
        )
    model = model_from_args(args)
    road = parse_road(args.road)
    envelope = envelope_from_args(args)
    start = args.start_x_m
    if start is None:
        profiles = as_road(road).profiles
        # FORMAT.md's convention: the rear contact starts on the profile's first row; an enveloping
        # tyre reaches a radius further (plus 1 cm), so it starts that much later.
        reach = max(envelope.radius_m) + 0.01 if envelope is not None else 0.0
        start = max(float(p.x_m[0]) for p in profiles) + model.wheelbase_m + reach if profiles else 0.0
    result = simulate(
        model,
        road,
        speed_kmh=args.speed_kmh,
        duration_s=args.duration_s,
        dt_s=args.dt_s,
        output_dt_s=args.output_dt_s,
        front_start_x_m=start,
        envelope=envelope,
    )
    if args.out:
        result.to_csv(sys.stdout if args.out == "-" else args.out)
    holding = {k: vars(v) for k, v in result.road_holding.items()}
    emit_json(
        args,
        {
            "model": model_label(args),
            "speed_kmh": args.speed_kmh,
            "road": args.road,
            "front_start_x_m": start,
            "envelope": envelope is not None,
            "road_holding": holding,
            "out": args.out,
        },
    )
    contact = "tyre enveloping" if envelope is not None else "point contact"
    say(
        args,
        f"{model_label(args)} at {args.speed_kmh:g} km/h over {args.road}, {args.duration_s:g} s from x = {start:g} "
        f"m, {contact}",
    )
    say(args, f"{'wheel':6} {'static N':>9} {'DLC':>7} {'no-contact':>11} {'min F N':>9}")
    for k, h in result.road_holding.items():
        say(
            args,
            f"{k:6} {h.static_load_n:9.1f} {h.dynamic_load_coefficient:7.3f} {h.contact_loss_share:10.1%} "
            f"{h.min_force_n:9.1f}",
        )
    if args.out and args.out != "-":
        say(args, f"wrote {args.out}")
    return 0


def _run_case(args: argparse.Namespace) -> int:
    from ..diagnosis.align import Alignment, Variant, simulate_run_reference
    from ..diagnosis.case import load_case

    if args.case is None or args.run is None:
        raise ParameterError(
            "--case and --run go together: the case file and the id of one of its runs",
            "case",
            "one of --case / --run",
            "--case CASE.json --run RUN",
        )
    for option, value in (
        ("--speed-kmh", args.speed_kmh),
        ("--start-x-m", args.start_x_m),
        ("--model", args.model),
        ("--preset", args.preset),
    ):
        if value is not None:
            raise ParameterError(
                f"{option} cannot be combined with --case: the case gives the model, the speed and the start",
                "case",
                option,
                "--case CASE.json --run RUN alone",
            )
    path = Path(args.case)
    case = load_case(path.parent if path.is_file() else path)
    runs = {r.id: r for r in case.runs}
    if args.run not in runs:
        raise ParameterError(
            f"--run {args.run!r}: the case has runs {', '.join(runs)}", "run", repr(args.run), " | ".join(runs)
        )
    r = runs[args.run]
    if getattr(r, "road", None) is None:
        raise ParameterError(
            f"--run {args.run!r} is on a road that was not measured (no road file): it cannot be simulated sample by "
            "sample",
            "run",
            repr(args.run),
            "a run with a road file",
        )
    channels = simulate_run_reference(Variant(case.model), r, Alignment(check.kmh_to_mps(r.speed_kmh), 0.0))
    t = np.arange(r.n_samples) / r.sample_rate_hz
    if args.out:
        cols = ["t_s", *SENSOR_CHANNELS]
        np.savetxt(
            args.out,
            np.column_stack([t] + [channels[c] for c in SENSOR_CHANNELS]),
            delimiter=",",
            header=",".join(cols),
            comments="",
            fmt="%.9g",
        )
    rms = {c: float(np.sqrt(np.mean(channels[c] ** 2))) for c in SENSOR_CHANNELS}
    emit_json(
        args,
        {
            "case": case.name,
            "run": r.id,
            "speed_kmh": r.speed_kmh,
            "sample_rate_hz": r.sample_rate_hz,
            "n_samples": r.n_samples,
            "rms_ms2": rms,
            "out": args.out,
        },
    )
    say(
        args,
        f"{case.name} {r.id}: baseline at {r.speed_kmh:g} km/h (nominal, tau = 0), {r.n_samples} samples at "
        f"{r.sample_rate_hz:g} Hz",
    )
    for c in SENSOR_CHANNELS:
        say(args, f"  {c:13} RMS {rms[c]:8.3f} m/s²")
    if args.out:
        say(args, f"wrote {args.out}")
    return 0
