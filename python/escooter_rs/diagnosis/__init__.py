"""Mismatch diagnosis (docs/diagnosis.md): align, recalibrate, locate, hypothesise, select, report.

>>> d = diagnose("case_dir")          # doctest: +SKIP
>>> d.effects, d.to_json()["fit"]["final"]["rms_nrmse"]   # doctest: +SKIP
"""

from __future__ import annotations

from pathlib import Path

from .._blas import single_threaded_blas
from .case import Case, Run, load_case
from .result import Candidate, Diagnosis, MeasuredRoadDiagnosis
from .rules import DEFAULT_RULES, Rules
from .select import run_diagnosis

__all__ = [
    "diagnose",
    "run_diagnosis",
    "load_case",
    "Case",
    "Run",
    "Diagnosis",
    "MeasuredRoadDiagnosis",
    "Candidate",
    "Rules",
    "DEFAULT_RULES",
    "write_report",
]


def diagnose(case_dir: str | Path, rules: Rules = DEFAULT_RULES) -> Diagnosis:
    """Diagnose a case folder (FORMAT.md): returns a :class:`Diagnosis` (``.effects``, ``.to_json()``).

    ``rules``: the selection's thresholds and budgets (:class:`Rules`; the defaults are documented there).
    Runs on roads nobody measured (no road file) are diagnosed on what does not depend on the
    profile (:mod:`.spectral`, its thresholds the section ``rules.spectral``; docs/diagnosis.md "Roads
    nobody measured"); a case mixing both kinds combines the two methods' evidence. Every result is a
    :class:`Diagnosis` (``MeasuredRoadDiagnosis``, ``spectral.SpectralDiagnosis``, ``mixed.MixedDiagnosis``):
    ``.effects`` and ``.to_json()`` with the shared keys written in one place; :func:`write_report` writes its report.
    """
    case = load_case(case_dir)
    if all(r.measured for r in case.runs):
        return run_diagnosis(case, rules=rules)  # keeps numpy's BLAS to one thread itself
    from .mixed import diagnose_with_unmeasured

    # The spectral fits as well (a mixed case's measured runs go through run_diagnosis, which sets the same limit).
    with single_threaded_blas():
        return diagnose_with_unmeasured(case, rules)


def write_report(d: Diagnosis, out_dir: str | Path) -> dict[str, Path]:
    """diagnosis.json, report.html and the PNG plots of any diagnosis in ``out_dir``: ``{"json": ..., "html": ...}``.

    Each method's report is its own module (imported here, so that the results stay plain data below the reports).
    """
    from .mixed import MixedDiagnosis, write_mixed_report
    from .spectral.pipeline import SpectralDiagnosis

    if isinstance(d, MixedDiagnosis):
        return write_mixed_report(d, out_dir)
    if isinstance(d, SpectralDiagnosis):
        from .spectral.report import write_spectral_report

        return write_spectral_report(d, out_dir)
    from .report import write_measured_report

    return write_measured_report(d, out_dir)
