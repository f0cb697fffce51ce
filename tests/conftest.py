"""Shared pytest configuration: hypothesis profiles, paths, the test tiers and the Dask cluster fixture.

Tiers are folders (docs/architecture.md, "Tests"): every test under ``tests/unit/`` gets the
``unit`` marker, every test under ``tests/validation/`` the ``validation`` marker (and the longer
per-test timeout below), every test under ``tests/benchmark/`` the ``benchmark`` marker. A test file
anywhere else is refused by ``tests/unit/project/test_layout.py``.
"""

from __future__ import annotations

import os

import pytest
from hypothesis import HealthCheck, settings

# Re-exported for tests that import them from here; their home is reference/paths.py.
from reference.paths import PACKAGED_CASES, ROOT, SHARED, TESTS, TIERS, shared_or_packaged, tier_of  # noqa: F401

settings.register_profile(
    "ci", derandomize=True, deadline=None, max_examples=60, suppress_health_check=[HealthCheck.too_slow]
)
settings.register_profile("dev", deadline=None, max_examples=30)
settings.load_profile("ci" if os.environ.get("CI") else "dev")

#: Per-test limit of a validation or benchmark test (a whole diagnosis suite, a wheel build on a
#: loaded machine); a unit test has pyproject's ``timeout``. A test may set its own with
#: ``@pytest.mark.timeout(seconds)``.
LONG_TIMEOUT_S = 3600


@pytest.fixture(scope="module")
def dask_cluster():
    """A 2-worker Dask LocalCluster (processes on loopback, no dashboard), one per test module; skips without
    the dask extra."""
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1", dashboard_address=None, silence_logs=50
    ) as c:
        yield c


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    for item in items:
        tier = tier_of(item.path)
        if tier is None:
            continue
        item.add_marker(getattr(pytest.mark, tier))
        if tier != "unit" and item.get_closest_marker("timeout") is None:
            item.add_marker(pytest.mark.timeout(LONG_TIMEOUT_S))


def pytest_terminal_summary(terminalreporter, exitstatus: int, config: pytest.Config) -> None:
    """One line per tier: how many of its tests passed, failed or were skipped, and their time."""
    counts: dict[str, dict[str, int]] = {}
    seconds: dict[str, float] = {}
    for outcome in ("passed", "failed", "error", "skipped", "xfailed", "xpassed"):
        for report in terminalreporter.stats.get(outcome, []):
            keywords = getattr(report, "keywords", {})
            tier = next((t for t in TIERS if t in keywords), "outside the tiers")
            counts.setdefault(tier, {}).setdefault(outcome, 0)
            counts[tier][outcome] += 1
            seconds[tier] = seconds.get(tier, 0.0) + getattr(report, "duration", 0.0)
    if not counts:
        return
    terminalreporter.section("tiers")
    for tier in sorted(counts, key=lambda t: TIERS.index(t) if t in TIERS else len(TIERS)):
        parts = ", ".join(f"{n} {outcome}" for outcome, n in counts[tier].items())
        terminalreporter.write_line(f"{tier}: {parts} ({seconds[tier]:.1f} s of test time)")
