"""Which library effects the profile-independent descriptor can see, and why not the others.

Decided mechanically for each case's model, from what the effect changes:

* it changes the body's linearised dynamics (the channel ratios G_c / G_d move): **fitted** on
  the descriptor, like a measured-road candidate;
* it changes only the road input the tyres see (a contact patch) or only the acquisition of every
  channel alike (a sensor low-pass): a factor common to every channel, which cancels from every
  ratio — **not identifiable**; it shows only in the absolute spectra, where the unknown road level
  and spectrum confound it;
* it changes the model but not its linearisation (unilateral contact, a hardening law with the
  static tangent kept): invisible to a linear descriptor. Lift-off has its own road-independent
  test (:mod:`.nonlinear`: the tyre force the recordings imply reaches zero) — **evidence**; the
  hardening law shows only as a loss of coherence that the linear fit cannot remove, which the
  diagnosis then reports as residual, not as a named effect — **not identifiable**.

The check is numerical, not a list of names: an effect whose channel ratios change by less than
``RATIO_TOLERANCE`` over 1-30 Hz at any of its starting points is not fitted. docs/diagnosis.md's
identifiability table is this module's output for the reference scooter
(tests/unit/diagnosis/test_diagnose_unmeasured.py checks that they agree).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..effects import Effect, build_with
from ..params import baseline_params
from .transfer import responses

FITTED, EVIDENCE, NOT_IDENTIFIABLE = "fitted", "evidence", "not identifiable"
#: Largest relative change of any channel ratio below which an effect is invisible to the descriptor.
RATIO_TOLERANCE = 1e-6
_CHECK_HZ = np.linspace(1.0, 30.0, 59)
_CHECK_SPEED_MPS = 5.0
_CHANNELS = ["front_hub_az", "rear_hub_az", "deck_az", "handlebar_az"]

REASONS = {
    "input": (
        "it changes only the road input the tyres see (the profile filtered by the contact patch, the same for both "
        "tyres): a factor common to every channel, which cancels from every channel ratio; it would show only in the "
        "absolute spectra, confounded with the unknown road spectrum (and at wavelengths of 1/band top and longer a "
        "patch of tens of mm passes the profile almost unchanged)"
    ),
    "acquisition": (
        "it acts on every channel alike (a sensor or DAQ low-pass): it cancels from every channel ratio and "
        "changes only the absolute spectra, where the unknown road level and spectrum confound it"
    ),
    "liftoff": (
        "the linearised model is the baseline's (both tyres loaded at equilibrium), so the linear descriptor cannot "
        "fit it; instead the tyre forces the recordings imply (Newton's law on the measured accelerations through "
        "the model) are tested for reaching zero, which a bilateral tyre never needs"
    ),
    "nonlinear": (
        "the linearised model is the baseline's (the hardening law keeps the static tangent stiffness): on a random "
        "road it shows only as harmonics and coherence loss the linear descriptor cannot fit, indistinguishable "
        "from other non-linearity; it is reported as residual, never named"
    ),
    "dynamics": "it changes the channels' transfer-function ratios: fitted on the descriptor",
}


@dataclass(frozen=True)
class Identifiability:
    effect: str
    status: str
    mechanism: str
    max_ratio_change: float

    @property
    def reason(self) -> str:
        return REASONS[self.mechanism]


def _ratios(G: np.ndarray) -> np.ndarray:
    return G[:-1] / G[-1]


def identifiability(model, effect: Effect) -> Identifiability:
    """Classify ``effect`` for ``model`` by how much it moves the channel ratios at its starting points."""
    p0 = {q.name: q.x0 for q in baseline_params(model)}
    base = build_with(model, [])(p0)
    Gb, _ = responses(base, _CHECK_SPEED_MPS, _CHECK_HZ, _CHANNELS, 500.0)
    rb = _ratios(Gb)
    change = 0.0
    changes_model = False
    first = None
    for st in list(effect.starts)[:3] or [{}]:
        v = build_with(model, [effect])(dict(p0, **st))
        first = first or v
        changes_model |= v.model != base.model
        G, _ = responses(v, _CHECK_SPEED_MPS, _CHECK_HZ, _CHANNELS, 500.0)
        change = max(change, float(np.max(np.abs(_ratios(G) / rb - 1))))
    assert first is not None
    if change > RATIO_TOLERANCE:
        return Identifiability(effect.name, FITTED, "dynamics", change)
    if not changes_model:
        return Identifiability(
            effect.name, NOT_IDENTIFIABLE, "acquisition" if first.sensor is not None else "input", change
        )
    # The model changed but not its linearisation: a contact condition, or a law with the same tangent.
    if (first.model.tire_front.contact, first.model.tire_rear.contact) != (
        base.model.tire_front.contact,
        base.model.tire_rear.contact,
    ):
        return Identifiability(effect.name, EVIDENCE, "liftoff", change)
    return Identifiability(effect.name, NOT_IDENTIFIABLE, "nonlinear", change)
