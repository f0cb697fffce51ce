"""What an engineer acts on, read off a diagnosis: fitted parameters in physical units beside the
baseline's, which of them trade off, each run's time base, and whether what is left is noise.

Plain functions of a :class:`~escooter_rs.diagnosis.result.Diagnosis`; ``Diagnosis.to_json`` and the
report use them.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from .._validate import mps_to_kmh
from .effects import BY_NAME
from .nrmse import rms_nrmse
from .numerics import numerics_level
from .params import BASELINE_FACTORS, physical, physical_value

#: The definition of the figure every table uses, said once.
NRMSE_DEFINITION = (
    "NRMSE (normalised root-mean-square error) of a run and channel: RMS of (recording - model - the channel's bias) "
    "over the RMS of the recording. 0 is a perfect fit; 1 is an error as large as the signal. An RMS NRMSE is the "
    "root mean square over runs and channels. The noise floor is the NRMSE a perfect model would still show: the "
    "noise (the quietest 0.1 s of the recording or of the residual) over the channel's RMS."
)


def _num(v: float, digits: int = 4) -> float | None:
    return round(float(v), digits) if v is not None and math.isfinite(v) else None


def parameters(d: Any) -> list[dict[str, Any]]:
    """The final model's fitted parameters in physical units beside the baseline's value and the change.

    Baseline factors become the quantities they scale (a tyre stiffness in kN/m, a rider mass in kg);
    an effect's parameters are the baseline's new physics (no baseline value). ``sigma`` is the
    Gauss-Newton 1-sigma in the same unit: optimistic (the residual samples are correlated, so the true
    uncertainty is larger, by about sqrt(10) for impact responses).
    """
    f = d.final
    model = d.case.model
    rows = []
    for name in f.params:
        if name in BASELINE_FACTORS or name == "rider_k":
            label, unit, scale, base = physical(model, name)
            val = physical_value(model, name, f.params)
            sig = f.sigma.get(name)
            sig_phys = val * sig / f.params[name] if sig is not None and f.params[name] else None
            rows.append(
                {
                    "name": name,
                    "what": label,
                    "unit": unit,
                    "baseline": _num(base * scale),
                    "fitted": _num(val * scale),
                    "change_pct": _num(100 * (f.params[name] - 1), 2),
                    "sigma": _num(sig_phys * scale) if sig_phys is not None else None,
                    "effect": None,
                }
            )
    for e in d.effects:
        eff = BY_NAME.get(e)
        if eff is None:
            continue
        for q in eff.params:
            if q.name not in f.params:
                continue
            scale = 1e3 if q.unit == "m" else 1.0
            unit = "mm" if q.unit == "m" else (q.unit or "-")
            rows.append(
                {
                    "name": q.name,
                    "what": q.label or q.name,
                    "unit": unit,
                    "baseline": None,
                    "fitted": _num(f.params[q.name] * scale),
                    "change_pct": None,
                    "sigma": _num(f.sigma[q.name] * scale) if q.name in f.sigma else None,
                    "effect": e,
                }
            )
    return rows


def correlations(d: Any, min_abs: float) -> list[dict[str, Any]]:
    """Pairs of the final fit's parameters whose estimates trade off (|rho| >= ``min_abs``), strongest first."""
    c = d.final.corr
    out = []
    names = list(c)
    for i, a in enumerate(names):
        for b in names[i + 1 :]:
            rho = c[a].get(b)
            if rho is not None and abs(rho) >= min_abs:
                out.append({"a": a, "b": b, "rho": round(rho, 3)})
    return sorted(out, key=lambda x: -abs(x["rho"]))


def time_bases(d: Any) -> list[dict[str, Any]]:
    """Each run's fitted speed and start-time offset (FORMAT.md: x_f(t) = x_0 + v (t + tau)) beside the nominal
    speed."""
    held = set(d.validation.get("held_out_runs", []))
    out = []
    for r in d.case.runs:
        a = d.final.align[r.id]
        v = mps_to_kmh(a.speed_mps)
        out.append(
            {
                "run": r.id,
                "role": "held out" if r.id in held else "fit",
                "nominal_kmh": round(r.speed_kmh, 3),
                "fitted_kmh": round(v, 3),
                "speed_change_pct": round(100 * (v / r.speed_kmh - 1), 2),
                "tau_ms": round(1e3 * a.tau_s, 2),
            }
        )
    return out


def _rms_of(table: dict[str, dict[str, float]]) -> float | None:
    v = rms_nrmse(table)
    return round(v, 4) if math.isfinite(v) else None


def residual_check(d: Any) -> dict[str, Any]:
    """The final residual against the noise floor and the numerics level, with a verdict.

    Per run and channel the excess is sqrt(max(0, NRMSE^2 - floor^2)), the part that is not noise;
    ``verdict`` is ``noise`` (what is left is the noise), ``numerics`` (beyond the noise but at the
    level numerics leave against an exact truth) or ``above`` (well above both: something is still
    not explained, even where an effect was accepted).
    """
    rules = d.rules
    fin = d.final
    floor = d.noise_floor
    rows = []
    sq = []
    for r in d.case.runs:
        for c, v in fin.nrmse.get(r.id, {}).items():
            fl = floor.get(r.id, {}).get(c, 0.0)
            ex = math.sqrt(max(0.0, v * v - fl * fl))
            sq.append(ex * ex)
            row = {
                "run": r.id,
                "channel": c,
                "final_nrmse": round(v, 4),
                "noise_floor": round(fl, 4),
                "excess": round(ex, 4),
            }
            measured = getattr(d, "numerics_floor", {}).get(r.id, {}).get(c)
            if measured is not None:
                row["numerics_floor"] = round(measured, 4)
            rows.append(row)
    excess = math.sqrt(float(np.mean(sq))) if sq else 0.0
    noise = d.validation.get("noise_floor_rms_nrmse", 0.0)
    final_rms = fin.mean_nrmse()
    level = numerics_level(getattr(d, "numerics_floor", {}), rules)
    if final_rms <= rules.noise_ratio * noise and excess <= rules.explain_min_excess:
        verdict = "noise"
        text = (
            f"What is left (RMS NRMSE {final_rms:.3f}) is at the noise floor ({noise:.3f}): the model explains the "
            "recordings."
        )
    elif excess <= level:
        verdict = "numerics"
        text = (
            f"What is left (RMS NRMSE {final_rms:.3f}, {excess:.3f} beyond the noise floor of {noise:.3f}) is at the "
            f"level the simulation's numerics can leave against an exact truth (up to {level:.3g})."
        )
    else:
        verdict = "above"
        worst = sorted(rows, key=lambda x: -x["excess"])[:3]
        where = "; ".join(
            f"{w['run']} {w['channel']} {w['final_nrmse']:.3f} (floor {w['noise_floor']:.3f})" for w in worst
        )
        accepted = [e for e in d.effects if e != "unexplained"]
        lead = (
            f"The accepted effect{'s' if len(accepted) > 1 else ''} ({', '.join(accepted)}) still leave"
            if accepted
            else "The model still leaves"
        )
        text = (
            f"{lead} RMS NRMSE {final_rms:.3f}, {excess:.3f} beyond the noise floor of {noise:.3f} and above the "
            f"numerics level ({level:.3g}): part of the mismatch is not explained. Largest: "
            f"{where}."
        )
    return {
        "verdict": verdict,
        "final_rms_nrmse": round(final_rms, 4),
        "noise_floor_rms_nrmse": round(noise, 4),
        "excess_rms_nrmse": round(excess, 4),
        "numerics_level_nrmse": round(level, 4),
        "numerics_floor_measured_rms_nrmse": _rms_of(getattr(d, "numerics_floor", {})),
        "text": text,
        "per_channel": rows,
    }
