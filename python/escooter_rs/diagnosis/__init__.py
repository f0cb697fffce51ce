"""Mismatch diagnosis (issue 7): align, recalibrate, locate, hypothesise, select, report.

>>> d = diagnose("case_dir")          # doctest: +SKIP
>>> d.effects, d.to_json()["fit"]["final"]["rms_nrmse"]   # doctest: +SKIP
"""

from __future__ import annotations

from pathlib import Path

from .case import Case, Run, load_case
from .select import Candidate, Diagnosis, run_diagnosis

__all__ = ["diagnose", "load_case", "Case", "Run", "Diagnosis", "Candidate"]


def diagnose(case_dir: str | Path) -> Diagnosis:
    """Diagnose a case folder (FORMAT.md): returns a :class:`Diagnosis` (``.effects``, ``.to_json()``).

    Runs on roads nobody measured (no road file) are diagnosed on what does not depend on the
    profile (:mod:`.spectral`, docs/diagnosis.md "Roads nobody measured"); a case mixing both kinds
    combines the two methods' evidence. Either result has ``.effects`` and ``.to_json()`` with the
    same keys, and ``.write_report(out_dir)``.
    """
    case = load_case(case_dir)
    if all(r.measured for r in case.runs):
        return run_diagnosis(case)
    from .spectral.mixed import diagnose_with_unmeasured

    return diagnose_with_unmeasured(case)  # type: ignore[return-value]
