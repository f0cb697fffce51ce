"""The tests' floor plan (docs/architecture.md, "Tests"): every test file sits in a tier folder, and
the oracles are reached as the package ``reference`` through pytest's ``pythonpath``, never by
editing ``sys.path``."""

from __future__ import annotations

import re

from reference.paths import TESTS, TIERS, tier_of

SYS_PATH_EDIT = re.compile(r"\bsys\.path\.(insert|append)\(")
SLOW_MARK = re.compile(r"\bpytest\.mark\.slow\b")


def _test_files() -> list:
    return sorted(p for p in TESTS.rglob("test_*.py") if "reference" not in p.relative_to(TESTS).parts)


def test_every_test_file_is_in_a_tier_folder() -> None:
    outside = [str(p.relative_to(TESTS)) for p in _test_files() if tier_of(p) is None]
    assert not outside, (
        f"move these into tests/unit/<area>/ or tests/validation/ (tiers: {', '.join(TIERS)}): {outside}"
    )


def test_the_unit_and_validation_tiers_hold_tests() -> None:
    tiers = {tier_of(p) for p in _test_files()}
    assert {"unit", "validation"} <= tiers, tiers


def test_no_test_or_oracle_edits_sys_path() -> None:
    offenders = [str(p.relative_to(TESTS)) for p in sorted(TESTS.rglob("*.py")) if SYS_PATH_EDIT.search(p.read_text())]
    assert not offenders, (
        f"import the oracles as `from reference.<module> import ...` (pyproject's pythonpath): {offenders}"
    )


def test_no_unit_test_is_marked_slow() -> None:
    slow = [
        str(p.relative_to(TESTS)) for p in _test_files() if tier_of(p) == "unit" and SLOW_MARK.search(p.read_text())
    ]
    assert not slow, f"a slow test belongs in tests/validation/: {slow}"
