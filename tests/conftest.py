"""Shared pytest configuration: hypothesis profiles and paths."""

from __future__ import annotations

import os
from pathlib import Path

from hypothesis import HealthCheck, settings

settings.register_profile("ci", derandomize=True, deadline=None, max_examples=60, suppress_health_check=[HealthCheck.too_slow])
settings.register_profile("dev", deadline=None, max_examples=30)
settings.load_profile("ci" if os.environ.get("CI") else "dev")

ROOT = Path(__file__).resolve().parent.parent
# The shared folder (recordings/examples): beside the checkout, or where ESCOOTER_SHARED says (a worktree elsewhere).
SHARED = Path(os.environ.get("ESCOOTER_SHARED", ROOT.parent / "shared"))
