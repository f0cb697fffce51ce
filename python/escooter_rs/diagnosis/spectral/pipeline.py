"""The diagnosis of runs on roads nobody measured: recalibrate, locate, hypothesise, select.

Everything is done on the profile-independent descriptor (:mod:`.descriptors`): the
leave-one-channel-out NRMSE of each run and channel replaces the time-domain NRMSE, and the
selection rule is the time-domain one (docs/diagnosis.md, section 5) with its thresholds in
:class:`.rules.SpectralRules`. Effects the descriptor cannot see are reported as such
(:mod:`.identifiability`) instead of being guessed; lift-off is tested on the tyre forces the
recordings imply (:mod:`.nonlinear`).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..._validate import mps_to_kmh
from ..case import Case
from ..effects import BY_NAME, LIBRARY, Effect
from ..params import baseline_params
from ..result import Diagnosis, fit_json, rms_nrmse, round_nrmse
from ..rules import DEFAULT_RULES, SpectralRules
from ..selection import SelectedModel, forward_selection
from .descriptors import RunSpectra, prepare
from .fit import Problem, SpectralFit, fit_from_starts, validate
from .identifiability import EVIDENCE, FITTED, Identifiability, identifiability
from .locate import locate_spectral
from .method import SpectralMethod
from .nonlinear import TireForces, implied_tire_forces, unloading_mask
from .road_level import RoadLevel, road_level

METHOD = "spectral: leave-one-channel-out transmissibility residual (roads not measured)"


#: What the report says of the outside-physics search on roads nobody measured.
FOUND_SEARCH_NOT_RUN = (
    "not run: the dictionary of outside-physics terms is searched on measured roads only (its terms are "
    "fitted against the recorded time histories); an unexplained residual here is located by channel and band"
)


@dataclass(kw_only=True)
class SpectralDiagnosis(Diagnosis):
    """The diagnosis of a case whose runs are all unmeasured: the shared :class:`~..result.Diagnosis` keys, its
    fits on the descriptor, and what only this method has (identifiability, implied tyre forces, road levels)."""

    identifiability: list[Identifiability] = field(default_factory=list)
    tire_forces: dict[str, TireForces] = field(default_factory=dict)
    road_levels: dict[str, RoadLevel] = field(default_factory=dict)
    spectra: dict[str, RunSpectra] = field(repr=False, default_factory=dict)
    final_effects: list[Effect] = field(repr=False, default_factory=list)
    used: list[str] = field(default_factory=list)
    """Runs the descriptor can judge (the others' tyres unload too often); fits, floors and selection use these."""
    method: str = METHOD
    rules: SpectralRules = DEFAULT_RULES.spectral

    def fit_json(self, f: SpectralFit) -> dict[str, Any]:
        bias: dict[str, list[float]] = {}
        for S in self.spectra.values():
            for c, b in zip(S.channels, S.bias):
                bias.setdefault(c, []).append(float(b))
        time_base = {r: {"speed_kmh": round(mps_to_kmh(v), 4), "tau_s": None} for r, v in f.speeds.items()}
        return fit_json(
            f,
            time_base,
            {c: float(np.mean(v)) for c, v in bias.items()},
            rms_nrmse=f.mean_nrmse(self.used or None),
            runs_compared=list(self.used or f.nrmse),
        )

    def to_json(self) -> dict[str, Any]:
        j = super().to_json()
        j["fit"]["descriptor"] = (
            "leave-one-channel-out NRMSE: each channel predicted from the others through the "
            "model's transfer-function ratios, band-limited to the road's band; independent of the road "
            "profile"
        )
        return j

    def method_json(self) -> dict[str, Any]:
        return {
            "method": self.method,
            "not_identifiable": [
                {"effect": i.effect, "reason": i.reason}
                for i in self.identifiability
                if i.status not in (FITTED, EVIDENCE)
            ],
            # FORMAT.md's key for physics outside the library: the dictionary's search needs the road.
            "found_search": FOUND_SEARCH_NOT_RUN,
            "road_level": {r: lv.to_json() for r, lv in self.road_levels.items()},
            "nonlinearity": {
                r: {
                    "tire_force_min_share_of_static": {k: round(v, 3) for k, v in t.min_share().items()},
                    "tire_unloaded_s": {
                        k: round(v, 3) for k, v in t.unloaded_s(self.rules.tension_share_of_load).items()
                    },
                    "left_out_of_descriptor_s": round(self.spectra[r].excluded_s, 2),
                    "compared": r in (self.used or [r]),
                    "harmonic_power_ratio": {
                        c: round(float(x), 2) for c, x in zip(self.spectra[r].channels, self.spectra[r].harmonic_ratio)
                    },
                }
                for r, t in self.tire_forces.items()
            },
        }


def run_spectral_diagnosis(case: Case, rules: SpectralRules = DEFAULT_RULES.spectral) -> SpectralDiagnosis:
    """Diagnose a case whose runs are all on roads nobody measured (FORMAT.md)."""
    t0 = time.perf_counter()
    runs = [r for r in case.runs]
    if any(r.measured for r in runs):
        raise ValueError("run_spectral_diagnosis: every run must be unmeasured (use diagnose() for a mixed case)")
    ids = [r.id for r in runs]
    base_params = baseline_params(case.model)
    p0 = {q.name: q.x0 for q in base_params}
    spectra, mask_warnings, usable = _prepare_masked(runs, case, p0, rules)
    # Runs whose tyres unload too often for the linear descriptor are reported, not used.
    linear_ok = any(usable.values())
    used = [r for r in ids if usable[r]] if linear_ok else ids
    nominal = {r: spectra[r].nominal_speed_mps for r in ids}
    P0 = Problem(case.model, [], base_params, spectra, rules)
    sp_b = P0.scan_speeds(p0, nominal, ids)
    nr_b, cost_b = P0.evaluate(p0, sp_b, ids)
    baseline = SpectralFit(p0, {}, sp_b, nr_b, cost_b)
    # The tyre stiffness sets the body modes' frequencies: start from nominal and two stiffness factors.
    starts = [p0] + [dict(p0, tire_front_k=k, tire_rear_k=k) for k in (0.85, 1.2)]
    recal = _complete(P0, fit_from_starts(P0, starts, nominal, used), ids)
    t1 = time.perf_counter()
    held = used[-1:] if len(used) > 1 else []
    fit_runs = used[:-1] if len(used) > 1 else used
    # The reference: the recalibrated baseline refitted on the fit runs exactly as every candidate is.
    ref = fit_from_starts(P0, [recal.params, p0], recal.speeds, fit_runs)
    ref_detail = validate(P0, ref.params, recal.speeds, held) if held else ref.nrmse
    ref_val = rms_nrmse(ref_detail)
    recal_variant = P0.variant(recal.params)
    terms = {r: P0.response(recal_variant, spectra[r], recal.speeds[r]) for r in ids}
    floor = {r: spectra[r].noise_floor(terms[r][0]) for r in ids}
    floor_rms = rms_nrmse(floor, used)
    regions = locate_spectral(
        [r for r in runs if r.id in used], spectra, {r: (t[0], t[2]) for r, t in terms.items()}, top=10_000
    )
    applicable = [e for e in LIBRARY if e.applies(case.model)]
    ident = {e.name: identifiability(case.model, e) for e in applicable}
    forces = {r.id: implied_tire_forces(r, spectra[r.id], recal_variant, recal.speeds[r.id], rules) for r in runs}
    # --- selection (docs/diagnosis.md, "Roads nobody measured": the time-domain rule on the descriptor) ---
    noise_level = rules.floor_ratio * floor_rms
    floor_level = max(noise_level, rules.abs_floor_nrmse)
    # A residual is evidence only where the linear descriptor holds: never "unexplained" from runs it cannot judge.
    residual_left = linear_ok and recal.mean_nrmse(used) > floor_level
    low_residual = linear_ok and not residual_left and bool(held) and recal.mean_nrmse(used) > noise_level
    start = SelectedModel([], ref, ref_val, ref_detail)
    method = SpectralMethod(
        case, base_params, spectra, rules, recal, p0, fit_runs, held, used, start, floor, floor_level,
        residual_left, low_residual,
    )  # fmt: skip
    method.screen(applicable, ident, _prior_ranks(applicable, regions, case), forces)
    liftoff = method.liftoff()
    selection = forward_selection(method, start)
    now, chosen = selection.model, selection.model.effects
    t2 = time.perf_counter()
    final, final_variant = _final_fit(case, now, base_params, spectra, rules, recal, recal_variant, used, ids)
    effects = [e.name for e in chosen]
    if liftoff is not None:
        effects = ["tire_liftoff"] + effects
    if not effects and residual_left:
        effects = ["unexplained"]
    validation = _validation(held, ref_val, ref_detail, now, floor_rms, rules)
    levels = _road_levels(case, chosen, base_params, spectra, rules, final, final_variant)
    warns = (
        [w for S in spectra.values() for w in S.warnings]
        + mask_warnings
        + [lv.warning for lv in levels.values() if lv.warning]
    )
    d = SpectralDiagnosis(
        case=case,
        effects=effects,
        located=regions[:6],
        baseline=baseline,
        recalibrated=recal,
        final=final,
        validation=validation,
        candidates=method.candidates + [c for c in selection.candidates if c.round > 1],
        noise_floor=round_nrmse(floor),
        identifiability=list(ident.values()),
        tire_forces=forces,
        road_levels=levels,
        spectra=spectra,
        final_effects=chosen,
        timings_s={
            "recalibrate": t1 - t0,
            "candidates": t2 - t1,
            "final": time.perf_counter() - t2,
            "total": time.perf_counter() - t0,
        },
        extra_warnings=warns,
        used=used,
        rules=rules,
        selection=selection.to_json(),
    )
    from .explain import explain_spectral

    d.explanation = explain_spectral(d, BY_NAME, rules, floor_level, residual_left)
    return d


def _final_fit(
    case: Case,
    now: SelectedModel[SpectralFit],
    base_params: list,
    spectra: dict[str, RunSpectra],
    rules: SpectralRules,
    recal: SpectralFit,
    recal_variant,
    used: list[str],
    ids: list[str],
):
    """The selected effects refitted on all used runs from the selection's fit (the recalibrated baseline when
    none was chosen): (the final fit, its variant)."""
    chosen = now.effects
    if not chosen:
        return recal, recal_variant
    Pf = Problem(case.model, chosen, base_params, spectra, rules)
    start = dict(recal.params)
    for e in chosen:
        start.update({k: v for k, v in now.fit.params.items() if k in {q.name for q in e.params}})
    final = fit_from_starts(Pf, [start], recal.speeds, used)
    if final.mean_nrmse(used) > recal.mean_nrmse(used):
        # The refit on all runs must not end worse than the recalibrated baseline it extends.
        final = fit_from_starts(
            Pf,
            [start, dict(recal.params, **{k: v for k, v in start.items() if k not in recal.params})],
            recal.speeds,
            used,
        )
    final = _complete(Pf, final, ids)
    return final, Pf.variant(final.params)


def _validation(
    held: list[str],
    ref_val: float,
    ref_detail: dict[str, dict[str, float]],
    now: SelectedModel[SpectralFit],
    floor_rms: float,
    rules: SpectralRules,
) -> dict:
    """The diagnosis' ``validation`` block: the held-out run's NRMSE before and after, and the rule."""
    return {
        "held_out_runs": held,
        "nrmse": {"recalibrated": round_nrmse(ref_detail), "final": round_nrmse(now.detail)},
        "recalibrated_nrmse": round(ref_val, 4),
        "final_nrmse": round(now.validation_nrmse, 4),
        "rule": (
            "on the leave-one-channel-out NRMSE: accept if delta BIC <= 0 and either fit-run RMS NRMSE falls >= "
            f"{rules.accept_gain:.0%} with held-out NRMSE <= {rules.validation_slack} x recalibrated, or falls >= "
            f"{rules.accept_gain / 2:.1%} with held-out NRMSE <= {1 - rules.held_out_gain:g} x recalibrated; nothing "
            f"unless the recalibrated RMS NRMSE exceeds {rules.floor_ratio:g} x the noise floor and "
            f"{rules.abs_floor_nrmse:g} (between them, only with a held-out run improved by "
            f"{rules.low_residual_held_out_gain:.0%}); tire_liftoff on the implied tyre forces (a tyre below "
            f"{rules.tension_share_of_load:g} x static load for >= {rules.tension_min_s * 1000:.0f} ms)"
        ),
        "noise_floor_rms_nrmse": round(floor_rms, 4),
    }


def _road_levels(
    case: Case,
    chosen: list[Effect],
    base_params: list,
    spectra: dict[str, RunSpectra],
    rules: SpectralRules,
    final: SpectralFit,
    final_variant,
) -> dict[str, RoadLevel]:
    """Each run's road level implied through the final model."""
    levels = {}
    for r in case.runs:
        S = spectra[r.id]
        G_f = Problem(case.model, chosen, base_params, spectra, rules).response(final_variant, S, final.speeds[r.id])[0]
        levels[r.id] = road_level(r, S, G_f, final.speeds[r.id])
    return levels


def _complete(P: Problem, f: SpectralFit, ids: list[str]) -> SpectralFit:
    """``f`` with the runs it was not fitted on added to its NRMSE and speeds (each run's speed scanned), for the
    report."""
    rest = [r for r in ids if r not in f.nrmse]
    if not rest:
        return f
    sp = P.scan_speeds(f.params, dict(f.speeds, **{r: P.spectra[r].nominal_speed_mps for r in rest}), rest)
    nr, _ = P.evaluate(f.params, sp, rest)
    speeds, nrmse = {**f.speeds, **{r: sp[r] for r in rest}}, {**f.nrmse, **nr}
    return SpectralFit(
        f.params, f.sigma, {r: speeds[r] for r in ids}, {r: nrmse[r] for r in ids}, f.cost, f.n_eval, f.fitted
    )


def _prepare_masked(
    runs, case: Case, p0: dict[str, float], rules: SpectralRules
) -> tuple[dict[str, RunSpectra], list[str], dict[str, bool]]:
    """Each run's spectra, with the stretches where a tyre unloads left out of the descriptor.

    The implied tyre forces (Newton's law on the recordings through the nominal baseline) mark where
    a tyre's force fell below ``unload_share`` of its static load: there the contact is not the linear
    one, whichever contact the baseline assumes (a unilateral baseline's own lift-off included). A run
    that would keep less than ``min_kept_s`` is not used (``usable`` False), with a warning.
    """
    from ..effects import build_with

    variant = build_with(case.model, [])(p0)
    spectra, warns, usable = {}, [], {}
    for r in runs:
        S = prepare(r, rules)
        forces = implied_tire_forces(r, S, variant, S.nominal_speed_mps, rules)
        mask = unloading_mask(forces, S.n, S.fs, rules)
        usable[r.id] = True
        if mask.any():
            Sm = prepare(r, rules, exclude=mask)
            t0, t1 = Sm.kept_s
            if (t1 - t0) - Sm.excluded_s >= rules.min_kept_s:
                warns.append(
                    f"{r.id}: {Sm.excluded_s:.1f} s left out of the comparison where a tyre's implied force fell below "
                    f"{rules.unload_share:g} x its static load (the contact is not linear there)"
                )
                S = Sm
            else:
                warns.append(
                    f"{r.id}: a tyre unloads so often ({Sm.excluded_s:.1f} s of {t1 - t0:.1f} s with a tyre below "
                    f"{rules.unload_share:g} x its static load, +-{rules.unload_guard_s:g} s) that the linear "
                    "descriptor cannot judge this run: it is reported but takes no part in the fits and the selection"
                )
                usable[r.id] = False
        spectra[r.id] = S
    return spectra, warns, usable


def _prior_ranks(applicable: list[Effect], regions: list[dict], case: Case) -> dict[str, int]:
    """Rank of each effect by the located residual matching where its signature says it should sit."""
    sig = {e.name: float(sum(g["share_of_residual"] for g in regions if e.signature.matches(g))) for e in applicable}
    order = sorted(applicable, key=lambda e: -sig[e.name])
    return {e.name: i + 1 for i, e in enumerate(order)}
