"""``escooter examples --out DIR``: copy the example cases and design specs shipped with the package.

The cases (``cases/NAME/case.json`` with their recordings and roads, answers in
``cases/answers.json``) are for ``escooter diagnose``; the TOML specs for ``escooter sweep``.
"""

from __future__ import annotations

import argparse
import shutil
from importlib import resources
from pathlib import Path
from typing import Any

from ..errors import ParameterError
from .options import add_command, say


def add_parser(sub: Any) -> None:
    p = add_command(
        sub,
        "examples",
        help="copy the example cases and design specs shipped with the package",
        description=__doc__,
        examples=["escooter examples --out examples", "escooter examples --list"],
    )
    p.add_argument(
        "--out", metavar="DIR", help="folder to copy them into (created; existing files are not overwritten)"
    )
    p.add_argument("--list", action="store_true", help="list what is shipped and stop")
    p.set_defaults(func=run)


def _shipped() -> Path:
    return Path(str(resources.files("escooter_rs") / "examples"))


def run(args: argparse.Namespace) -> int:
    src = _shipped()
    files = sorted(p.relative_to(src) for p in src.rglob("*") if p.is_file() and "__pycache__" not in p.parts)
    if args.list or args.out is None:
        for f in files:
            say(args, str(f))
        if args.out is None and not args.list:
            say(args, "(give --out DIR to copy them)")
        return 0
    out = Path(args.out)
    clashes = [f for f in files if (out / f).exists()]
    if clashes:
        raise ParameterError(
            f"{out / clashes[0]} exists: nothing you made is overwritten; choose another `out`",
            "out",
            str(out),
            "a new or empty folder",
        )
    for f in files:
        (out / f).parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(src / f, out / f)
    say(args, f"copied {len(files)} files to {out}")
    return 0
