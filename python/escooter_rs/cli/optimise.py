"""``escooter optimise SPEC.toml --out DIR``: the best design within bounds and constraints.

The spec is a sensitivity spec ([study], [road], [parameters]) plus [objective] (an output at a
speed or over the speed distribution, e.g. the speed-weighted deck a_w), [[constraints]] (outputs
such as the contact-loss share, or static quantities: static_load_front_share, wheelbase_m, or
any key path such as frame.mass_kg), optionally [pareto] (two objectives: comfort against road
holding), [optimiser] (differential evolution) and [reevaluate] (the Monte-Carlo check of the
optimum against the reference design on fresh roads, common random numbers, with 95 % CIs).
Results: DIR/optimum.json, DIR/reevaluation.parquet, history, response and pareto tables, plots.
"""

from __future__ import annotations

import argparse
import dataclasses
import logging
import os
import time
from typing import Any

from .. import _validate as check
from ..sensitivity.optimise import optimise
from ..sensitivity.problem import problem_from_dict
from ..sensitivity.report import write_optimisation
from ..sweep.dask import connect
from ..sweep.engine import METHODS
from .options import add_cluster_arguments, add_command, add_json_argument, emit_json, say
from .sensitivity import _load, runtime_record, study_from_args

log = logging.getLogger(__name__)


def add_parser(sub: Any) -> None:
    p = add_command(
        sub,
        "optimise",
        help=(
            "constrained design optimisation (comfort under road-holding and geometry limits), Pareto front, CRN "
            "re-evaluation"
        ),
        description=__doc__,
        examples=[
            "escooter optimise examples/seed001_optimise.toml --out opt",
            "escooter optimise my_problem.toml --out opt --reevaluate-realisations 128",
            "escooter optimise my_problem.toml --out opt --scheduler tcp://HOST:8786",
        ],
    )
    p.add_argument("spec", help="TOML problem spec")
    p.add_argument("--out", required=True, metavar="DIR", help="output directory (optimum.json, tables, plots)")
    p.add_argument(
        "--method",
        choices=METHODS,
        help="evaluation method of the optimisation instead of the spec's (the re-evaluation is always mc)",
    )
    p.add_argument(
        "--realisations",
        type=int,
        metavar="N",
        help="road realisations per point with method mc (default: the spec's n_realisations)",
    )
    p.add_argument(
        "--reevaluate-realisations",
        type=int,
        metavar="N",
        help="roads of the Monte-Carlo re-evaluation (default: the spec's [reevaluate] n_realisations)",
    )
    p.add_argument(
        "--maxiter",
        type=int,
        metavar="N",
        help="differential-evolution generations (default: the spec's [optimiser] maxiter)",
    )
    add_cluster_arguments(
        p,
        scheduler_help="evaluate each generation on this Dask scheduler",
        threads_help="threads of the Monte-Carlo engine (default all cores)",
    )
    p.add_argument("--no-plots", action="store_true", help="write no plots")
    add_json_argument(p, "the optimum, its re-evaluation and the Pareto front")
    p.set_defaults(func=run_optimise)


def run_optimise(args: argparse.Namespace) -> int:
    for name in ("realisations", "reevaluate_realisations"):
        if getattr(args, name) is not None:
            check.integer(name, getattr(args, name), minimum=2)
    if args.maxiter is not None:
        check.integer("maxiter", args.maxiter, minimum=1)
    study, rest = study_from_args(args)
    problem = problem_from_dict(rest, study)
    if args.reevaluate_realisations is not None:
        problem = dataclasses.replace(
            problem, reevaluate=dataclasses.replace(problem.reevaluate, n_realisations=args.reevaluate_realisations)
        )
    if args.maxiter is not None:
        problem = dataclasses.replace(problem, optimiser=dataclasses.replace(problem.optimiser, maxiter=args.maxiter))
    client = connect(args.scheduler, timeout_s=args.connect_timeout_s) if args.scheduler else None
    load0 = _load()
    t0 = time.perf_counter()
    try:
        r = optimise(study, problem, client=client, n_threads=args.threads, progress=lambda m: log.info("%s", m))
    finally:
        if client is not None:
            client.close()
    elapsed = time.perf_counter() - t0
    runtime = runtime_record(elapsed, load0)
    doc = write_optimisation(r, args.out, plots=not args.no_plots, extra={"runtime": runtime, "spec": str(args.spec)})
    say(args, f"objective: {problem.objective.label} (method {study.method}); {r.optimiser['nfev']} designs evaluated")
    say(
        args,
        "optimum:   "
        + ", ".join(f"{k} = {v:.5g}" for k, v in r.optimum.items())
        + ("" if r.feasible else "   (NOT feasible: least infeasible design)"),
    )
    say(args, "reference: " + ", ".join(f"{k} = {v:.5g}" for k, v in r.reference.items()))
    for label, v in r.constraint_values.items():
        say(args, f"  constraint {label}: {v:.4g}")
    imp = r.improvement()
    say(args, f"re-evaluated ({r.notes['reevaluation']}):")
    df = r.reevaluation
    for _, row in df[df.design.isin(["reference", "optimum"])].iterrows():
        say(
            args,
            f"  {row.design:<9} {row.output} at {row.speed}: {row['mean']:.4g} [{row.ci95_lo:.4g}, {row.ci95_hi:.4g}]"
            + (
                f"   improvement {row.improvement_pct:.2f} % [{row.improvement_ci95_lo:.2f}, "
                f"{row.improvement_ci95_hi:.2f}]"
                if row.design == "optimum"
                else ""
            ),
        )
    say(
        args,
        f"improvement of {problem.objective.label}: {imp['improvement_pct']:.2f} % [95 % CI "
        f"{imp['improvement_ci95_lo']:.2f}, {imp['improvement_ci95_hi']:.2f}] (common random numbers)",
    )
    if r.pareto is not None:
        say(
            args,
            f"Pareto front ({r.pareto.attrs['f1']} against {r.pareto.attrs['f2']}): {len(r.pareto)} points, "
            f"{len(r.explored_front)} non-dominated explored designs",
        )
    say(
        args,
        f"{elapsed:.1f} s (load average {load0:.1f} → {_load():.1f} on {os.cpu_count()} CPUs); results in {args.out} "
        f"({doc['tables_format']} tables)",
    )
    emit_json(args, doc)
    return 0
