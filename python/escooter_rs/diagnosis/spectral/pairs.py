"""Two effects at once on roads nobody measured: a further effect on top of an accepted one, or a pair.

docs/diagnosis.md, "Two effects at once: the mechanism and its fix". A second effect is judged on
what the first leaves, fitted jointly with it (both effects' parameters and the baseline factors
free, from their single fits), never on its own single fit against the recalibrated baseline: next
to a first effect that carries most of the residual, the second's single fit is bent to mimic the
first and scores little, however much of the rest it explains. Its gain is the fall of the residual
*beyond the noise floor*, ``1 - excess(pair) / excess(first)``, ``excess = sqrt(NRMSE^2 - floor^2)``:
after a first effect the residual sits close to the floor, and a plain relative fall of the NRMSE is
capped by the noise no model removes (from 1.5 x the floor, the most a right second effect can cut is
1 - 1 / 1.5 = 33 %, under the acceptance gain).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

from ...errors import EscooterError
from ..effects import Effect
from ..params import Param
from ..result import rms_nrmse
from ..rules import SpectralRules
from ..selection import SelectedModel
from .descriptors import RunSpectra
from .fit import Problem, SpectralFit, fit_from_starts, validate

Joint = SelectedModel[SpectralFit]
"""A model of several effects fitted jointly on the fit runs, with its held-out NRMSE."""


def excess(nrmse: float, floor: float) -> float:
    """The part of an RMS NRMSE beyond the noise floor, sqrt(max(0, NRMSE^2 - floor^2))."""
    return math.sqrt(max(0.0, nrmse * nrmse - floor * floor))


def noise_corrected_gain(nrmse: float, ref_nrmse: float, floor: float) -> float:
    """Relative fall of the residual beyond the noise floor from ``ref_nrmse`` to ``nrmse`` (1 = down to the floor)."""
    e_ref = excess(ref_nrmse, floor)
    return 1.0 - excess(nrmse, floor) / e_ref if e_ref > 0 else 0.0


def fit_joint(
    model,
    effects: list[Effect],
    base_params: Sequence[Param],
    spectra: dict[str, RunSpectra],
    rules: SpectralRules,
    starts: list[dict[str, float]],
    speeds: dict[str, float],
    fit_runs: list[str],
    held: list[str],
) -> Joint | None:
    """``effects`` fitted together (parameters and factors free) from ``starts``; None where the core refuses a
    model."""
    P = Problem(model, effects, base_params, spectra, rules)
    try:
        f = fit_from_starts(P, starts, speeds, fit_runs)
        detail = validate(P, f.params, dict(speeds, **f.speeds), held) if held else f.nrmse
    except (EscooterError, ArithmeticError, ValueError):
        return None
    return Joint(list(effects), f, rms_nrmse(detail), detail)


def passes(
    cand: Joint, ref: Joint, floor_fit: float, floor_held: float, delta_bic: float, rules: SpectralRules, held: bool
) -> bool:
    """The acceptance rule for a further effect (or a pair) ``cand`` against ``ref``, on the noise-corrected gain.

    As the first effect's rule (a gain of ``accept_gain`` with the held-out run not worse, or half of
    it with the held-out run improved by ``held_out_gain``; the information criterion not against it),
    with the held-out run required to improve by ``low_residual_held_out_gain`` in either case: a
    further effect must generalise, not only trim what the first left. ``floor_fit`` and
    ``floor_held``: the RMS noise floors of the fit runs and of the held-out run.
    """
    gain = noise_corrected_gain(cand.fit.mean_nrmse(), ref.fit.mean_nrmse(), floor_fit)
    val_gain = noise_corrected_gain(cand.validation_nrmse, ref.validation_nrmse, floor_held) if held else gain
    strong = gain >= rules.accept_gain and val_gain >= rules.low_residual_held_out_gain
    held_ev = held and gain >= 0.5 * rules.accept_gain and val_gain >= rules.held_out_gain
    return (strong or held_ev) and not delta_bic > 0


def fit_on_top(
    first: Joint,
    e: Effect,
    singles: dict[str, SpectralFit],
    fit: Callable[[list[Effect], list[dict[str, float]], dict[str, float]], Joint | None],
) -> Joint | None:
    """``e`` fitted jointly on top of ``first``: with ``first``'s effects, from ``first``'s parameters and ``e``'s
    own single fit's (where it has one) or its starting grid. The joint fit lets the first effect give back what
    it had bent to mimic the second."""
    own = [{q.name: singles[e.name].params[q.name] for q in e.params}] if e.name in singles else []
    starts = [dict(first.fit.params, **s) for s in own + list(e.starts or [{}])]
    return fit(first.effects + [e], starts, first.fit.speeds)


def cheapest(joints: list[Joint | None], first: Joint, accept: Callable[[Joint, Joint, int], bool]) -> Joint | None:
    """Of further effects fitted on top of ``first`` (each its last effect), the lowest-cost one ``accept`` takes."""
    best: Joint | None = None
    for j in joints:
        if j is None or not accept(j, first, len(j.effects[-1].params)):
            continue
        if best is None or j.fit.cost < best.fit.cost:
            best = j
    return best


def on_top(
    first: Joint,
    others: list[Effect],
    singles: dict[str, SpectralFit],
    fit: Callable[[list[Effect], list[dict[str, float]], dict[str, float]], Joint | None],
    accept: Callable[[Joint, Joint, int], bool],
) -> Joint | None:
    """The best of ``others`` fitted jointly on top of ``first`` (:func:`fit_on_top`) that ``accept`` takes, or
    None."""
    return cheapest([fit_on_top(first, e, singles, fit) for e in others], first, accept)


def best_pair(
    ranked: list[Effect],
    singles: dict[str, Joint],
    ref: Joint,
    fit: Callable[[list[Effect], list[dict[str, float]], dict[str, float]], Joint | None],
    accept: Callable[[Joint, Joint, int], bool],
) -> Joint | None:
    """When no single effect is accepted: the best pair of ``ranked`` (the best single candidates) accepted, or None.

    Each pair is fitted jointly from both singles' fitted parameters; it is accepted when, as a whole,
    ``accept`` takes it against ``ref`` and each member on top of its partner's single fit (each must
    earn its place: a real effect cannot carry a passenger).
    """
    best: Joint | None = None
    for i, a in enumerate(ranked):
        for b in ranked[i + 1 :]:
            sa, sb = singles[a.name], singles[b.name]
            start = dict(sa.fit.params, **{q.name: sb.fit.params[q.name] for q in b.params})
            j = fit([a, b], [start], sa.fit.speeds)
            if j is None:
                continue
            ok = (
                accept(j, ref, len(a.params) + len(b.params))
                and accept(j, sa, len(b.params))
                and accept(j, sb, len(a.params))
            )
            if ok and (best is None or j.fit.cost < best.fit.cost):
                best = j
    return best
