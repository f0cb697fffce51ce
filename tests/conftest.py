"""Shared pytest configuration: hypothesis profiles and paths."""

from __future__ import annotations

import os
from pathlib import Path

from hypothesis import HealthCheck, settings

settings.register_profile("ci", derandomize=True, deadline=None, max_examples=60, suppress_health_check=[HealthCheck.too_slow])
settings.register_profile("dev", deadline=None, max_examples=30)
settings.load_profile("ci" if os.environ.get("CI") else "dev")

ROOT = Path(__file__).resolve().parent.parent
# The shared folder sits next to the main checkout (/work/shared beside /work/main); a worktree at
# /work/wt/<name> finds it one level further up. ESCOOTER_SHARED names it explicitly.
_CANDIDATES = [Path(os.environ["ESCOOTER_SHARED"])] if os.environ.get("ESCOOTER_SHARED") else []
SHARED = next((p for p in _CANDIDATES + [ROOT.parent / "shared", ROOT.parent.parent / "shared"] if p.is_dir()), ROOT.parent / "shared")
#: The example cases the package ships (python/escooter_rs/examples/cases, written by the project's own
#: truth simulator): tests that read a case use them when the shared examples are absent, so that a clean
#: clone skips nothing.
PACKAGED_CASES = ROOT / "python" / "escooter_rs" / "examples" / "cases"


def shared_or_packaged(shared_case: str, packaged_case: str) -> Path:
    """The shared example case ``shared_case`` when present, else the packaged ``packaged_case``."""
    shared = SHARED / "recordings" / "examples" / shared_case
    return shared if shared.is_dir() else PACKAGED_CASES / packaged_case
