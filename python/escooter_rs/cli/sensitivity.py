"""``escooter sensitivity SPEC.toml --out DIR``: which design parameters matter (Sobol' indices, Morris screening).

The spec (TOML) names the base model and road ([study], [road], as for sweeps), the parameters and
their ranges ([parameters]: frame mass geometry, rider_mass_kg, pressure_bar or any model key path
such as tire_front.k_n_per_m), the outputs (deck_az.a_w_ms2, handlebar_az.vdv_ms175, front.dlc,
front.contact_loss_share, ...), the speeds and their time shares, the method (spectral, linearised
or mc) and the analysis ([sobol] or [morris]). Results: DIR/indices.parquet (CSV without pyarrow),
DIR/samples.parquet, DIR/summary.json and bar charts with confidence intervals.
"""

from __future__ import annotations

import argparse
import dataclasses
import logging
import os
import time
from typing import Any

from .. import _validate as check
from ..sensitivity import sensitivity_analysis
from ..sensitivity.report import write_sensitivity
from ..sensitivity.spec import sobol_base_sample, study_from_toml
from ..sweep.engine import METHODS
from .options import add_cluster_arguments, add_command, add_json_argument, cluster_from_args, emit_json, say

log = logging.getLogger(__name__)


def add_parser(sub: Any) -> None:
    p = add_command(
        sub,
        "sensitivity",
        help="global sensitivity of comfort and road holding to design parameters (Sobol' indices, Morris screening)",
        description=__doc__,
        examples=[
            "escooter sensitivity examples/seed001_sensitivity.toml --out sens",
            "escooter sensitivity examples/scooter_screening_sensitivity.toml --out screen --analysis morris",
            "escooter sensitivity my_study.toml --out sens --method mc --realisations 16 --scheduler tcp://HOST:8786",
        ],
    )
    p.add_argument("spec", help="TOML study spec")
    p.add_argument("--out", required=True, metavar="DIR", help="output directory (tables, summary.json, plots)")
    p.add_argument(
        "--analysis",
        choices=("sobol", "morris"),
        help="Sobol' indices or Morris screening (default: the spec's [sobol] or [morris] section, else sobol)",
    )
    p.add_argument(
        "--samples",
        type=int,
        metavar="N",
        help="Sobol' base sample N (a power of 2; N (d + 2) evaluations) or Morris trajectories (default: the spec's)",
    )
    p.add_argument(
        "--method",
        choices=METHODS,
        help="evaluation method instead of the spec's: spectral (linear models only), linearised, or mc",
    )
    p.add_argument(
        "--realisations",
        type=int,
        metavar="N",
        help="road realisations per point and speed with method mc (default: the spec's n_realisations)",
    )
    add_cluster_arguments(
        p,
        scheduler_help="evaluate the sample's batches on this Dask scheduler",
        threads_help="threads of the Monte-Carlo engine (default all cores; results do not depend on it)",
    )
    p.add_argument("--no-plots", action="store_true", help="write no plots")
    add_json_argument(p, "the summary (indices with confidence intervals, notes, runtime)")
    p.set_defaults(func=run_sensitivity)


def study_from_args(args: argparse.Namespace) -> tuple[Any, dict[str, Any]]:
    """The spec's study with ``--method`` and ``--realisations`` applied (shared with ``escooter optimise``)."""
    study, rest = study_from_toml(args.spec)
    changes: dict[str, Any] = {}
    if args.method is not None:
        changes["method"] = args.method
    if args.realisations is not None:
        changes["n_realisations"] = args.realisations
    if changes:
        study = dataclasses.replace(study, **changes)
        study.validate()
    return study, rest


def run_sensitivity(args: argparse.Namespace) -> int:
    # Options are checked under their own names (the message then says --samples, not sobol.n_base).
    if args.samples is not None:
        if args.analysis != "morris":
            sobol_base_sample("samples", args.samples)
        else:
            check.integer("samples", args.samples, minimum=2)
    if args.realisations is not None:
        check.integer("realisations", args.realisations, minimum=2)
    study, rest = study_from_args(args)
    analysis = args.analysis or ("morris" if rest.get("morris") is not None and rest.get("sobol") is None else "sobol")
    from ..sensitivity.spec import MorrisSettings, SobolSettings

    settings = rest.get(analysis) or (SobolSettings() if analysis == "sobol" else MorrisSettings())
    if args.samples is not None:
        settings = dataclasses.replace(
            settings, **({"n_base": args.samples} if analysis == "sobol" else {"trajectories": args.samples})
        )
        settings.check(analysis)
    d = study.space.dimension
    n = (
        settings.n_base * ((2 * d + 2) if getattr(settings, "second_order", False) else (d + 2))
        if analysis == "sobol"
        else settings.trajectories * (d + 1)
    )
    log.info(
        "%s: %d parameters, %d sample points × %d speed(s), method %s%s",
        analysis,
        d,
        n,
        len(study.speeds_kmh) if study.evaluator == "model" else 1,
        study.method if study.evaluator == "model" else study.evaluator,
        f", {study.n_realisations} realisations each" if study.evaluator == "model" and study.method == "mc" else "",
    )
    load0 = _load()
    t0 = time.perf_counter()
    result = sensitivity_analysis(
        study,
        analysis=analysis,
        settings=settings,
        **cluster_from_args(args),
    )
    elapsed = time.perf_counter() - t0
    runtime = {**runtime_record(elapsed, load0), "evaluations": result.n_evaluations}
    doc = write_sensitivity(
        result, args.out, plots=not args.no_plots, extra={"runtime": runtime, "spec": str(args.spec)}
    )
    _print(args, result)
    say(
        args,
        f"{result.n_evaluations} evaluations in {elapsed:.1f} s (load average {load0:.1f} → {_load():.1f} on "
        f"{os.cpu_count()} CPUs); results in {args.out} ({doc['tables_format']} tables)",
    )
    emit_json(args, doc)
    return 0


def runtime_record(elapsed_s: float, load_before: float) -> dict[str, Any]:
    """The run's time and the machine's load around it, for the summary (shared with ``escooter optimise``)."""
    return {
        "elapsed_s": elapsed_s,
        "load_average_1min_before": load_before,
        "load_average_1min_after": _load(),
        "cpus": os.cpu_count(),
    }


def _load() -> float:
    try:
        return float(os.getloadavg()[0])
    except OSError:  # pragma: no cover - platforms without getloadavg
        return float("nan")


def _print(args: argparse.Namespace, r: Any) -> None:
    notes = r.notes
    say(args, f"method: {notes.get('method')}; {notes.get('assumptions', '')}")
    if "liftoff_probability_max" in notes:
        say(
            args,
            f"Gaussian lift-off probability over the sample: up to {100 * notes['liftoff_probability_max']:.3g} % of "
            "the time",
        )
    sobol = hasattr(r, "ST")
    for o, out in enumerate(r.outputs):
        for c, lab in enumerate(r.labels):
            where = {"weighted": "the speed distribution", "all": "all"}.get(lab, f"{lab} km/h")
            say(
                args,
                f"\n{out} at {where} (mean {r.mean[o, c]:.4g}, variance {r.variance[o, c]:.3g})"
                if sobol
                else f"\n{out} at {where}",
            )
            if sobol and f"{out} at {lab}" in r.constant:
                say(args, "  constant over the sample: no variance to apportion (indices set to 0)")
                continue
            if sobol:
                say(args, f"  {'parameter':<28} {'S1 [95 % CI]':>26} {'ST [95 % CI]':>26}")
                h1, ht = r.half_width("S1")[o, c], r.half_width("ST")[o, c]
                for p, name in enumerate(r.names):
                    s1, st = r.S1[o, c, p], r.ST[o, c, p]
                    say(
                        args,
                        f"  {name:<28} {s1:8.3f} [{s1 - h1[p]:7.3f}, {s1 + h1[p]:6.3f}] {st:8.3f} "
                        f"[{st - ht[p]:7.3f}, {st + ht[p]:6.3f}]",
                    )
            else:
                h = r.half_width()[o, c]
                say(args, f"  {'parameter':<28} {'mu* [95 % CI]':>30} {'sigma':>10}")
                for p, name in enumerate(r.names):
                    m = r.mu_star[o, c, p]
                    say(args, f"  {name:<28} {m:10.4g} [{m - h[p]:9.4g}, {m + h[p]:9.4g}] {r.sigma[o, c, p]:10.4g}")
    if sobol and not r.evaluation.is_expectation:
        say(
            args,
            "\nMC error (bootstrap over realisations) is included in the intervals; points' median relative "
            "standard error: "
            + ", ".join(f"{k} {100 * v:.2g} %" for k, v in notes.get("point_relative_se_median", {}).items()),
        )
