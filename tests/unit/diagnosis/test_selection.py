"""Forward selection's loop (diagnosis/selection.py) on a toy method whose residual is known exactly.

The toy's residual is a sum of named parts; a model explains the parts of its effects. A candidate
is accepted when it removes at least half of what its reference leaves, and ``pair_only`` parts are
explained only by both of their effects together: the loop must find them through its pair step.
Each stop reason is reached by a case built for it.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from escooter_rs.diagnosis.result import Candidate
from escooter_rs.diagnosis.selection import SelectedModel, Stop, forward_selection


@dataclass
class _E:
    name: str


@dataclass
class Toy:
    parts: dict[str, float]
    """Residual energy each effect explains on its own."""
    pair_parts: dict[frozenset, float] = field(default_factory=dict)
    """Residual energy only two effects together explain."""
    outside: dict[str, float] = field(default_factory=dict)
    """Energy explained by terms outside the library (found only by the outside search)."""
    shared: dict[frozenset, float] = field(default_factory=dict)
    """Residual energy any one of the effects explains (two rival explanations of the same residual)."""
    needs: dict[str, tuple[str, float]] = field(default_factory=dict)
    """Energy an effect explains only beside another (name -> (the other, energy))."""
    noise: float = 0.01
    max_effects: int = 3
    fitted: int = 0
    log: list = field(default_factory=list)

    def left(self, names: set[str]) -> float:
        e = self.noise
        e += sum(v for k, v in {**self.parts, **self.outside}.items() if k not in names)
        e += sum(v for k, v in self.pair_parts.items() if not k <= names)
        e += sum(v for k, v in self.shared.items() if not k & names)
        e += sum(v for k, (other, v) in self.needs.items() if not {k, other} <= names)
        return e

    def model(self, names: list[str]) -> SelectedModel:
        return SelectedModel([_E(n) for n in names], self.left(set(names)), self.left(set(names)), {})

    def start(self) -> SelectedModel:
        return self.model([])

    def has_residual(self) -> bool:
        return self.left(set()) > 3 * self.noise

    def later_reference(self, now):
        return now, now

    def residual_at_floor(self, ref) -> bool:
        return ref.fit <= 3 * self.noise

    def _cand(self, now, name: str, round_no: int, effects: list[str]) -> Candidate:
        self.fitted += 1
        after = self.left(set(effects))
        return Candidate(
            name, {}, after, after, 1 - after / now.fit, round=round_no, on_top_of=[e.name for e in now.effects]
        )

    def fit_round(self, now, ref, round_no):
        taken = [e.name for e in now.effects]
        names = sorted(
            {*self.parts, *self.needs, *(n for k in [*self.pair_parts, *self.shared] for n in k)} - set(taken)
        )
        cands = sorted((self._cand(now, n, round_no, taken + [n]) for n in names), key=lambda c: -c.score)
        return cands, {c.effect: taken + [c.effect] for c in cands}

    def choose(self, cands, ref, round_no, fits):
        return cands[0] if cands and cands[0].score >= 0.5 else None

    def extend(self, now, c, fits):
        return self.model(fits[c.effect])

    def fit_pairs(self, ref, singles, fits, round_no):
        names = [c.effect for c in singles]
        for i, a in enumerate(names):
            for b in names[i + 1 :]:
                if frozenset((a, b)) in self.pair_parts and 1 - self.left({a, b}) / ref.fit >= 0.5:
                    return [self._cand(ref, a, round_no, [a, b]), self._cand(ref, b, round_no, [a, b])], self.model(
                        [a, b]
                    )
        return [], None

    def search_outside(self, now, ref, round_no):
        taken = [e.name for e in now.effects]
        cands = [self._cand(now, n, round_no, taken + [n]) for n in self.outside if n not in taken]
        ok = [c for c in cands if c.score >= 0.5]
        return cands, ((ok[0], {ok[0].effect: taken + [ok[0].effect]}) if ok else None)

    def log_round(self, round_no, now, top):
        self.log.append((round_no, top.effect if top else None))

    def fit_nrmse(self, m) -> float:
        return m.fit


def _names(sel) -> list[str]:
    return [e.name for e in sel.model.effects]


def test_nothing_to_explain_fits_nothing() -> None:
    toy = Toy({"a": 0.005})
    sel = forward_selection(toy, toy.start())
    assert sel.stop is Stop.NOTHING_TO_EXPLAIN and _names(sel) == [] and toy.fitted == 0


def test_two_effects_in_turn_then_the_floor() -> None:
    toy = Toy({"a": 1.0, "b": 0.3, "c": 0.001})
    sel = forward_selection(toy, toy.start())
    assert _names(sel) == ["a", "b"]
    assert sel.stop is Stop.RESIDUAL_AT_FLOOR
    assert [c.effect for c in sel.candidates if c.accepted] == ["a", "b"]
    assert {c.round for c in sel.candidates} == {1, 2}


def test_max_effects_stops_the_loop() -> None:
    toy = Toy({"a": 1.0, "b": 0.4, "c": 0.15}, max_effects=2)
    sel = forward_selection(toy, toy.start())
    assert _names(sel) == ["a", "b"] and sel.stop is Stop.MAX_EFFECTS


def test_none_accepted_leaves_the_model_as_it_was() -> None:
    toy = Toy({"a": 0.3, "b": 0.3, "c": 0.3})
    sel = forward_selection(toy, toy.start())
    assert _names(sel) == [] and sel.stop is Stop.NONE_ACCEPTED
    assert not any(c.accepted for c in sel.candidates)


def test_a_pair_no_single_explains_is_found() -> None:
    toy = Toy({"a": 0.02, "b": 0.02}, pair_parts={frozenset(("a", "b")): 1.0})
    sel = forward_selection(toy, toy.start())
    assert sorted(_names(sel)) == ["a", "b"]
    # The pair's members are reported as round 2, each on top of the loop's reference.
    assert {c.round for c in sel.candidates if c.effect in "ab" and c.round > 1} == {2}


def test_outside_search_only_when_the_library_fails() -> None:
    toy = Toy({"a": 0.05}, outside={"term": 1.0})
    sel = forward_selection(toy, toy.start())
    assert _names(sel)[0] == "term"
    toy2 = Toy({"a": 1.0}, outside={"term": 0.01})
    sel2 = forward_selection(toy2, toy2.start())
    assert _names(sel2) == ["a"] and toy2.log[0] == (1, "a")


def test_no_candidate_at_all() -> None:
    toy = Toy({}, outside={}, noise=0.01)
    toy.has_residual = lambda: True  # type: ignore[method-assign]
    sel = forward_selection(toy, toy.start())
    assert sel.stop is Stop.NO_CANDIDATE and sel.rounds == 1


def test_the_stop_is_reported_by_name() -> None:
    toy = Toy({"a": 1.0, "b": 0.4, "c": 0.15}, max_effects=2)
    j = forward_selection(toy, toy.start()).to_json()
    assert j == {"rounds": 2, "stop": "max_effects", "stop_reason": Stop.MAX_EFFECTS.value}


def test_a_rival_first_effect_is_carried_through_and_wins_where_it_explains_more() -> None:
    """Two effects explain the same residual alike (a sensor's low-pass and the tyre's envelope both round an
    impact); greedy selection takes the first and stops, while the other one lets a further effect explain the
    rest. Both branches are carried through and the one that ends fitting better is kept."""
    toy = Toy({}, shared={frozenset(("a_lowpass", "b_envelope")): 1.0}, needs={"c_hardening": ("b_envelope", 0.4)})
    sel = forward_selection(toy, toy.start())
    assert _names(sel) == ["b_envelope", "c_hardening"], _names(sel)
    accepted = [c.effect for c in sel.candidates if c.accepted]
    assert "a_lowpass" not in accepted and accepted[-2:] == ["b_envelope", "c_hardening"], accepted


def test_a_rival_that_ends_no_better_leaves_the_greedy_choice() -> None:
    toy = Toy({}, shared={frozenset(("a_lowpass", "b_envelope")): 1.0})
    sel = forward_selection(toy, toy.start())
    assert _names(sel) == ["a_lowpass"]
    assert [c.effect for c in sel.candidates if c.accepted] == ["a_lowpass"]
