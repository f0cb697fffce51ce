"""Progress reporting of long computations: a callable for the core, or a tqdm bar on a terminal."""

from __future__ import annotations

import sys
from collections.abc import Callable
from typing import Any

__all__ = ["progress_callback"]


def progress_callback(
    progress: bool | Callable[[int, int], None] | None, total: int, *, unit: str = "run", desc: str = "escooter"
) -> tuple[Callable[[int, int], None] | None, Any]:
    """A callable for the engine; a tqdm bar when asked (or on a terminal by default)."""
    if callable(progress):
        return progress, None
    if progress is None:
        progress = sys.stderr.isatty()
    if not progress:
        return None, None
    try:
        from tqdm import tqdm
    except ImportError:
        return None, None
    bar = tqdm(total=total, unit=unit, desc=desc, leave=False)

    def cb(done: int, _total: int) -> None:
        bar.update(done - bar.n)

    return cb, bar
