"""Where the tests find the project, its example data and the test tiers (one place for each rule).

Imported by the tests as ``reference.paths`` (pytest's ``pythonpath``) and by the scripts of this
package run as ``python -m tests.reference.<script>``.
"""

from __future__ import annotations

import os
from pathlib import Path

#: The tests folder and the project root.
TESTS = Path(__file__).resolve().parent.parent
ROOT = TESTS.parent
# The shared folder sits next to the main checkout (/work/shared beside /work/main); a worktree at
# /work/wt/<name> finds it one level further up. ESCOOTER_SHARED names it explicitly.
_CANDIDATES = [Path(os.environ["ESCOOTER_SHARED"])] if os.environ.get("ESCOOTER_SHARED") else []
SHARED = next(
    (p for p in _CANDIDATES + [ROOT.parent / "shared", ROOT.parent.parent / "shared"] if p.is_dir()),
    ROOT.parent / "shared",
)
#: The example cases the package ships (python/escooter_rs/examples/cases, written by the project's own
#: truth simulator): tests that read a case use them when the shared examples are absent, so that a clean
#: clone skips nothing.
PACKAGED_CASES = ROOT / "python" / "escooter_rs" / "examples" / "cases"


def shared_or_packaged(shared_case: str, packaged_case: str) -> Path:
    """The shared example case ``shared_case`` when present, else the packaged ``packaged_case``."""
    shared = SHARED / "recordings" / "examples" / shared_case
    return shared if shared.is_dir() else PACKAGED_CASES / packaged_case


#: The tiers, each a folder of tests/ and the marker its tests get.
TIERS = ("unit", "validation", "benchmark")


def tier_of(path: Path) -> str | None:
    """The tier a test file belongs to (its first folder under tests/), or None outside the tiers."""
    try:
        first = Path(path).resolve().relative_to(TESTS).parts[0]
    except (ValueError, IndexError):
        return None
    return first if first in TIERS else None
