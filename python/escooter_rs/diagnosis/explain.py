"""Plain-language explanation of a diagnosis."""

from __future__ import annotations

from . import summary
from .numerics import numerics_level
from .result import MeasuredRoadDiagnosis


def explain(d: MeasuredRoadDiagnosis, library: dict) -> str:
    """The explanation of a diagnosis in plain language (``library``: effect name -> :class:`Effect`)."""
    rules = d.rules
    rec, fin = d.recalibrated.mean_nrmse(), d.final.mean_nrmse()
    parts = [
        f"Baseline RMS NRMSE {d.baseline.mean_nrmse():.3f}; recalibrating tyre stiffness/damping, rider mass and "
        f"pitch inertia (and each run's speed and time offset) brings it to {rec:.3f}."
    ]
    if d.located and "explained_share" in d.located[0]:
        top = d.located[0]
        parts.append(
            f"The accepted physics acts most on {top['run']} {top['channel']} during the {top['event']} "
            f"({top['t_start_s']:.2f}-{top['t_end_s']:.2f} s, dominant band "
            f"{top['band_hz'][0]:g}-{top['band_hz'][1]:g} Hz, peak {top['peak_hz']:g} Hz): without it the final model "
            f"would leave {top['window_share']:.0%} of its residual energy there."
        )
    elif d.located:
        top = d.located[0]
        parts.append(
            f"The largest remaining residual is on {top['run']} {top['channel']} during the {top['event']} "
            f"({top['t_start_s']:.2f}-{top['t_end_s']:.2f} s), {top['band_hz'][0]:g}-{top['band_hz'][1]:g} Hz (peak "
            f"{top['peak_hz']:g} Hz), {top['share_of_residual']:.0%} of the case's residual energy."
        )
    if d.effects == []:
        parts.append(
            "No library effect improves the fit enough: the recordings are explained by parameter values alone (no "
            "missing physics)."
        )
        top = max(d.candidates, key=lambda c: c.score, default=None)
        noise = d.validation.get("noise_floor_rms_nrmse", 0.0)
        if top is not None and top.score > rules.weak_candidate_score and rec > rules.noise_ratio * noise:
            level = numerics_level(getattr(d, "numerics_floor", {}), rules)
            parts.append(
                f"The residual left ({rec:.3f}) is above the sensor noise ({noise:.3f}) but at the level the model's "
                f"numerics can leave (below {level:.3g}); the best candidate, "
                f"{top.effect}, cut "
                f"the fit runs' RMS NRMSE by {top.score:.0%} without the held-out evidence to be named: if more runs "
                "are available, a weak effect of that kind may be worth testing."
            )
    elif d.effects == ["unexplained"] and d.time_local is not None and d.time_local.changed:
        parts.extend(describe_time_local(d))
    elif d.effects == ["unexplained"] and d.found:
        lib = (
            f" (the model also holds the library's {', '.join(d.library_in_model)}, which explains part of it)"
            if d.library_in_model
            else ""
        )
        parts.append(
            f"No effect of the library explains the whole residual{lib}; outside the library the search found, "
            "modelled and fitted:"
        )
        parts.extend(describe_found(d.found))
        check = summary.residual_check(d)
        if check["verdict"] == "above":
            parts.append(check["text"])
    elif d.effects == ["unexplained"]:
        parts.append(
            "No effect of the library explains it, yet it stays well above the sensor noise: some other physics is "
            "missing, and no term of the dictionary the search tried explained it either."
        )
        parts.extend(describe_unexplained(d.located[:3]))
    else:
        names = " + ".join(d.effects)
        parts.append(
            f"Adding {names} brings it to {fin:.3f}"
            + (
                f" (held-out run {d.validation['recalibrated_nrmse']:.3f} -> {d.validation['final_nrmse']:.3f})."
                if d.validation.get("held_out_runs")
                else "."
            )
        )
        for name in d.effects:
            e = library[name]
            c = next((c for c in d.candidates if c.effect == name and c.accepted), None)
            fitted = e.describe(c.params) if c is not None and c.params else ""
            parts.append(f"{name}: {e.physics}{f', fitted: {fitted}' if fitted else ''} (signature: {e.shows}).")
            if e.evidence is not None:
                ev = e.evidence(d.case, d.final.bias, rules)
                if ev.findings:
                    parts.append("Evidence: " + "; ".join(ev.findings) + (f" - {ev.summary}." if ev.summary else "."))
        check = summary.residual_check(d)
        if check["verdict"] == "above":
            parts.append(check["text"])
    return " ".join(parts)


#: What kind of physics leaves a residual in each band (first match on the band's lower edge, Hz).
_BAND_PHYSICS = [
    (
        40.0,
        "a structural resonance above the stem mode, sensor mounting compliance, or impact harshness the "
        "point-contact tyre misses",
    ),
    (
        12.0,
        "a sprung element at tens of Hz: a suspension fork or swing arm (an unsprung wheel on a spring), a frame or "
        "deck mode",
    ),
    (
        4.0,
        "a body mode: a suspension element under the frame, rider biomechanics beyond the 2-DOF model, or a tyre far "
        "off its law",
    ),
    (0.0, "slow motion: a speed that varied along the run, rider posture changes, or a road profile unlike the file"),
]
_CHANNEL_PHYSICS = {
    "front_hub_az": "at the front wheel (fork suspension, front tyre)",
    "rear_hub_az": "at the rear wheel (rear suspension, rear tyre)",
    "deck_az": "at the deck (rider, frame)",
    "handlebar_az": "at the handlebar (stem, hands, sensor mount)",
}


def describe_found(found: list[dict]) -> list[str]:
    """One sentence per found term: what, where, its law and its reading, and the fit without and with it."""
    out = []
    for f in found:
        reading = ", ".join(f"{k} {v}" for k, v in f["reading"].items())
        fit = f["fit"]
        out.append(
            f"{f['name'] or f['family']} at {f['where']} (depends on the {f['depends_on'].replace('_', ' ')}): "
            f"{f['meaning']}; law {f['law']}; {reading}; fit runs' RMS NRMSE {fit['fit_nrmse'][0]:.3f} -> "
            f"{fit['fit_nrmse'][1]:.3f}, held-out {fit['held_out_nrmse'][0]:.3f} -> {fit['held_out_nrmse'][1]:.3f}."
        )
    return out


def describe_unexplained(regions: list[dict]) -> list[str]:
    """One sentence per located region: where the unexplained residual is, and what could produce it."""
    out = []
    for g in regions:
        lo, hi = g["band_hz"]
        physics = next(text for edge, text in _BAND_PHYSICS if lo >= edge)
        out.append(
            f"{g['run']} {g['channel']}, {g['event']} {g['t_start_s']:.2f}-{g['t_end_s']:.2f} s, {lo:g}-{hi:g} Hz "
            f"(peak {g['peak_hz']:g} Hz), {g['share_of_residual']:.0%} of the residual energy: "
            f"{_CHANNEL_PHYSICS.get(g['channel'], '')} - consistent with {physics}."
        )
    return out


def describe_time_local(d: MeasuredRoadDiagnosis) -> list[str]:
    """The explanation of a residual local in time: which runs, where each part fits, when the change starts."""
    tl = d.time_local
    out = [
        "The residual is local in time: part of a run is fitted by the model and another part is not, so something "
        "changed during the run."
    ]
    for rid in tl.changed:
        r = tl.runs[rid]
        fits, other = (
            (f"before {r['before_s']:.2f} s", f"after {r['after_s']:.2f} s")
            if r["fitting_part"] == "before"
            else (f"after {r['after_s']:.2f} s", f"before {r['before_s']:.2f} s")
        )
        out.append(
            f"In {rid}, recalibrated on the part {fits} alone, the model fits it (local NRMSE "
            f"{r['fitting_part_nrmse']:.3f}) but leaves the part {other} at {r['other_part_nrmse']:.3f}; the residual "
            f"departs from the fit at about {r['change_s']:.2f} s (on an obstacle run, the change may have happened "
            "earlier, in the quiet stretch before the next obstacle shows it)."
        )
    accepted = [c.effect for c in d.candidates if c.accepted]
    tail = f" (the fit improvement of {', '.join(accepted)} does not remove it)" if accepted else ""
    out.append(
        "No effect of the library, all of them constant in time, nor a recalibration of the whole run, which only "
        f"finds a compromise between the parts, explains a change during a run{tail}: for example the rider's "
        "posture, a loosening part, or a change of the road surface unlike its file."
    )
    return out
