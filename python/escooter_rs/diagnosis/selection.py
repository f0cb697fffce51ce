"""Forward selection, written once: the loop both diagnosis methods run (docs/diagnosis.md, section 5).

A method (:class:`Method`: the time-domain one of :mod:`.select`, the spectral one of
:mod:`.spectral.pipeline`) says how candidates are fitted and judged on its own residual; this
module says in which order that happens and why it stops:

1. Round 1 starts from the reference (the recalibrated baseline refitted on the fit runs exactly
   as every candidate is); nothing is tried when its residual is within the floors.
2. Each round fits the remaining candidates on top of the accepted model and accepts the one the
   method's rule picks.
3. With no single effect accepted in round 1, pairs of effects fitted together are tried (two
   effects that share the residual may pass together where neither passes alone).
4. With no library effect accepted, the method's search outside the library (the dictionary of
   terms on measured roads) competes under a tighter rule.
5. A later round starts from the accepted model and stops when what it leaves is at the floors.
6. Where round 1's runner-up passes the rule as well, two effects explain the same residual (a sensor's
   low-pass and the tyre's envelope both round an impact): each is carried through the later rounds and the
   branch that ends fitting both the fit runs and the held-out run better is kept (greedy selection kept the
   first and lost the second effect the other branch finds).

Every stop is a named :class:`Stop`, reported in the diagnosis (``selection.stop``).
"""

from __future__ import annotations

import enum
from dataclasses import dataclass, field
from typing import Any, Generic, Protocol, TypeVar

from .effects import Effect
from .result import Candidate

F = TypeVar("F")


@dataclass
class SelectedModel(Generic[F]):
    """A model of effects fitted on the fit runs, with its held-out NRMSE (RMS and per run and channel)."""

    effects: list[Effect]
    fit: F
    validation_nrmse: float
    detail: dict[str, dict[str, float]]
    residual: Any = None
    """Where the method found this model's residual, for the candidates scored against it (the method's own
    type; None where the method does not locate)."""


class Stop(enum.Enum):
    """Why forward selection stopped; the value is the sentence the report prints."""

    NOTHING_TO_EXPLAIN = "the recalibrated residual is within the noise and numerics floors: nothing to explain"
    MAX_EFFECTS = "the model holds the most effects the rules allow"
    RESIDUAL_AT_FLOOR = "what the accepted model leaves is at the floors: a further effect would only fit noise"
    NO_CANDIDATE = "no candidate could be fitted"
    NONE_ACCEPTED = "no candidate passed the acceptance rule"


class Method(Protocol[F]):
    """What forward selection needs of a diagnosis method. Candidates come best first."""

    max_effects: int

    def has_residual(self) -> bool:
        """Whether the recalibrated residual is worth explaining at all."""

    def later_reference(self, now: SelectedModel[F]) -> tuple[SelectedModel[F], SelectedModel[F]]:
        """A later round's start: (the accepted model, the reference its candidates are scored against)."""

    def residual_at_floor(self, ref: SelectedModel[F]) -> bool:
        """Whether what ``ref`` leaves is at the floors (checked before each later round)."""

    def fit_round(
        self, now: SelectedModel[F], ref: SelectedModel[F], round_no: int
    ) -> tuple[list[Candidate], dict[str, Any]]:
        """The remaining effects fitted on top of ``now``, scored against ``ref``: (candidates, fits by name)."""

    def choose(
        self, cands: list[Candidate], ref: SelectedModel[F], round_no: int, fits: dict[str, Any]
    ) -> Candidate | None:
        """The round's candidate the method's rule accepts, or None."""

    def extend(self, now: SelectedModel[F], c: Candidate, fits: dict[str, Any]) -> SelectedModel[F]:
        """The accepted model with candidate ``c`` added."""

    def fit_pairs(
        self, ref: SelectedModel[F], singles: list[Candidate], fits: dict[str, Any], round_no: int
    ) -> tuple[list[Candidate], SelectedModel[F] | None]:
        """Pairs of round 1's effects fitted together: (their candidates, the accepted pair's model or None)."""

    def search_outside(
        self, now: SelectedModel[F], ref: SelectedModel[F], round_no: int
    ) -> tuple[list[Candidate], tuple[Candidate, dict[str, Any]] | None]:
        """Physics outside the library as a round's candidates: (candidates, the accepted one with its fits)."""

    def log_round(self, round_no: int, now: SelectedModel[F], top: Candidate | None) -> None:
        """Say what the round found."""

    def fit_nrmse(self, m: SelectedModel[F]) -> float:
        """The fit runs' RMS NRMSE of a selected model (what two branches are compared on, with the held-out run)."""


@dataclass
class Selection(Generic[F]):
    """What forward selection ends with: the accepted model, every candidate fitted, why it stopped."""

    model: SelectedModel[F]
    candidates: list[Candidate] = field(default_factory=list)
    stop: Stop = Stop.NOTHING_TO_EXPLAIN
    rounds: int = 0

    def to_json(self) -> dict[str, Any]:
        return {"rounds": self.rounds, "stop": self.stop.name.lower(), "stop_reason": self.stop.value}


def forward_selection(method: Method[F], start: SelectedModel[F]) -> Selection[F]:
    """Rounds of candidates on top of ``start`` (the refitted reference) until one accepts nothing, what is left
    is at the floors, or ``method.max_effects`` effects are in."""
    return _rounds(method, start, [], 1, 0)


def _branch_wins(method: Method[F], branch: SelectedModel[F], greedy: SelectedModel[F]) -> bool:
    """Whether the runner-up's branch beats the greedy one: better on the fit runs and on the held-out run (a tie
    keeps the greedy choice)."""
    return method.fit_nrmse(branch) < method.fit_nrmse(greedy) and branch.validation_nrmse < greedy.validation_nrmse


def _rounds(
    method: Method[F], now: SelectedModel[F], cands: list[Candidate], round_no: int, rounds: int
) -> Selection[F]:
    while True:
        if len(now.effects) >= method.max_effects:
            return Selection(now, cands, Stop.MAX_EFFECTS, rounds)
        if round_no == 1:
            if not method.has_residual():
                return Selection(now, cands, Stop.NOTHING_TO_EXPLAIN, rounds)
            ref = now
        else:
            now, ref = method.later_reference(now)
            if method.residual_at_floor(ref):
                return Selection(now, cands, Stop.RESIDUAL_AT_FLOOR, rounds)
        rounds += 1
        found, fits = method.fit_round(now, ref, round_no)
        cands += found
        chosen = method.choose(found, ref, round_no, fits)
        if chosen is None and round_no == 1 and found:
            paired, pair = method.fit_pairs(ref, found, fits, round_no + 1)
            cands += paired
            if pair is not None:
                now, round_no = pair, round_no + 2
                continue
        if chosen is None:
            outside, accepted = method.search_outside(now, ref, round_no)
            cands += outside
            if accepted is not None:
                chosen, fits = accepted
        method.log_round(round_no, now, chosen or (found[0] if found else None))
        if chosen is None:
            return Selection(now, cands, Stop.NONE_ACCEPTED if found else Stop.NO_CANDIDATE, rounds)
        rival = _runner_up(method, found, chosen, ref, round_no, fits) if round_no == 1 else None
        chosen.accepted = True
        if rival is not None:
            greedy = _rounds(method, method.extend(now, chosen, fits), list(cands), round_no + 1, rounds)
            chosen.accepted, rival.accepted = False, True
            other = _rounds(method, method.extend(now, rival, fits), list(cands), round_no + 1, rounds)
            wins = _branch_wins(method, other.model, greedy.model)
            chosen.accepted, rival.accepted = not wins, wins
            return other if wins else greedy
        now = method.extend(now, chosen, fits)
        round_no += 1


def _runner_up(
    method: Method[F],
    found: list[Candidate],
    chosen: Candidate,
    ref: SelectedModel[F],
    round_no: int,
    fits: dict[str, Any],
) -> Candidate | None:
    """Round 1's best other candidate that passes the rule on its own, or None."""
    for c in found:
        if c is not chosen and c.effect != chosen.effect and method.choose([c], ref, round_no, fits) is c:
            return c
    return None
