"""Cases whose runs are partly on measured roads and partly on roads nobody measured.

Each kind of run is diagnosed by the method that fits it: the measured runs by the time-domain
pipeline (diagnosis/select.py) as a case of their own, the unmeasured ones by the descriptor of
:mod:`.spectral.pipeline`. The answers are then combined (docs/diagnosis.md, "Mixed cases"):

* an effect either side names is in the answer, unless the other side fitted it too and it made
  that side's held-out run worse than the validation slack (it is then contradicted, and left out);
* an effect only one side can test (a sensor low-pass or a contact patch, which the descriptor
  cannot see; lift-off, which may happen only on one kind of road) stands on that side's evidence;
* with nothing named, the answer is ``unexplained`` if either side's residual is above its floors.

Both sides fit their own parameters (a joint fit of one parameter set to both descriptors is not
done): ``fit.*.params`` are the measured runs', ``fit.*.params_unmeasured`` the others'.
"""

from __future__ import annotations

import base64
import dataclasses
import html
import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from .case import Case
from .nrmse import rms
from .result import Diagnosis, MeasuredRoadDiagnosis
from .rules import DEFAULT_RULES, Rules
from .spectral.pipeline import SpectralDiagnosis, run_spectral_diagnosis
from .spectral.report import PAGE_STYLE


def diagnose_with_unmeasured(case: Case, rules: Rules = DEFAULT_RULES):
    """The diagnosis of a case with at least one unmeasured run: spectral alone, or mixed.

    ``rules``: the time-domain selection's for the measured runs of a mixed case, ``rules.spectral``
    the spectral method's.
    """
    if not any(r.measured for r in case.runs):
        return run_spectral_diagnosis(case, rules.spectral)
    from .select import run_diagnosis

    measured = dataclasses.replace(case, runs=[r for r in case.runs if r.measured])
    unmeasured = dataclasses.replace(case, runs=[r for r in case.runs if not r.measured], warnings=[])
    return MixedDiagnosis.combine(
        case, run_diagnosis(measured, rules=rules), run_spectral_diagnosis(unmeasured, rules.spectral)
    )


def _contradicted(effect: str, other: dict[str, Any], slack: float) -> bool:
    """The other side fitted ``effect`` and it made that side's held-out run worse than the slack allows."""
    ref = other["fit"]["validation"].get("recalibrated_nrmse")
    for c in other["candidates"]:
        if c["effect"] == effect and c.get("fitted") and c.get("validation_nrmse") is not None and ref is not None:
            return c["validation_nrmse"] > slack * ref
    return False


@dataclass(kw_only=True)
class MixedDiagnosis(Diagnosis):
    """A case of measured and unmeasured runs: each side's own diagnosis, and the answer combined from both.

    The shared fields hold the combined answer (``effects``, ``explanation``, both sides' candidates and
    located regions); the fits stay each side's (``measured``, ``unmeasured``), merged in ``to_json``.
    """

    measured: MeasuredRoadDiagnosis
    unmeasured: SpectralDiagnosis
    contradicted: list[str] = field(default_factory=list)
    """Effects one side named that made the other side's held-out run worse: left out of the answer."""

    @classmethod
    def combine(cls, case: Case, measured: MeasuredRoadDiagnosis, unmeasured: SpectralDiagnosis) -> MixedDiagnosis:
        jm, ju = measured.to_json(), unmeasured.to_json()
        slack = unmeasured.rules.validation_slack
        named_m = [e for e in jm["effects"] if e != "unexplained"]
        named_u = [e for e in ju["effects"] if e != "unexplained"]
        contradicted = sorted(
            {e for e in named_m if _contradicted(e, ju, slack)} | {e for e in named_u if _contradicted(e, jm, slack)}
        )
        names = [e for e in dict.fromkeys(named_m + named_u) if e not in contradicted]
        if not names and ("unexplained" in jm["effects"] or "unexplained" in ju["effects"]):
            names = ["unexplained"]
        parts = [
            f"This case mixes {len(measured.case.runs)} run(s) on measured roads, compared in the time domain, "
            f"and {len(unmeasured.case.runs)} on roads nobody measured, compared on what does not depend on the "
            "profile."
        ]
        parts.append(f"Measured runs: {', '.join(jm['effects']) or '[]'}. {jm['explanation']}")
        parts.append(f"Unmeasured runs: {', '.join(ju['effects']) or '[]'}. {ju['explanation']}")
        if contradicted:
            parts.append(
                f"Left out: {', '.join(contradicted)}, named by one kind of run but making the other kind's "
                "held-out run worse."
            )
        return cls(
            case=case,
            effects=names,
            explanation=" ".join(parts),
            located=measured.located[:3] + unmeasured.located[:3],
            candidates=measured.candidates + unmeasured.candidates,
            rules=measured.rules,
            found=measured.found,
            measured=measured,
            unmeasured=unmeasured,
            contradicted=contradicted,
        )

    def to_json(self) -> dict[str, Any]:
        jm, ju = self.measured.to_json(), self.unmeasured.to_json()

        def merged(stage: str) -> dict:
            a, b = jm["fit"][stage], ju["fit"][stage]
            nr = {**a["nrmse"], **b["nrmse"]}
            return {
                "nrmse": nr,
                "rms_nrmse": round(rms([v for ch in nr.values() for v in ch.values()]), 4),
                "params": a["params"],
                "sigma": a["sigma"],
                "params_unmeasured": b["params"],
                "sigma_unmeasured": b["sigma"],
                "bias": a["bias"],
                "bias_unmeasured": b["bias"],
                "time_base": {**a["time_base"], **b["time_base"]},
            }

        va, vb = jm["fit"]["validation"], ju["fit"]["validation"]
        held = va["held_out_runs"] + vb["held_out_runs"]
        validation = {
            "held_out_runs": held,
            "nrmse": {k: {**va["nrmse"][k], **vb["nrmse"][k]} for k in ("recalibrated", "final")},
            "recalibrated_nrmse": round(
                rms(
                    [
                        v
                        for ch in {**va["nrmse"]["recalibrated"], **vb["nrmse"]["recalibrated"]}.values()
                        for v in ch.values()
                    ]
                ),
                4,
            ),
            "final_nrmse": round(
                rms([v for ch in {**va["nrmse"]["final"], **vb["nrmse"]["final"]}.values() for v in ch.values()]), 4
            ),
            "rule": (
                "measured runs in the time domain, unmeasured runs on the leave-one-channel-out descriptor; the "
                "answer is the union of the effects either side names, less any the other side fitted and found to "
                f"make its held-out run worse (> {self.unmeasured.rules.validation_slack} x its recalibrated baseline)"
            ),
            "measured": va,
            "unmeasured": vb,
            "noise_floor_rms_nrmse": round(rms([va["noise_floor_rms_nrmse"], vb["noise_floor_rms_nrmse"]]), 4),
        }
        return {
            "case": self.case.name,
            "effects": self.effects,
            "located": [dict(g, method="time domain") for g in jm["located"][:3]]
            + [dict(g, method="spectral") for g in ju["located"][:3]],
            "fit": {
                "baseline": merged("baseline"),
                "recalibrated": merged("recalibrated"),
                "final": merged("final"),
                "validation": validation,
            },
            "candidates": [dict(c, method="time domain") for c in jm["candidates"]]
            + [dict(c, method="spectral") for c in ju["candidates"]],
            "selection": {"time_domain": jm["selection"], "spectral": ju["selection"]},
            "noise_floor_nrmse": {**jm["noise_floor_nrmse"], **ju["noise_floor_nrmse"]},
            "explanation": self.explanation,
            "warnings": jm["warnings"] + ju["warnings"],
            "timings_s": {
                k: round(jm["timings_s"].get(k, 0.0) + ju["timings_s"].get(k, 0.0), 2)
                for k in set(jm["timings_s"]) | set(ju["timings_s"])
            },
            "method": "mixed: measured runs in the time domain, unmeasured runs on the profile-independent descriptor",
            "contradicted": self.contradicted,
            "not_identifiable": ju["not_identifiable"],
            "found": jm.get("found", []),
            "road_level": ju["road_level"],
            "nonlinearity": ju["nonlinearity"],
            "by_method": {
                "time_domain": {"effects": jm["effects"], "runs": [r.id for r in self.measured.case.runs]},
                "spectral": {"effects": ju["effects"], "runs": [r.id for r in self.unmeasured.case.runs]},
            },
        }


def write_mixed_report(d: MixedDiagnosis, out_dir) -> dict:
    """Each side's report in ``measured/`` and ``unmeasured/``, and the combined diagnosis.json and page."""
    from .report import write_measured_report
    from .spectral.report import write_spectral_report

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    pm = write_measured_report(d.measured, out / "measured")
    pu = write_spectral_report(d.unmeasured, out / "unmeasured")
    j = d.to_json()
    (out / "diagnosis.json").write_text(json.dumps(j, indent=1, default=float))
    imgs = "".join(
        f'<figure><img alt="{html.escape(p.name)}" '
        f'src="data:image/png;base64,{base64.b64encode(p.read_bytes()).decode()}">'
        f"<figcaption>{html.escape(sub)}/{html.escape(p.name)}</figcaption></figure>"
        for sub, paths in (("measured", pm), ("unmeasured", pu))
        for k, p in paths.items()
        if str(p).endswith(".png")
    )
    rows = "".join(
        f"<tr><td>{html.escape(r)}</td><td>{html.escape(c)}</td><td>{v}</td><td>{j['fit']['final']['nrmse'][r][c]}</td></tr>"
        for r, ch in j["fit"]["recalibrated"]["nrmse"].items()
        for c, v in ch.items()
    )
    effects = html.escape(", ".join(d.effects) or "none (recalibration only)")
    name = html.escape(d.case.name)
    page = f"""<!DOCTYPE html><html><head><meta charset="utf-8"><title>Diagnosis {name}</title>
<style>{PAGE_STYLE}</style></head><body>
<h1>Diagnosis of case {name} (measured and unmeasured runs)</h1>
<p><b>Effects:</b> {effects}</p><p>{html.escape(d.explanation)}</p>
<p>Per kind of run: <a href="measured/report.html">measured runs (time domain)</a>, \
<a href="unmeasured/report.html">unmeasured runs (spectral)</a>.</p>
<h2>NRMSE per run and channel (time-domain NRMSE for measured runs, leave-one-channel-out for unmeasured ones)</h2>
<table><tr><th>run</th><th>channel</th><th>recalibrated</th><th>final</th></tr>{rows}</table>
<h2>Plots</h2>{imgs}</body></html>"""
    (out / "report.html").write_text(page)
    return {"json": out / "diagnosis.json", "html": out / "report.html"}


__all__ = ["diagnose_with_unmeasured", "MixedDiagnosis", "write_mixed_report"]
