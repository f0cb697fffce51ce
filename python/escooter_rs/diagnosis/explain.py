"""Plain-language explanation of a diagnosis."""

from __future__ import annotations

from .result import Diagnosis


def explain(d: Diagnosis, library: dict) -> str:
    """The explanation of a diagnosis in plain language (``library``: effect name -> :class:`Effect`)."""
    rules = d.rules
    rec, fin = d.recalibrated.mean_nrmse(), d.final.mean_nrmse()
    parts = [f"Baseline RMS NRMSE {d.baseline.mean_nrmse():.3f}; recalibrating tyre stiffness/damping, rider mass and pitch inertia (and each run's speed and time offset) brings it to {rec:.3f}."]
    if d.located:
        top = d.located[0]
        parts.append(f"The largest remaining residual is on {top['run']} {top['channel']} during the {top['event']} "
                     f"({top['t_start_s']:.2f}-{top['t_end_s']:.2f} s), {top['band_hz'][0]:g}-{top['band_hz'][1]:g} Hz (peak {top['peak_hz']:g} Hz), "
                     f"{top['share_of_residual']:.0%} of the case's residual energy.")
    if d.effects == []:
        parts.append("No library effect improves the fit enough: the recordings are explained by parameter values alone (no missing physics).")
        top = max(d.candidates, key=lambda c: c.score, default=None)
        noise = d.validation.get("noise_floor_rms_nrmse", 0.0)
        if top is not None and top.score > rules.weak_candidate_score and rec > rules.noise_ratio * noise:
            parts.append(f"The residual left ({rec:.3f}) is above the sensor noise ({noise:.3f}) but at the level the model's numerics can leave "
                         f"(below {rules.numerics_floor_nrmse:g}); the best candidate, {top.effect}, cut the fit runs' RMS NRMSE by {top.score:.0%} "
                         "without the held-out evidence to be named: if more runs are available, a weak effect of that kind may be worth testing.")
    elif d.effects == ["unexplained"]:
        parts.append("No effect of the library explains it, yet it stays well above the sensor noise: some other physics is missing.")
        parts.extend(describe_unexplained(d.located[:3]))
    else:
        for name in d.effects:
            e = library[name]
            parts.append(f"Adding {name} ({e.physics}; signature: {e.shows}) brings it to {fin:.3f}.")
            if e.evidence is not None:
                ev = e.evidence(d.case, d.final.bias, rules)
                if ev.findings:
                    parts.append("Evidence: " + "; ".join(ev.findings) + (f" - {ev.summary}." if ev.summary else "."))
    return " ".join(parts)


#: What kind of physics leaves a residual in each band (first match on the band's lower edge, Hz).
_BAND_PHYSICS = [
    (40.0, "a structural resonance above the stem mode, sensor mounting compliance, or impact harshness the point-contact tyre misses"),
    (12.0, "a sprung element at tens of Hz: a suspension fork or swing arm (an unsprung wheel on a spring), a frame or deck mode"),
    (4.0, "a body mode: a suspension element under the frame, rider biomechanics beyond the 2-DOF model, or a tyre far off its law"),
    (0.0, "slow motion: a speed that varied along the run, rider posture changes, or a road profile unlike the file"),
]
_CHANNEL_PHYSICS = {
    "front_hub_az": "at the front wheel (fork suspension, front tyre)",
    "rear_hub_az": "at the rear wheel (rear suspension, rear tyre)",
    "deck_az": "at the deck (rider, frame)",
    "handlebar_az": "at the handlebar (stem, hands, sensor mount)",
}


def describe_unexplained(regions: list[dict]) -> list[str]:
    """One sentence per located region: where the unexplained residual is, and what could produce it."""
    out = []
    for g in regions:
        lo, hi = g["band_hz"]
        physics = next(text for edge, text in _BAND_PHYSICS if lo >= edge)
        out.append(f"{g['run']} {g['channel']}, {g['event']} {g['t_start_s']:.2f}-{g['t_end_s']:.2f} s, {lo:g}-{hi:g} Hz (peak {g['peak_hz']:g} Hz), "
                   f"{g['share_of_residual']:.0%} of the residual energy: {_CHANNEL_PHYSICS.get(g['channel'], '')} - consistent with {physics}.")
    return out
