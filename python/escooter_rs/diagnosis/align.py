"""Simulate a run on the recording's own time base, and estimate that time base (speed, offset).

FORMAT.md: the front contact is at ``x_f(t) = front_wheel_start_x_m + v (t + tau)``
with unknown ``v`` (within a few per cent of nominal) and ``tau`` (tens of ms).
The simulation starts earlier, with the rear contact on the road's first row (flat
ground, static equilibrium), and its integrate-and-dump samples are then read 1:1
against the recording's rows.
"""

from __future__ import annotations

import math
from collections import OrderedDict
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from .. import _core
from .._validate import kmh_to_mps, mps_to_kmh
from ..model import ScooterModel
from ..road import Profile
from ..simulation import SENSOR_CHANNELS, simulate
from .case import Run
from .rules import DEFAULT_RULES, Rules

#: RK4 step: resolves the 0.5 mm chamfers at scooter speeds and divides 1/(2 fs) for fs = 200, 500, 1000 Hz.
DT_S = 1e-4


#: Largest distance between a patch-filtered road's linear pieces and its exact (quadratic) box average, m.
_BOX_CHORD_TOL_M = 1e-7
#: At most this many linear pieces between two breakpoints of a box average.
_BOX_MAX_PARTS = 200
#: Level ground added at both ends of every simulated road, m: the file starts and ends on flat ground, and
#: a trial time base far off (tau of tenths of a second during a fit) must not leave the road.
PAD_M = 3.0
#: (id of the run's road, box length) -> (that road, its patch profile). The road itself is kept and
#: checked: an id alone can be reused by a later case's road once the first is garbage-collected.
_ROADS: dict[tuple[int, float], tuple[Profile, Profile]] = {}


def patch_road(run: Run, length_m: float) -> Profile:
    """The road the diagnosis simulates for ``run``, cached: the recorded profile itself (its own nodes, linear
    between them) with PAD_M of level ground at both ends, or, for a contact patch of ``length_m`` > 0, that
    profile's exact average over a sliding box of ``length_m`` (:func:`box_average`).

    The recorded nodes are kept as they are: resampling the road on a grid moves each obstacle edge by up to
    half a grid cell, a timing error of its own at every edge (0.25 mm at 4.4 m/s is 57 us, 3-4 % NRMSE on a
    hub's ringing) that no time base can take out, because it differs from edge to edge.
    """
    key = (id(run.road), round(max(length_m, 0.0), 5))
    hit = _ROADS.get(key)
    if hit is None or hit[0] is not run.road:
        p = run.road
        x = np.concatenate([[p.x_m[0] - PAD_M], p.x_m, [p.x_m[-1] + PAD_M]])
        h = np.concatenate([[p.h_m[0]], p.h_m, [p.h_m[-1]]])
        if key[1] > 0:
            x, h = box_average(x, h, key[1])
            source = f"{p.source} (box {key[1] * 1e3:.1f} mm)"
        else:
            source = p.source
        if len(_ROADS) > 64:
            _ROADS.clear()
        _ROADS[key] = (p, Profile(x, h, source=source))
    return _ROADS[key][1]


def box_average(x: np.ndarray, h: np.ndarray, length_m: float) -> tuple[np.ndarray, np.ndarray]:
    """(nodes, heights) of the piecewise-linear road (``x``, ``h``) averaged over a box of ``length_m`` centred
    on each node, exactly: (H(x + L/2) - H(x - L/2)) / L with H the road's integral (level beyond its ends).

    The average is quadratic between the breakpoints ``x_i +- L/2`` (its curvature there the road's slope
    change across the box, over L). The nodes are those breakpoints, so each edge's start and end stay where
    they are, and each piece between them is cut in as many equal parts as keep the chord within
    ``_BOX_CHORD_TOL_M`` of the quadratic.
    """
    half = 0.5 * length_m
    dx = np.diff(x)
    slope = np.diff(h) / dx
    cum = np.concatenate([[0.0], np.cumsum(0.5 * (h[1:] + h[:-1]) * dx)])

    def piece(u: np.ndarray) -> np.ndarray:
        return np.clip(np.searchsorted(x, u, side="right") - 1, 0, len(x) - 2)

    def integral(u: np.ndarray) -> np.ndarray:
        i = piece(u)
        s = u - x[i]
        inside = cum[i] + h[i] * s + 0.5 * slope[i] * s**2
        before = h[0] * (u - x[0])
        after = cum[-1] + h[-1] * (u - x[-1])
        return np.where(u < x[0], before, np.where(u > x[-1], after, inside))

    def road_slope(u: np.ndarray) -> np.ndarray:
        return np.where((u < x[0]) | (u > x[-1]), 0.0, slope[piece(u)])

    breaks = np.unique(np.concatenate([x, x - half, x + half]))
    breaks = breaks[(breaks >= x[0]) & (breaks <= x[-1])]
    # Breakpoints closer than a nanometre (to rounding) are one.
    breaks = breaks[np.concatenate([[True], np.diff(breaks) > 1e-9])]
    width = np.diff(breaks)
    mid = 0.5 * (breaks[:-1] + breaks[1:])
    curvature = np.abs(road_slope(mid + half) - road_slope(mid - half)) / length_m
    parts = np.minimum(
        _BOX_MAX_PARTS, np.maximum(1, np.ceil(width * np.sqrt(curvature / (8.0 * _BOX_CHORD_TOL_M))))
    ).astype(int)
    # Piece i gets parts[i] - 1 inner nodes at j / parts[i] of its width, j = 1 .. parts[i] - 1.
    inner = parts - 1
    owner = np.repeat(np.arange(len(width)), inner)
    j = np.arange(owner.size) - np.repeat(np.cumsum(inner) - inner, inner) + 1
    extra = breaks[owner] + width[owner] * j / parts[owner]
    nodes = np.sort(np.concatenate([breaks, extra]))
    return nodes, (integral(nodes + half) - integral(nodes - half)) / length_m


@dataclass(frozen=True)
class Variant:
    """What one parameter vector turns into: a model, the tyres' patch length, and the sensors' dynamics."""

    model: ScooterModel
    patch_m: float = 0.0
    sensor: tuple[float, float] | None = None
    """(natural_hz, zeta) of a second-order low-pass on every channel's acceleration ahead of the
    integrate-and-dump (the core's ``SensorLowpass``); None = ideal sensors."""
    advance_s: float = 0.0
    """Time by which the simulated run is advanced against the time base (tau + advance_s): a
    sensor's delay the run's fitted offset already absorbed."""
    readings: tuple = ()
    """Measurement terms on the simulated channels: ``(channel, reading, value, geometry)`` each, the
    channel reading ``families.READINGS[reading](sim, channel, value, geometry)`` on top of its
    simulated acceleration (applied after the core's simulation, so they cost no simulation)."""
    road_phase: tuple = ()
    """Out-of-round wheels whose runout phases in ``model`` are referred to the road abscissa:
    ``(tyre prefix, wheel radius R in m, wheel's offset behind the front contact in m, ((run id,
    wheel angle in rad), ...))`` each. The core counts the runout angle from the distance the wheel
    has rolled since the simulation's start, so each job gets the phases shifted by its start
    abscissa (:func:`road_phased`) and by the wheel's angle in that run: a wheel that rolled to the
    start of a pass (or was lifted, or pushed back) meets the road at an angle of its own each run,
    as unknown as the run's time offset."""
    step_divisor: int = 1
    """The RK4 step is ``dt_for(fs) / step_divisor``: 2 is the same simulation at half the step (the numerics floor's
    check)."""


@dataclass(frozen=True)
class Alignment:
    speed_mps: float
    tau_s: float


def dt_for(fs_hz: float) -> float:
    """The largest step <= DT_S that divides the half acquisition window 1/(2 fs)."""
    half = 0.5 / fs_hz
    return half / math.ceil(half / DT_S - 1e-9)


def _job(variant: Variant, run: Run, al: Alignment) -> tuple[float, float, int, int]:
    """(dt, front start abscissa, acquisition start step, n samples) of one run's simulation.

    The simulation starts with the rear contact on the first road row, ``m`` whole steps before
    the recording's t = 0; sample k's window is centred on step ``m + k * 2h``.
    """
    v = al.speed_mps
    tau = al.tau_s + variant.advance_s
    dt = dt_for(run.sample_rate_hz) / variant.step_divisor
    wb = variant.model.wheelbase_m
    t_off = (run.front_wheel_start_x_m + v * tau - run.road.x_m[0] - wb) / v
    m = max(0, int(math.floor(t_off / dt)))
    x0 = run.front_wheel_start_x_m + v * tau - m * dt * v
    return dt, x0, m, run.n_samples


def simulate_many(items: Sequence[tuple[Variant, Run, Alignment]]) -> list[dict[str, np.ndarray]]:
    """Acquired sensor channels of every (variant, run, time base), sample k at the recording's row k.

    One call of the Rust core's ``acquire_batch``: the runs are simulated in parallel (rayon, GIL
    released); identical models and roads are sent once. A failed job raises its core error
    (``ParameterError`` / ``IntegrationError``).
    """
    if not items:
        return []
    keys = [_sim_key(variant, run, al) for variant, run, al in items]
    out: list[dict[str, np.ndarray] | None] = [_cached(k, run) for k, (_, run, _) in zip(keys, items)]
    todo = [i for i, o in enumerate(out) if o is None]
    if todo:
        fresh = _simulate_uncached([items[i] for i in todo])
        for i, sim in zip(todo, fresh):
            out[i] = _remember(keys[i], items[i][1], sim)
    return [_read(variant, sim) if variant.readings else sim for (variant, _, _), sim in zip(items, out)]  # type: ignore[arg-type]


def _read(variant: Variant, sim: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """The channels as the variant's sensors read them: each measurement term added to its channel (a new dict and
    arrays)."""
    from .families import READINGS

    out = dict(sim)
    for channel, reading, value, geometry in variant.readings:
        out[channel] = out[channel] + READINGS[reading](sim, channel, value, geometry)
    return out


#: The most recent simulations, key -> (the run, its channels). A fit asks the core for the same
#: model on the same time base more than once (the solver's final point again, a time base that
#: realign keeps, a Jacobian column whose step does not change the model): ~10 % of a case's
#: simulations. The channels are returned read-only, so a caller that writes into them fails
#: instead of corrupting the cache.
_SIMS: OrderedDict[tuple, tuple[Run, dict[str, np.ndarray]]] = OrderedDict()
SIM_CACHE_ENTRIES = 96


def clear_simulation_cache() -> None:
    """Forget the cached simulations (tests that must see the core simulate again)."""
    _SIMS.clear()


def road_phased(variant: Variant, run: Run, al: Alignment) -> ScooterModel:
    """The variant's model for one job: each road-referred runout phase shifted by the wheel's start abscissa and its
    angle in the run.

    h = a sin((x_road / R + delta) + phi) with x_road = x_start + rolled is
    a sin(rolled / R + phi + x_start / R + delta) (and n (x_start / R + delta) for the n-th harmonic),
    rolled being what the core counts and delta the wheel's angle in this run.
    """
    if not variant.road_phase:
        return variant.model
    _, x0, _, _ = _job(variant, run, al)
    values = {}
    for prefix, radius_m, behind_m, angles in variant.road_phase:
        x_start = x0 - behind_m
        delta = dict(angles).get(run.id, 0.0)
        for n in (1, 2):
            key = f"{prefix}runout{n}_phase_rad"
            values[key] = math.remainder(float(variant.model.get(key)) + n * (x_start / radius_m + delta), 2 * math.pi)
    return variant.model.with_values(values)


def _sim_key(variant: Variant, run: Run, al: Alignment) -> tuple:
    # The run by identity (checked on a hit: a freed run's id may be reused) and the core job itself.
    return (
        variant.model.to_json(),
        variant.road_phase,
        variant.patch_m,
        variant.sensor,
        id(run),
        _job(variant, run, al),
    )


def _cached(key: tuple, run: Run) -> dict[str, np.ndarray] | None:
    hit = _SIMS.get(key)
    if hit is None or hit[0] is not run:
        return None
    _SIMS.move_to_end(key)
    return hit[1]


def _remember(key: tuple, run: Run, sim: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    for a in sim.values():
        a.setflags(write=False)
    _SIMS[key] = (run, sim)
    while len(_SIMS) > SIM_CACHE_ENTRIES:
        _SIMS.popitem(last=False)
    return sim


def _simulate_uncached(items: Sequence[tuple[Variant, Run, Alignment]]) -> list[dict[str, np.ndarray]]:
    """One ``acquire_batch`` call for ``items`` (every one simulated)."""
    models: dict[str, int] = {}
    roads: dict[int, int] = {}
    # The patched roads stay referenced for the whole call: `roads` is keyed by their id, and the
    # cache may be cleared part-way (patch_road), after which a freed road's id can be reused by a
    # new one, which would then be simulated on the wrong road.
    kept: list[Profile] = []
    road_arrays: list[tuple[np.ndarray, np.ndarray]] = []
    jobs = []
    for variant, run, al in items:
        js = road_phased(variant, run, al).to_json()
        mi = models.setdefault(js, len(models))
        road = patch_road(run, variant.patch_m)
        kept.append(road)
        if id(road) not in roads:
            roads[id(road)] = len(road_arrays)
            road_arrays.append(
                (np.ascontiguousarray(road.x_m, dtype=float), np.ascontiguousarray(road.h_m, dtype=float))
            )
        dt, x0, m, n = _job(variant, run, al)
        jobs.append((mi, roads[id(road)], dt, al.speed_mps, x0, run.sample_rate_hz, m, n))
    sensors = [variant.sensor for variant, _, _ in items]
    out = _core.acquire_batch(
        list(models), road_arrays, jobs, sensors=sensors if any(s is not None for s in sensors) else None
    )
    return [{c: a[i] for i, c in enumerate(SENSOR_CHANNELS)} for a in out["channels"]]


def simulate_run(variant: Variant, run: Run, al: Alignment) -> dict[str, np.ndarray]:
    """Acquired sensor channels of ``run`` under ``variant``, sample k at the recording's row k."""
    return simulate_many([(variant, run, al)])[0]


def simulate_run_reference(variant: Variant, run: Run, al: Alignment) -> dict[str, np.ndarray]:
    """The same through the general one-run :func:`escooter_rs.simulate` (every step, no batching): the check of the
    batch path.

    Ideal sensors only: the sensor dynamics exist in the batch path alone (checked in the core's tests).
    """
    if variant.sensor is not None:
        raise ValueError("simulate_run_reference: sensor dynamics are only in the batch path")
    dt, x0, m, n = _job(variant, run, al)
    fs = run.sample_rate_hz
    res = simulate(
        variant.model,
        patch_road(run, variant.patch_m),
        speed_kmh=mps_to_kmh(al.speed_mps),
        duration_s=m * dt + n / fs + 0.01,
        dt_s=dt,
        output_dt_s=None,
        front_start_x_m=x0,
        acquisition_rate_hz=fs,
        acquisition_start_s=m * dt,
    )
    return {c: np.asarray(res.acquired[c][:n], dtype=float) for c in SENSOR_CHANNELS}


def reference_x_m(run: Run) -> float:
    """Abscissa half-way through the road's height changes under the front contact (the obstacle, for a block).

    The time base is fitted as (speed, time the front contact passes here): unlike (speed, tau),
    these two barely correlate, because a speed change then pivots about the event.
    """
    v = kmh_to_mps(run.speed_kmh)
    x = run.road.x_m
    sel = (x >= run.front_wheel_start_x_m) & (x <= run.front_wheel_start_x_m + v * run.n_samples / run.sample_rate_hz)
    xs, hs = x[sel], run.road.h_m[sel]
    if len(xs) < 3:
        return float(run.front_wheel_start_x_m)
    w = np.cumsum(np.abs(np.diff(hs)))
    if w[-1] <= 0:
        return float(xs[len(xs) // 2])
    return float(xs[1:][np.searchsorted(w, 0.5 * w[-1])])


def rest_bias(run: Run, n: int = DEFAULT_RULES.rest_bias_samples) -> dict[str, float]:
    """Per-channel bias from the first samples, where the scooter stands on flat ground at rest."""
    return {c: float(np.mean(y[:n])) for c, y in run.channels.items()}


def nominal_speed_range_mps(run: Run, rules: Rules = DEFAULT_RULES) -> tuple[float, float]:
    """(lowest, highest) speed a fit or re-estimate may give ``run``, m/s: ``rules.speed_nominal_span`` of nominal."""
    v_nom = kmh_to_mps(run.speed_kmh)
    return v_nom * (1 - rules.speed_nominal_span), v_nom * (1 + rules.speed_nominal_span)


def event_span_s(run: Run, speed_mps: float, rules: Rules = DEFAULT_RULES) -> float:
    """Time (s) at ``speed_mps`` from the first to the last separate road event the front contact meets during
    ``run`` (0 for one event, and for a road nobody measured). An event is a cluster of height steps larger
    than ``rules.align_event_step_m`` between nodes (an obstacle's edges); two events are separate where at
    least ``rules.align_event_gap_s`` of travel passes between them without such a step. The rear contact
    meets the same events one fixed delay later, so its span is the same.

    A continuous rough stretch is one event: along it the misalignment a speed error makes grows step by
    step, and its early part keeps the fit's gradient pointing at the right speed. Separate events jump
    from aligned to periods off with nothing in between, which is what needs a finer speed grid."""
    if run.road is None:
        return 0.0
    x, h = run.road.x_m, run.road.h_m
    x0 = run.front_wheel_start_x_m
    sel = (x >= x0) & (x <= x0 + speed_mps * run.n_samples / run.sample_rate_hz)
    xs, hs = x[sel], h[sel]
    steps = xs[1:][np.abs(np.diff(hs)) > rules.align_event_step_m] if len(xs) > 1 else xs[:0]
    if len(steps) < 2:
        return 0.0
    starts = steps[np.concatenate([[True], np.diff(steps) >= rules.align_event_gap_s * speed_mps])]
    return float(starts[-1] - starts[0]) / speed_mps


def coarse_align_many(
    items: Sequence[tuple[Variant, Run, dict[str, float], Alignment | None]], rules: Rules = DEFAULT_RULES
) -> list[Alignment]:
    """Grid on speed, offset by cross-correlation at each speed; the lowest residual wins; then finer grids
    around the winner where the run's events lie far apart.

    Without ``around``: ``rules.coarse_speed_count`` speeds over +-``rules.coarse_speed_span`` of
    nominal (13 over +-4 %); with it: ``rules.realign_speed_count`` over +-``rules.realign_speed_span``
    of its speed (7 over +-1.2 %).
    One simulation per speed (all items' grids in one batch): the residual is scored on the
    integer-lag shift, the winner keeps the sub-sample (parabolic) lag.

    A grid step of the speed shifts an event ``T`` seconds after the first by (step) x ``T``: on one block
    (``T`` ~ 0.1 s) a 0.7 % step is 0.7 ms, but over two blocks 2.5 s apart it is 17 ms, several periods of
    the impact's ringing, and the fit that follows stays in whichever valley the grid point fell in (the
    second block fitted a period off). So while (step) x (event span) exceeds ``rules.align_event_shift_s``
    the winner's neighbourhood (+- one step) is searched again, each new step shifting the last event by at
    most ``rules.align_refine_shift_s`` where ``2 rules.align_refine_half_count + 1`` speeds allow it (at most
    ``rules.align_refine_levels`` times). A run over one obstacle is never refined: its grid is left as it was.
    """
    grids = []
    for _variant, run, _, around in items:
        v0 = kmh_to_mps(run.speed_kmh)
        if around is None:
            speeds = v0 * np.linspace(
                1 - rules.coarse_speed_span, 1 + rules.coarse_speed_span, rules.coarse_speed_count
            )
        else:
            speeds = around.speed_mps * np.linspace(
                1 - rules.realign_speed_span, 1 + rules.realign_speed_span, rules.realign_speed_count
            )
            # Never further from the nominal speed than a fit may go (recalibrate.speed_bounds).
            speeds = np.clip(speeds, *nominal_speed_range_mps(run, rules))
        grids.append(speeds)
    steps = [
        (rules.coarse_speed_span if around is None else rules.realign_speed_span)
        * 2.0
        / max(1, (rules.coarse_speed_count if around is None else rules.realign_speed_count) - 1)
        for _v, _r, _b, around in items
    ]
    best = _best_on_grids(items, grids, rules)
    for _level in range(rules.align_refine_levels):
        refine: list[int] = []
        new_grids: list[np.ndarray] = []
        for i, (_variant, run, _, _) in enumerate(items):
            span = event_span_s(run, best[i][1].speed_mps, rules)
            if steps[i] * span <= rules.align_event_shift_s:
                continue
            half = min(rules.align_refine_half_count, max(2, math.ceil(steps[i] * span / rules.align_refine_shift_s)))
            grid = best[i][1].speed_mps * np.linspace(1 - steps[i], 1 + steps[i], 2 * half + 1)
            new_grids.append(np.clip(grid, *nominal_speed_range_mps(run, rules)))
            steps[i] /= half
            refine.append(i)
        if not refine:
            break
        for i, b in zip(refine, _best_on_grids([items[i] for i in refine], new_grids, rules)):
            if b[0] < best[i][0]:
                best[i] = b
    return [b[1] for b in best]


def _best_on_grids(
    items: Sequence[tuple[Variant, Run, dict[str, float], Alignment | None]],
    grids: Sequence[np.ndarray],
    rules: Rules,
) -> list[tuple[float, Alignment]]:
    """Each item's (mean squared residual, alignment) of the best speed of its grid (one simulation batch)."""
    sims = simulate_many([(it[0], it[1], Alignment(float(v), 0.0)) for it, sp in zip(items, grids) for v in sp])
    out = []
    k = 0
    for (_variant, run, bias, _), speeds in zip(items, grids):
        fs = run.sample_rate_hz
        chans = list(run.channels)
        rec = np.column_stack([run.channels[c] - bias[c] for c in chans])
        n = len(rec)
        max_lag = int(rules.max_lag_s * fs)
        lags = np.arange(-max_lag, max_lag + 1)
        m = 1 << int(np.ceil(np.log2(2 * n)))
        rec_f = np.conj(np.fft.rfft(rec, m, axis=0))
        # A recording whose approach is not quiet (a wheel's runout, a motor) has its onset read higher up
        # the first impact's rise, and the simulation's at the same share of its peak.
        fraction = onset_fraction(rec, fs, rules)
        t_rec = onset_s(rec, fs, rules.onset_quiet_s, fraction) if fraction is not None else None
        best: tuple[float, Alignment] | None = None
        for v in speeds:
            s = np.column_stack([sims[k][c] for c in chans])
            k += 1
            # rec(t) ~ sim(t + tau): correlate rec[k] with sim[k + L], via FFT over all channels.
            full = np.fft.irfft(np.sum(rec_f * np.fft.rfft(s, m, axis=0), axis=1), m)
            cc = full[lags % m]
            t_sim = onset_s(s, fs, rules.onset_quiet_s, fraction) if t_rec is not None else None
            if t_rec is not None and t_sim is not None:
                # A first impact after a quiet approach, in both: the lag must put the two onsets
                # together (within rules.onset_window_s). The cross-correlation alone can lock the front
                # impact of one onto the rear impact of the other when the model is far off.
                near = np.abs(lags / fs - (t_sim - t_rec)) <= rules.onset_window_s
                if near.any():
                    cc = np.where(near, cc, -np.inf)
            i = int(np.argmax(cc))
            frac = 0.0
            if 0 < i < len(cc) - 1 and np.isfinite(cc[i - 1]) and np.isfinite(cc[i + 1]):
                den = cc[i - 1] - 2 * cc[i] + cc[i + 1]
                frac = 0.5 * (cc[i - 1] - cc[i + 1]) / den if den != 0 else 0.0
            L = int(lags[i])
            a, b = max(0, -L), n - max(0, L)
            err = float(np.mean((rec[a:b] - s[a + L : b + L]) ** 2))
            if best is None or err < best[0]:
                best = (err, Alignment(float(v), float((L + frac) / fs)))
        assert best is not None
        out.append(best)
    return out


def _magnitude(y: np.ndarray) -> np.ndarray:
    """The channels' summed normalised magnitude of ``y`` (samples, channels), bias removed: 1 where every channel
    peaks."""
    return np.sum(np.abs(y) / (np.max(np.abs(y), axis=0) + 1e-12), axis=1)


def onset_fraction(y: np.ndarray, fs: float, rules: Rules = DEFAULT_RULES) -> float | None:
    """The share of the peak at which ``y``'s first impact is read: ``rules.onset_fraction``, or
    ``rules.onset_background_factor`` times the approach's own level where that is higher (the approach
    being the first ``rules.onset_quiet_s``), None where that leaves no clear impact above the approach.

    A periodic vibration during the approach (an out-of-round wheel) crosses a fixed share of the
    peak before the impact does, and an onset read there pulls the time base a vibration period away.
    """
    mag = _magnitude(y)
    peak = float(np.max(mag))
    n_quiet = int(rules.onset_quiet_s * fs)
    if peak <= 0 or n_quiet < 1 or len(mag) <= n_quiet:
        return rules.onset_fraction
    fraction = max(rules.onset_fraction, rules.onset_background_factor * float(np.max(mag[:n_quiet])) / peak)
    return fraction if fraction <= rules.onset_max_fraction else None


def onset_s(
    y: np.ndarray,
    fs: float,
    quiet_s: float = DEFAULT_RULES.onset_quiet_s,
    fraction: float = DEFAULT_RULES.onset_fraction,
) -> float | None:
    """Time of the first impact: where the channels' summed normalised magnitude first crosses ``fraction`` of its peak.

    ``y`` is (samples, channels) with the bias removed. Linear interpolation between samples
    gives a sub-sample time. ``None`` unless at least ``quiet_s`` of quiet approach comes first
    (a random road excites from the start: no onset).
    """
    mag = _magnitude(y)
    thr = fraction * float(np.max(mag))
    idx = np.flatnonzero(mag >= thr)
    if len(idx) == 0 or idx[0] < quiet_s * fs:
        return None
    i = int(idx[0])
    frac = (thr - mag[i - 1]) / (mag[i] - mag[i - 1]) if mag[i] > mag[i - 1] else 0.0
    return float((i - 1 + frac) / fs)
