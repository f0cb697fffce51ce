"""``escooter road``: sample a road (random, obstacles, profiles, OpenCRG sections) to an ``x_m,h_m`` CSV;
classify a measured profile (ISO 8608 class, fitted Gd(n0) and waviness, IRI); envelope it through a model's tyres."""

from __future__ import annotations

import argparse
from typing import Any

import numpy as np

from .. import _validate as check
from ..errors import ParameterError
from ..road import Road, classify, envelope, parse_road, read_profile_csv, sample_road
from ..road.analysis import classify_profile
from ..road.enveloping import enveloped_road
from ..studies.road_figures import write_doc_plots
from .options import (
    add_command,
    add_envelope_arguments,
    add_json_argument,
    add_model_arguments,
    check_json_target,
    emit_json,
    envelope_from_args,
    model_from_args,
    model_label,
    say,
)


def add_parser(sub: Any) -> None:
    p = add_command(
        sub,
        "road",
        help="sample a road profile to a CSV (x_m,h_m); classify a measured one",
        description=__doc__,
        examples=[
            "escooter road --road iso8608:B --length-m 300 --dx-m 0.005 --seed 1 --out road.csv",
            "escooter road --road obstacle:B --length-m 10 --dx-m 0.0005 --envelope-deck-kg 90 --out b.csv",
            "escooter road --road crg:belgian_block.crg,v=0.5 --out section.csv --classify",
            "escooter road --classify profile.csv --json classification.json",
            "escooter road --road crg:belgian_block.crg --envelope --out enveloped.csv",
        ],
    )
    p.add_argument(
        "--road",
        default="iso8608:B",
        help=(
            "road: iso8608:B | iso8608:phi0=2e-6,w=2 | obstacle:A[,x=M] | profile:FILE.csv | crg:FILE.crg[,v=M] "
            "(join with +)"
        ),
    )
    p.add_argument("--length-m", type=float, help="length to sample (m); default 300, or a measured road's own length")
    p.add_argument("--dx-m", type=float, help="spacing (m); default 0.005, or a measured road's own spacing")
    p.add_argument("--start-x-m", type=float, default=0.0, help="first abscissa (m)")
    p.add_argument("--seed", type=int, help="seed of ISO 8608 components (overrides seed= in --road)")
    p.add_argument("--realisation", type=int, help="realisation index of ISO 8608 components")
    p.add_argument(
        "--convention", choices=("iso", "paper"), help="amplitude convention of ISO 8608 components (default iso)"
    )
    p.add_argument(
        "--envelope-deck-kg", type=float, help="also apply the tire enveloping filter for this bench deck load (kg)"
    )
    p.add_argument(
        "--classify",
        metavar="PROFILE.csv",
        nargs="?",
        const="",
        help=(
            "ISO 8608 class, fitted Gd(n0) and waviness, and IRI of PROFILE.csv (x_m,h_m), or of --road when no "
            "file is given"
        ),
    )
    add_model_arguments(p)
    add_envelope_arguments(p)
    p.add_argument("--out", help="CSV to write (x_m,h_m; with --envelope also each tyre's effective road)")
    add_json_argument(p, "the classification (with --classify)")
    p.add_argument(
        "--doc-plots",
        metavar="DIR",
        help="write the docs/roads.md and docs/recordings.md figures to DIR and exit (needs matplotlib)",
    )
    p.add_argument(
        "--crg-sample",
        metavar="FILE.crg",
        help="with --doc-plots: ASAM's belgian_block.crg for the measured-surface figure (not shipped)",
    )
    p.set_defaults(func=run)


def _override(road: Road, args: argparse.Namespace) -> Road:
    if args.seed is not None:
        check.integer("seed", args.seed, minimum=0, maximum=2**64 - 1)
    if args.realisation is not None:
        check.integer("realisation", args.realisation, minimum=0, maximum=2**64 - 1)
    items = []
    for it in road.extra_items:
        if it.get("kind") == "iso8608":
            it = dict(it)
            for key, val in (("seed", args.seed), ("realisation", args.realisation), ("convention", args.convention)):
                if val is not None:
                    it[key] = val
        items.append(it)
    return Road(road.obstacles, road.profiles, tuple(items))


def _print_classification(args: argparse.Namespace, label: str, x: np.ndarray, h: np.ndarray) -> None:
    c = classify_profile(x, h)
    doc = {
        "profile": label,
        "length_m": float(x[-1] - x[0]),
        "dx_m": float(x[1] - x[0]),
        "iso8608_class": c.road_class,
        "gd_n0_m3_w2": c.gd_n0_m3,
        "gd_n0_fit_m3": c.gd_n0_fit_m3,
        "waviness_fit": c.waviness_fit,
        "band_cycle_per_m": list(c.band_cycle_per_m),
        "octave_centres_cycle_per_m": list(c.octave_centres_cycle_per_m),
        "octave_gd_m3": list(c.octave_gd_m3),
        "iri_m_per_km": c.iri_m_per_km,
    }
    emit_json(args, doc)
    say(args, f"{label}: {doc['length_m']:g} m at {doc['dx_m']:g} m")
    say(
        args,
        f"  ISO 8608 class {c.road_class}: Gd(n0) = {c.gd_n0_m3:.3g} m^3 with w = 2 (octaves "
        f"{c.band_cycle_per_m[0]:.3g}-{c.band_cycle_per_m[1]:.3g} cycle/m)",
    )
    say(
        args,
        f"  two-parameter fit: Gd(n0) = {c.gd_n0_fit_m3:.3g} m^3, waviness w = {c.waviness_fit:.2f} "
        f"({len(c.octave_gd_m3)} octave bands)",
    )
    if len(c.octave_gd_m3) < 3:
        say(args, "  note: fewer than 3 octave bands: the fit is weak (a longer profile resolves longer waves)")
    if c.iri_m_per_km is None:
        say(args, "  IRI: profile shorter than 11.25 m (ASTM E1926 initialisation), not computed")
    else:
        say(args, f"  IRI = {c.iri_m_per_km:.2f} m/km (Golden Car at 80 km/h, ASTM E1926)")


def _measured_length(road: Road) -> tuple[float, float, float] | None:
    """(start, length, spacing) of a road made of one measured profile and nothing random."""
    if len(road.profiles) == 1 and not road.extra_items:
        p = road.profiles[0]
        return float(p.x_m[0]), float(p.x_m[-1] - p.x_m[0]), float(np.median(np.diff(p.x_m)))
    return None


def _say_crg_assumptions(args: argparse.Namespace, road: Road) -> None:
    """Say what an OpenCRG road's reading assumed."""
    for prof in road.profiles:
        if prof.source.startswith("crg:"):
            from ..road.crg import crg_from_spec

            for term in args.road.split("+"):
                if term.strip().startswith("crg:"):
                    for n in crg_from_spec(term.strip()[4:], args.road).notes:
                        say(args, f"  assumed: {n}")


def _sampling(args: argparse.Namespace, road: Road) -> tuple[float, float, float]:
    """Start, length and step of the sampling, m: the options, else a measured profile's, else 0, 300, 0.005."""
    measured = _measured_length(road)
    start = args.start_x_m if measured is None or args.start_x_m else measured[0]
    length = args.length_m if args.length_m is not None else (measured[1] if measured else 300.0)
    dx = args.dx_m if args.dx_m is not None else (measured[2] if measured else 0.005)
    return start, length, dx


def _with_enveloped_wheels(
    args: argparse.Namespace, road: Road, x: np.ndarray, h: np.ndarray, env: Any
) -> tuple[np.ndarray, np.ndarray, list[np.ndarray], list[str]]:
    """The road and each wheel's enveloped road through the model's tyres, a tyre's reach cut at both ends."""
    if args.envelope_deck_kg is not None:
        raise ParameterError(
            "give --envelope (the model's tyres) or --envelope-deck-kg (the seed 000 bench), not both",
            "--envelope",
            "with --envelope-deck-kg",
            "one of them",
        )
    model = model_from_args(args)
    r = max(env.radius_m) + 3 * env.tread_step_m * env.hub_every
    if x[-1] - x[0] <= 2 * r:
        raise ParameterError(
            f"--envelope needs a road longer than two tyre radii ({2 * r:g} m)",
            "--length-m",
            f"{x[-1] - x[0]:g}",
            f"> {2 * r:g} m",
        )
    sel = (x >= x[0] + r) & (x <= x[-1] - r)
    wheels = enveloped_road(model, road, float(x[sel][0]), float(x[sel][-1]), env)
    x, h = x[sel], h[sel]
    cols, names = [x, h], ["x_m", "h_m"]
    for w in ("front", "rear"):
        cols.append(wheels[w].height_m(x))
        names.append(f"h_{w}_enveloped_m")
    say(
        args,
        f"enveloped through {model_label(args)}'s tyres (static loads "
        f"{', '.join(f'{v:.0f} N' for v in model.info().static_load_n)}, radii "
        f"{env.radius_m[0]:g}/{env.radius_m[1]:g} m); the first and last {r:.3f} m are dropped (the tyre reaches "
        "beyond them)",
    )
    return x, h, cols, names


def run(args: argparse.Namespace) -> int:
    check_json_target(args)
    if args.doc_plots:
        from ..studies.real_data_figures import write_real_data_plots

        for path in write_doc_plots(args.doc_plots) + write_real_data_plots(args.doc_plots, args.crg_sample):
            print(f"wrote {path}")
        return 0
    if args.classify:
        prof = read_profile_csv(args.classify)
        _print_classification(args, args.classify, prof.x_m, prof.h_m)
        return 0
    road = _override(parse_road(args.road), args)
    _say_crg_assumptions(args, road)
    start, length, dx = _sampling(args, road)
    x, h = sample_road(road, length, dx, start_x_m=start)
    if args.envelope_deck_kg is not None:
        h = envelope(road, x, deck_load_kg=args.envelope_deck_kg, pressure_bar=args.pressure_bar).h_m
    cols, names = [x, h], ["x_m", "h_m"]
    env = envelope_from_args(args)
    if env is not None:
        x, h, cols, names = _with_enveloped_wheels(args, road, x, h, env)
    if args.out:
        np.savetxt(args.out, np.column_stack(cols), delimiter=",", header=",".join(names), comments="", fmt="%.10g")
    say(
        args,
        f"{args.road}: {x.size} samples over [{x[0]:g}, {x[-1]:g}] m, h std {np.std(h) * 1e3:.3f} mm, range "
        f"[{h.min() * 1e3:.3f}, {h.max() * 1e3:.3f}] mm",
    )
    for name, col in zip(names[2:], cols[2:]):
        say(args, f"  {name}: std {np.std(col) * 1e3:.3f} mm")
    if args.classify == "":
        _print_classification(args, args.road, x, h)
    elif road.extra_items and not road.obstacles and not road.profiles and x[-1] - x[0] >= 100:
        cls, gd = classify(x, h)
        say(args, f"ISO 8608 class from the profile: {cls} (Gd(n0) = {gd:.3g} m^3)")
    if args.out:
        say(args, f"wrote {args.out}")
    if args.json and args.classify is None:
        raise ParameterError("--json writes the classification: add --classify", "--json", args.json, "with --classify")
    return 0
