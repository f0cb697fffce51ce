"""Mismatch diagnosis (issue 7): align, recalibrate, locate, hypothesise, select, report.

>>> d = diagnose("case_dir")          # doctest: +SKIP
>>> d.effects, d.to_json()["fit"]["final"]["rms_nrmse"]   # doctest: +SKIP
"""

from __future__ import annotations

from pathlib import Path

from .case import Case, Run, load_case
from .result import Candidate, Diagnosis
from .rules import DEFAULT_RULES, Rules
from .select import run_diagnosis

__all__ = ["diagnose", "run_diagnosis", "load_case", "Case", "Run", "Diagnosis", "Candidate", "Rules", "DEFAULT_RULES"]


def diagnose(case_dir: str | Path, rules: Rules = DEFAULT_RULES) -> Diagnosis:
    """Diagnose a case folder (FORMAT.md): returns a :class:`Diagnosis` (``.effects``, ``.to_json()``).

    ``rules``: the selection's thresholds and budgets (:class:`Rules`; the defaults are documented there).
    """
    return run_diagnosis(load_case(case_dir), rules=rules)
