"""Is the residual local in time? A change during a run (docs/diagnosis.md section 5, "Changes within a run").

Every effect of the library is time-invariant: if a run's first part is explained by the model with
one set of parameters and its second part is not (or needs other parameters), something changed
during the run (the rider's posture, a loosened part), and no library effect — nor a recalibration
of the whole run, which only finds a compromise between the two parts — explains it.

The test, per run, on the final model: split the run into two parts excited alike (obstacles: in
the longest quiet gap between them; a random road: the part before the first 40 % of its road
excitation under the two wheels has passed and the part after the last 40 % begins, a gap that
leaves both clean when the change is in the middle),
recalibrate the baseline's factors on each part alone (the effects' parameters fixed; the later part
skips ``settle_s``, the transient of a state reached under other parameters), and call the run's residual time-local
when one part is fitted to the numerics level by its own parameters while the other part, under those
parameters, is left ``ratio`` times worse and at least ``min_excess``. A run whose excitation is one
obstacle (front and rear impact 0.1-0.2 s apart) cannot be split so, and is not tested: there the
response of the two parts differs by nature. The start of the change is where the residual under the
fitting part's parameters departs from that part's level (the least-squares change point of its
squared residual).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .align import Alignment
from .case import Case, Run
from .params import Param
from .recalibrate import FitResult, fit
from .rules import Rules


@dataclass
class TimeLocal:
    """The verdict of the time-local test of one case."""

    tested_runs: list[str]
    """Runs whose excitation allowed a split (repeated excitation on both wheels in both parts)."""
    runs: dict[str, dict] = field(default_factory=dict)
    """Per tested run: split_s, the part that fits ("before" / "after"), its own-fit local NRMSE, the other
    part's under those parameters, the change time estimate, the two parts' fitted factors."""

    @property
    def changed(self) -> list[str]:
        return [r for r, d in self.runs.items() if d["time_local"]]

    def to_json(self) -> dict:
        return {"tested_runs": self.tested_runs, "changed_runs": self.changed, "runs": self.runs}


def excitation(run: Run, al: Alignment, wheelbase_m: float) -> tuple[np.ndarray, np.ndarray]:
    """Per sample, the road's excitation under the front and the rear contact: the height change per sample, |dh|."""
    t = run.t_s
    xf = run.front_wheel_start_x_m + al.speed_mps * (t + al.tau_s)
    out = []
    for x in (xf, xf - wheelbase_m):
        h = np.interp(x, run.road.x_m, run.road.h_m)
        out.append(np.concatenate([[0.0], np.abs(np.diff(h))]))
    return out[0], out[1]


def split_parts(run: Run, al: Alignment, wheelbase_m: float, rules: Rules) -> dict[str, np.ndarray] | None:
    """The run's two parts, excited alike, or None if it cannot be split so.

    * Excitation in separate events (obstacles) with a quiet gap of at least twice ``time_local_settle_s``
      between them: split in the middle of the longest such gap (the response to what came before has
      settled, whatever the parameters).
    * Continuous excitation (a random road): the part before the first ``time_local_part`` of the
      excitation has passed and the part after the last ``time_local_part`` begins plus the settling gap;
      a change in the middle leaves both clean, a change elsewhere still one.

    Each part must hold at least ``time_local_min_share`` of each wheel's excitation.
    """
    ef, er = excitation(run, al, wheelbase_m)
    tot = ef + er
    if tot.sum() <= 0 or ef.sum() <= 0 or er.sum() <= 0:
        return None
    t = run.t_s
    active = tot > 1e-3 * float(tot.max())
    idx = np.flatnonzero(active)
    gaps = np.diff(t[idx])
    g = int(np.argmax(gaps)) if len(gaps) else -1
    if g >= 0 and gaps[g] >= 2 * rules.time_local_settle_s and float(np.mean(active[idx[0] : idx[-1] + 1])) < 0.5:
        mid = 0.5 * (t[idx[g]] + t[idx[g + 1]])
        parts = {"before": t < mid, "after": t >= mid}
    else:
        cum = np.cumsum(tot) / tot.sum()
        t1 = float(t[min(int(np.searchsorted(cum, rules.time_local_part)), len(t) - 1)])
        t2 = float(t[min(int(np.searchsorted(cum, 1 - rules.time_local_part)), len(t) - 1)])
        parts = {"before": t < t1, "after": t >= t2 + rules.time_local_settle_s}
    for e in (ef, er):
        for sel in parts.values():
            if e[sel].sum() < rules.time_local_min_share * e.sum():
                return None
    return parts


def _local_nrmse(
    run: Run, sims: dict[str, np.ndarray], bias: dict[str, float], floor: dict[str, float], sel: np.ndarray
) -> float:
    """Noise-corrected NRMSE of the samples ``sel`` against their own signal, channels weighted as in the fit."""
    num = den = 0.0
    for c, y in run.channels.items():
        rms2 = float(np.mean(y**2))
        e = (y - sims[c] - bias.get(c, 0.0))[sel]
        s = (y - bias.get(c, 0.0))[sel]
        num += max(0.0, float(np.mean(e**2)) - (floor.get(c, 0.0) ** 2) * rms2) / rms2
        den += float(np.mean(s**2)) / rms2
    return float(np.sqrt(num / den)) if den > 0 else 0.0


def _change_time(
    run: Run,
    sims: dict[str, np.ndarray],
    bias: dict[str, float],
    good_before: bool,
    window_s: float,
    fitted: np.ndarray,
) -> float:
    """Where the residual under the fitting part's parameters departs from that part's level.

    Local NRMSE in windows of ``window_s`` (channels weighted as in the fit; windows without signal
    skipped), then the least-squares two-level change point of its logarithm, the fitting part's level
    the lower one, outside the ``fitted`` samples (which the model fits); the time is the first window
    of the other level.
    """
    n = max(4, int(window_s * run.sample_rate_hz))
    k = run.n_samples // n
    e2 = np.zeros(k)
    y2 = np.zeros(k)
    for c, y in run.channels.items():
        rms2 = float(np.mean(y**2))
        e2 += np.mean(((y - sims[c] - bias.get(c, 0.0))[: k * n] ** 2).reshape(k, n), axis=1) / rms2
        y2 += np.mean(((y - bias.get(c, 0.0))[: k * n] ** 2).reshape(k, n), axis=1) / rms2
    ok = y2 > 0.05 * float(np.median(y2[y2 > 0])) if np.any(y2 > 0) else np.zeros(k, bool)
    t = (np.arange(k) * n) / run.sample_rate_hz
    t_fit = run.t_s[fitted]
    edge_ok = (t >= t_fit[-1]) if good_before else (t + window_s <= t_fit[0])
    v, tv = 0.5 * np.log(np.maximum(e2[ok], 1e-12) / y2[ok]), t[ok]
    allowed = edge_ok[ok]
    if len(v) < 4:
        return float(t[k // 2])
    best, t_best = -np.inf, float(tv[len(tv) // 2])
    for j in range(2, len(v) - 1):
        a, b = v[:j], v[j:]
        if (a.mean() < b.mean()) != good_before or not allowed[j if good_before else j - 1]:
            continue
        score = -(np.sum((a - a.mean()) ** 2) + np.sum((b - b.mean()) ** 2))
        if score > best:
            best, t_best = score, float(tv[j])
    return t_best


def time_local_test(
    case: Case, build, params: list[Param], final: FitResult, floor: dict[str, dict[str, float]], rules: Rules
) -> TimeLocal:
    """The time-local test (module docstring) of ``final`` (params: the factors refitted per part)."""
    tl = TimeLocal([])
    names = {q.name for q in params}
    fixed = dict(final.params)

    def build_part(p: dict[str, float]):
        # The effects' parameters stay at the final model's values; only the factors move.
        return build(dict(fixed, **p))

    for run in case.runs:
        al = final.align[run.id]
        parts = split_parts(run, al, case.model.wheelbase_m, rules)
        if parts is None:
            continue
        whole = run.t_s >= 0
        if _local_nrmse(run, final.sims[run.id], final.bias, floor[run.id], whole) <= rules.time_local_min_run_excess:
            continue
        tl.tested_runs.append(run.id)
        fl = floor[run.id]
        own: dict[str, tuple[FitResult, float]] = {}
        for name, sel in parts.items():
            # The run's time base too: the whole-run compromise may have shifted it.
            f = fit(
                case,
                [run],
                params,
                build_part,
                {run.id: al},
                start=final.params,
                max_nfev=rules.time_local_fit_nfev,
                bias=final.bias,
                rules=rules,
                mask={run.id: sel},
            )
            # The fit evaluates only the masked samples' residual, but simulates the whole run.
            own[name] = (f, _local_nrmse(run, f.sims[run.id], final.bias, fl, sel))
        good = min(own, key=lambda k: own[k][1])
        other = "after" if good == "before" else "before"
        f_good, eps_good = own[good]
        eps_other = _local_nrmse(run, f_good.sims[run.id], final.bias, fl, parts[other])
        local = eps_good <= rules.numerics_floor_nrmse and eps_other >= max(
            rules.time_local_ratio * eps_good, rules.time_local_min_excess
        )
        tl.runs[run.id] = {
            "before_s": round(float(run.t_s[parts["before"]][-1]), 3),
            "after_s": round(float(run.t_s[parts["after"]][0]), 3),
            "fitting_part": good,
            "fitting_part_nrmse": round(eps_good, 4),
            "other_part_nrmse": round(eps_other, 4),
            "other_part_own_fit_nrmse": round(own[other][1], 4),
            "time_local": bool(local),
            "change_s": round(
                _change_time(
                    run, f_good.sims[run.id], final.bias, good == "before", rules.time_local_window_s, parts[good]
                ),
                3,
            )
            if local
            else None,
            "factors": {k: {p: round(v, 4) for p, v in own[k][0].params.items() if p in names} for k in own},
        }
    return tl
