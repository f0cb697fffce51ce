"""``escooter montecarlo``: comfort and road-holding figures over random road realisations.

``--method mc`` (default) runs the model itself on each realisation in the Rust core and
reports the mean with its 95 % confidence interval. ``--method spectral`` gives the exact
expectation of a linear model in milliseconds and is refused for a non-linear one (the
default unilateral contact, quadratic tyres); ``--method linearised`` gives that
expectation for the linearised model explicitly, with each wheel's Gaussian probability of
leaving the road and a warning when it is not negligible. Expectations have no CI.
"""

from __future__ import annotations

import argparse
import dataclasses
import logging
import warnings
from typing import Any

from ..errors import ParameterError
from ..iso2631 import WEIGHTINGS, comfort_colour
from ..road.iso8608 import Iso8608Road, iso8608_from_spec
from ..sweep.engine import METHODS, monte_carlo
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

log = logging.getLogger(__name__)


def road_from_arg(spec: str, convention: str | None, n_sines: int | None) -> Iso8608Road:
    kind, _, rest = spec.partition(":")
    if kind != "iso8608":
        raise ParameterError(
            f"invalid road {spec!r}: Monte-Carlo studies need a random road (iso8608:...)",
            "road",
            spec,
            "iso8608:CLASS[,...] | iso8608:phi0=...",
        )
    road = iso8608_from_spec(rest, spec)
    if convention is not None:
        road = dataclasses.replace(road, convention=convention)
    if n_sines is not None:
        road = dataclasses.replace(road, n_sines=n_sines)
    road.spec()  # validates (n_sines >= 1, ...)
    return road


def add_parser(sub: Any) -> None:
    p = add_command(
        sub,
        "montecarlo",
        help="Monte-Carlo comfort figures over random road realisations",
        description=__doc__,
        examples=[
            "escooter montecarlo --road iso8608:phi0=2e-6,w=2 --length-m 300 --speed-kmh 25 --realisations 200 "
            "--seed 1 --json mc.json",
            "escooter montecarlo --road iso8608:B --speed-kmh 15 --speed-kmh 25 --contact bilateral --method spectral",
            "escooter montecarlo --road iso8608:B --speed-kmh 25 --method linearised --json -",
        ],
    )
    add_model_arguments(p)
    p.add_argument(
        "--road",
        default="iso8608:phi0=2e-6,w=2",
        help=(
            "random road, iso8608:CLASS[,seed=S,n=N,convention=paper] or iso8608:phi0=PHI0,w=W (default: seed 001's "
            "Φ(Ω0) = 2e-6 m³, w = 2)"
        ),
    )
    p.add_argument("--length-m", type=float, default=300.0, metavar="M", help="road length travelled per run, m")
    p.add_argument(
        "--speed-kmh", type=float, action="append", required=True, metavar="KMH", help="speed, km/h; repeat for several"
    )
    p.add_argument("--realisations", type=int, default=100, metavar="N", help="realisations per speed (method mc)")
    p.add_argument("--seed", type=int, default=1, help="seed of the road realisations (common to every speed)")
    p.add_argument(
        "--n-sines", type=int, metavar="N", help="number of sines of the road (default: the road's own, 4096)"
    )
    p.add_argument(
        "--dt-s", type=float, default=1e-3, metavar="S", help="RK4 step, s (also the filters' sample interval)"
    )
    p.add_argument(
        "--convention",
        choices=("iso", "paper"),
        help="amplitude convention of the road (default iso: A_i = sqrt(2 Φ ΔΩ))",
    )
    p.add_argument(
        "--method",
        choices=METHODS,
        default="mc",
        help=(
            "mc: realisations of the model; spectral: exact expectation of a linear model; linearised: expectation "
            "of the linearised model"
        ),
    )
    p.add_argument(
        "--weighting", choices=WEIGHTINGS, default="Wk", help="ISO 2631-1 frequency weighting of the vertical channels"
    )
    p.add_argument("--threads", type=int, metavar="N", help="threads (default all cores; results do not depend on it)")
    add_json_argument(p, "the results document")
    add_envelope_arguments(p)
    p.set_defaults(func=run_montecarlo)


def run_montecarlo(args: argparse.Namespace) -> int:
    model = model_from_args(args)
    road = road_from_arg(args.road, args.convention, args.n_sines)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        r = monte_carlo(
            model,
            road,
            speeds_kmh=args.speed_kmh,
            n_realisations=args.realisations,
            seed=args.seed,
            length_m=args.length_m,
            dt_s=args.dt_s,
            weighting=args.weighting,
            method=args.method,
            n_threads=args.threads,
            envelope=envelope_from_args(args),
        )
    for w in caught:
        log.warning("warning: %s", w.message)
    doc = r.to_json()
    doc["model"] = model_label(args)
    doc["road"] = args.road
    emit_json(args, doc)
    if args.envelope:
        say(
            args,
            "tyre enveloping on: linear models ran the stepped linear map (the harmonic path cannot take an "
            "enveloped road)",
        )
    if r.is_expectation:
        say(args, f"{args.method}: expectation of the linearised model, no sampling error (so no confidence interval)")
    for res in doc["results"]:
        a = res["channels"]["deck_az"]["a_w_ms2"]
        if r.is_expectation:
            lift = ", ".join(
                f"{w} {100 * h['liftoff_probability_gaussian']:.2g} %" for w, h in res["road_holding"].items()
            )
            say(
                args,
                f"{res['speed_kmh']:6.1f} km/h  deck a_w = {a['expected']:.3f} m/s² (expected)  "
                f"{comfort_colour(a['expected'])}  tyre force < 0 (Gaussian): {lift}",
            )
        else:
            loss = ", ".join(
                f"{w} {100 * h['contact_loss_share']['mean']:.2g} %"
                for w, h in res["road_holding"].items()
                if "contact_loss_share" in h
            )
            say(
                args,
                f"{res['speed_kmh']:6.1f} km/h  deck a_w = {a['mean']:.3f} m/s²  CI95 [{a['ci95'][0]:.3f}, "
                f"{a['ci95'][1]:.3f}]  {comfort_colour(a['mean'])}  no contact: {loss}",
            )
    failed = sum(e is not None for e in r.errors)
    if failed:
        log.warning("%d run(s) failed: %s", failed, next(e for e in r.errors if e))
    return 0
