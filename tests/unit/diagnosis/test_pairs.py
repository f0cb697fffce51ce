"""Two effects at once (diagnosis/spectral/pairs.py): the second effect judged jointly with the first,
on the residual beyond the noise; a pair when no single effect passes.

The oracle is a linear toy whose least-squares fits are exact: recordings y = a u + b v + noise on
three runs (two fitted, one held out), "effects" A and B the regressors u and v, overlapping (u . v
!= 0) so that A fitted alone takes part of B's share. Everything the rule sees (NRMSE, noise floor,
cost) is computed from the toy's own residuals, independently of the code under test.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pytest

from escooter_rs.diagnosis.rules import DEFAULT_RULES
from escooter_rs.diagnosis.spectral.fit import SpectralFit
from escooter_rs.diagnosis.spectral.pairs import Joint, best_pair, excess, noise_corrected_gain, on_top, passes

N = 4000
FIT, HELD = ["r1", "r2"], ["r3"]


@dataclass
class _Param:
    name: str


@dataclass
class _Effect:
    name: str
    params: list[_Param]
    starts: list[dict[str, float]] = field(default_factory=lambda: [{}])


A, B, C = _Effect("A", [_Param("a")]), _Effect("B", [_Param("b")]), _Effect("C", [_Param("c")])


class Toy:
    """Runs of y = a u + b v (+ c w) + white noise; fits by exact least squares."""

    def __init__(self, a: float, b: float, sigma: float, seed: int = 1, shared: float = 0.0) -> None:
        rng = np.random.default_rng(seed)
        t = np.arange(N) / 500.0
        self.x, self.y = {}, {}
        for i, r in enumerate(FIT + HELD):
            # ``shared``: a component of u that v carries with the opposite sign (two effects that each
            # move the same mode, in opposite directions): each alone explains little of a u + v.
            s1 = shared * np.sin(2 * np.pi * 7 * t)
            u = np.sin(2 * np.pi * (3 + i) * t) + 0.3 * np.sin(2 * np.pi * 11 * t) + s1
            v = 0.8 * u + np.sin(2 * np.pi * (17 + i) * t) if not shared else np.sin(2 * np.pi * (17 + i) * t) - s1
            w = np.sin(2 * np.pi * (29 + 2 * i) * t)
            self.x[r] = {"a": u, "b": v, "c": w}
            self.y[r] = a * u + b * v + rng.normal(0.0, sigma, N)
        # The noise floor of each run: the noise's RMS over the recording's (known here, as the truth's noise).
        self.floor = {r: sigma / float(np.sqrt(np.mean(self.y[r] ** 2))) for r in self.y}

    def _nrmse(self, r: str, p: dict[str, float]) -> float:
        res = self.y[r] - sum(p[k] * self.x[r][k] for k in p)
        return float(np.sqrt(np.mean(res**2) / np.mean(self.y[r] ** 2)))

    def fit(self, effects: list, starts=None, speeds=None) -> Joint:
        names = [q.name for e in effects for q in e.params]
        X = (
            np.concatenate([np.column_stack([self.x[r][k] for k in names]) for r in FIT])
            if names
            else np.zeros((2 * N, 0))
        )
        Y = np.concatenate([self.y[r] for r in FIT])
        coef = np.linalg.lstsq(X, Y, rcond=None)[0] if names else np.zeros(0)
        p = dict(zip(names, map(float, coef)))
        cost = 0.5 * sum(float(np.sum((self.y[r] - sum(p[k] * self.x[r][k] for k in p)) ** 2)) for r in FIT)
        f = SpectralFit(p, {}, {}, {r: {"ch": self._nrmse(r, p)} for r in FIT}, cost)
        detail = {r: {"ch": self._nrmse(r, p)} for r in HELD}
        return Joint(list(effects), f, self._nrmse(HELD[0], p), detail)

    def accept(self, cand: Joint, ref: Joint, k: int) -> bool:
        n_eff = 2 * N / 10
        dbic = n_eff * np.log(cand.fit.cost / ref.fit.cost) + k * np.log(n_eff)
        floor_fit = float(np.sqrt(np.mean([self.floor[r] ** 2 for r in FIT])))
        return passes(cand, ref, floor_fit, self.floor[HELD[0]], dbic, DEFAULT_RULES.spectral, True)


def test_excess_and_gain() -> None:
    assert excess(0.05, 0.03) == pytest.approx(0.04)
    assert excess(0.02, 0.03) == 0.0
    # From 1.5 x the floor down to the floor: all of the excess, although the NRMSE falls by a third only.
    assert noise_corrected_gain(0.03, 0.045, 0.03) == pytest.approx(1.0)
    assert noise_corrected_gain(0.045, 0.045, 0.03) == pytest.approx(0.0)


def test_second_effect_near_the_floor_is_found_jointly() -> None:
    """B leaves, after A, about 1.4 x the noise floor: a plain relative fall is capped below the acceptance gain."""
    toy = Toy(a=1.0, b=0.045, sigma=0.045)
    first = toy.fit([A])
    both = toy.fit([A, B])
    plain_gain = 1 - both.fit.mean_nrmse() / first.fit.mean_nrmse()
    # The old scale: the fall of the NRMSE itself, which the noise caps under accept_gain: B was refused.
    assert plain_gain < DEFAULT_RULES.spectral.accept_gain, plain_gain
    # On top of A, jointly and on the residual beyond the noise, B passes (and it is the true second effect).
    extra = on_top(first, [B, C], {}, toy.fit, toy.accept)
    assert extra is not None and [e.name for e in extra.effects] == ["A", "B"]
    assert extra.fit.params["b"] == pytest.approx(0.045, rel=0.2)


def test_no_second_effect_where_there_is_none() -> None:
    """Only A in the truth: nothing passes on top of it (B and C fit noise, or what A already explains)."""
    toy = Toy(a=1.0, b=0.0, sigma=0.045)
    assert on_top(toy.fit([A]), [B, C], {}, toy.fit, toy.accept) is None


def test_pair_when_no_single_effect_passes() -> None:
    """A and B carry a large common part with opposite signs: each alone explains little; the pair explains all and each
    member earns its place."""
    toy = Toy(a=0.5, b=0.5, sigma=0.02, shared=3.0)
    ref = toy.fit([])
    singles = {e.name: toy.fit([e]) for e in (A, B, C)}
    # Neither single passes on its own against the reference (the rule a pair of this kind failed) ...
    assert not toy.accept(singles["A"], ref, 1) and not toy.accept(singles["B"], ref, 1)
    # ... the pair does, and not a pair with a passenger (C is not in the truth).
    pair = best_pair([A, B, C], singles, ref, toy.fit, toy.accept)
    assert pair is not None and sorted(e.name for e in pair.effects) == ["A", "B"]
    assert best_pair([A, C], singles, ref, toy.fit, toy.accept) is None


def test_pair_refuses_a_passenger() -> None:
    """Only A in the truth: the pair A + C passes as a whole (A explains the residual), but C does not earn its
    place."""
    toy = Toy(a=1.0, b=0.0, sigma=0.045)
    ref = toy.fit([])
    singles = {e.name: toy.fit([e]) for e in (A, C)}
    assert toy.accept(toy.fit([A, C]), ref, 2)
    assert best_pair([A, C], singles, ref, toy.fit, toy.accept) is None
