"""Mismatch diagnosis (docs/diagnosis.md): align, recalibrate, locate, hypothesise, select, report.

>>> d = diagnose("case_dir")          # doctest: +SKIP
>>> d.effects, d.to_json()["fit"]["final"]["rms_nrmse"]   # doctest: +SKIP
"""

from __future__ import annotations

from pathlib import Path

from .._blas import single_threaded_blas
from .case import Case, Run, load_case
from .result import Candidate, Diagnosis
from .rules import DEFAULT_RULES, Rules
from .select import run_diagnosis

__all__ = ["diagnose", "run_diagnosis", "load_case", "Case", "Run", "Diagnosis", "Candidate", "Rules", "DEFAULT_RULES"]


def diagnose(case_dir: str | Path, rules: Rules = DEFAULT_RULES) -> Diagnosis:
    """Diagnose a case folder (FORMAT.md): returns a :class:`Diagnosis` (``.effects``, ``.to_json()``).

    ``rules``: the selection's thresholds and budgets (:class:`Rules`; the defaults are documented there).
    Runs on roads nobody measured (no road file) are diagnosed on what does not depend on the
    profile (:mod:`.spectral`, its thresholds the section ``rules.spectral``; docs/diagnosis.md "Roads
    nobody measured"); a case mixing both kinds combines the two methods' evidence. Either result has
    ``.effects``, ``.to_json()`` with the same keys, and a report writer.
    """
    case = load_case(case_dir)
    if all(r.measured for r in case.runs):
        return run_diagnosis(case, rules=rules)  # keeps numpy's BLAS to one thread itself
    from .mixed import diagnose_with_unmeasured

    # The spectral fits as well (a mixed case's measured runs go through run_diagnosis, which sets the same limit).
    with single_threaded_blas():
        return diagnose_with_unmeasured(case, rules)  # type: ignore[return-value]
