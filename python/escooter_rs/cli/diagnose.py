"""``escooter diagnose CASE_DIR --out OUT_DIR``: mismatch diagnosis of a recorded case (docs/diagnosis.md)."""

from __future__ import annotations

import argparse

from .options import add_command


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = add_command(
        sub,
        "diagnose",
        help="locate and name the physics a case's baseline leaves out",
        description=__doc__,
        examples=["escooter diagnose examples/cases/m01 --out report_m01", "escooter diagnose my_case/ --out out/ -v"],
    )
    p.add_argument("case_dir", metavar="CASE_DIR", help="case folder (case.json, runN.csv, runN_road.csv)")
    p.add_argument(
        "--out", required=True, metavar="OUT_DIR", help="folder for diagnosis.json, report.html and the PNG plots"
    )
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from ..diagnosis import diagnose, write_report

    d = diagnose(args.case_dir)
    paths = write_report(d, args.out)
    print(f"{d.case.name}: effects {d.effects or '[] (recalibration only)'}; wrote {paths['json']} and {paths['html']}")
    return 0
