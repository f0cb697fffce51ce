"""Plain-language explanation of an unmeasured-road diagnosis."""

from __future__ import annotations

from typing import Any

from ..explain import describe_unexplained
from ..rules import SpectralRules
from .identifiability import EVIDENCE, FITTED

#: Above the road's band, a power this many times the noise level is called harmonics (linear runs: 1-2).
HARMONIC_SIGN = 5.0
#: A located pair this coherent (Welch, 5 s segments) is linearly related.
LINEAR_COHERENCE = 0.95


def explain_spectral(d: Any, library: dict, rules: SpectralRules, floor_level: float, residual_left: bool) -> str:
    used = d.used or None
    rec, fin = d.recalibrated.mean_nrmse(used), d.final.mean_nrmse(used)
    noise = d.validation.get("noise_floor_rms_nrmse", 0.0)
    parts = [
        "The runs are on roads nobody measured, so the recordings are compared where the profile does not matter: "
        "each channel is predicted from the other channels through the model's transfer-function ratios (the road's "
        "level and spectrum cancel), and the leave-one-channel-out NRMSE replaces the time-domain one. Baseline RMS "
        f"NRMSE {d.baseline.mean_nrmse(used):.3f}; recalibrating tyre stiffness/damping, rider mass and pitch inertia "
        f"(and each run's speed, which the wheelbase delay between the wheels reveals) brings it to {rec:.3f} (noise "
        f"floor {noise:.3f})."
    ]
    skipped = [r.id for r in d.case.runs if d.used and r.id not in d.used]
    if skipped:
        parts.append(
            f"Not compared: {', '.join(skipped)} - a tyre unloads there so often that the linear descriptor cannot "
            "judge the run (whatever contact the baseline assumes); it is reported but takes no part in the fits."
        )
    if d.located:
        g = d.located[0]
        coh = f", coherence {g['coherence']:.2f}" if "coherence" in g else ""
        parts.append(
            f"The largest remaining residual is on {g['run']} {g['channel']} against {g['channel_pair'][1]}, "
            f"{g['band_hz'][0]:g}-{g['band_hz'][1]:g} Hz (peak {g['peak_hz']:g} Hz), {g['share_of_residual']:.0%} of "
            f"the case's residual energy (recorded / predicted {g['tf_ratio']:.2f}{coh})."
        )
    for name in d.effects:
        c = next((c for c in d.candidates if c.effect == name), None)
        if c is not None and c.status == EVIDENCE:
            ev = "; ".join(
                f"{r} {k} tyre {s * 1000:.0f} ms"
                for r, v in c.evidence["unloaded_s"].items()
                for k, s in v.items()
                if s >= 0.005
            )
            parts.append(
                f"{name}: the tyre forces the recordings imply (Newton's law on the measured accelerations "
                f"through the model) fall below {rules.tension_share_of_load:g} x the static load: {ev} - "
                f"{library[name].physics}, which the baseline never allows. A linear descriptor cannot fit this; the "
                "residual it leaves is the non-linearity."
            )
        elif name in library:
            e = library[name]
            fitted = e.describe(c.params if c else {})
            note = f"; {e.descriptor_note}" if e.descriptor_note else ""
            parts.append(
                f"Adding {name} ({e.physics}; {fitted}{note}) brings it to {fin:.3f}"
                + (
                    f"; held-out run {d.validation['recalibrated_nrmse']:.3f} -> {d.validation['final_nrmse']:.3f}."
                    if d.validation.get("held_out_runs")
                    else "."
                )
            )
        elif name == "unexplained":
            parts.append(
                "No effect of the library that these runs can test explains it, yet it stays well above the noise "
                "floor: some other physics is missing, or something non-linear the linear descriptor cannot fit."
            )
            harm = max(
                (
                    (float(x), S.run_id)
                    for S in d.spectra.values()
                    if S.harmonic_ratio is not None
                    for x in S.harmonic_ratio
                ),
                default=(0.0, ""),
            )
            if harm[0] >= HARMONIC_SIGN:
                parts.append(
                    f"The recordings carry energy above the road's band ({harm[1]}: {harm[0]:.0f} x the noise level "
                    "there), where a linear response has none: harmonics, the mark of a non-linearity (a tyre that "
                    "hardens or leaves the road, play, friction)."
                )
            elif d.located and d.located[0].get("coherence", 0.0) >= LINEAR_COHERENCE:
                parts.append(
                    f"The channels stay coherent ({d.located[0]['coherence']:.2f} in the top region) and carry no "
                    "harmonics above the road's band: the missing physics is linear - a transfer path or element the "
                    "model lacks - not a non-linearity."
                )
            parts.extend(describe_unexplained(d.located[:3]))
    if not d.effects:
        parts.append(
            "No effect the descriptor can test improves the fit enough: the channel ratios are explained by "
            "parameter values alone."
        )
        top = max((c for c in d.candidates if c.status == FITTED and c.round == 1), key=lambda c: c.score, default=None)
        if top is not None and top.score > 0.1 and rec > noise * rules.floor_ratio:
            parts.append(
                f"The best candidate, {top.effect}, cut the fit runs' RMS NRMSE by {top.score:.0%} without the "
                "evidence to be named."
            )
    blind = [i for i in d.identifiability if i.status not in (FITTED, EVIDENCE)]
    if blind:
        parts.append(
            "Not testable on these runs (the answer cannot rule them in or out): "
            + "; ".join(f"{i.effect} - {i.reason}" for i in blind)
            + "."
        )
    return " ".join(parts)
