"""Terms outside the library: the dictionary's families made fit candidates, screened, and reported.

:func:`terms` turns every family of :data:`~escooter_rs.diagnosis.families.FAMILIES` at every
place of the case into a :class:`Term`, whose ``effect`` is an ordinary library-style
:class:`~escooter_rs.diagnosis.effects.Effect` (so the selection fits it jointly with the
recalibrated parameters exactly as it fits a library effect). :func:`screen` ranks the terms by
where the residual lives, before any fit, so that only the few that can explain it are fitted;
:func:`found_entries` writes an accepted term as FORMAT.md's ``found`` entries.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np

from ..model import BiodynamicRider, ScooterModel
from .align import Alignment, Variant, simulate_many
from .case import Case, Run
from .effects import Effect, Signature, build_with
from .families import ELEMENT_PREFIX, FAMILIES, FORCE_PREFIX, READINGS, TIRE_PREFIX, WHEEL_OF, Family
from .nrmse import residual_scale
from .params import Param

#: The channels a force at a tire shows in (hubs and deck; the handlebar rides on the stem).
FORCE_CHANNELS = ("front_hub_az", "rear_hub_az", "deck_az")
#: Name part of a wheel's per-run angle parameter (``<term>.wheel_angle_rad.<run id>``).
WHEEL_ANGLE = "wheel_angle_rad"
#: Reading step of the regression screen: the reading's slope is taken at this small parameter value.
_SCREEN_STEP = 1e-3


@dataclass(frozen=True)
class Term:
    """A family at one place: its fit candidate (``effect``) and what the report needs."""

    family: Family
    place: str
    effect: Effect
    tires: tuple[str, ...]
    """The tires (``front_tyre``, ``rear_tyre``) a force term acts on; () for a measurement term."""
    channel: str = ""
    """The sensor channel a measurement term acts on."""

    @property
    def name(self) -> str:
        return self.effect.name


def wheel_radius_m(case: Case, tire: str) -> float | None:
    """The wheel's radius from the case's baseline (FORMAT.md ``front_wheel.radius_m``), None where the case has
    none."""
    section = case.baseline.get("front_wheel" if tire == "front_tyre" else "rear_wheel", {})
    r = section.get("radius_m") if isinstance(section, dict) else None
    return float(r) if isinstance(r, (int, float)) and r > 0 else None


def geometry(case: Case, channel: str) -> tuple[float, float, float]:
    """(front hub x, rear hub x, the channel's point height), m: what the measurement readings need.

    From the case's ``baseline.sensors`` (where the engineer thinks the sensors are), else the
    model's points (hubs at the wheels, deck at the origin, handlebar at its point).
    """
    m = case.model
    points = {
        "front_hub_az": (m.front_wheel.x_m, m.front_wheel.z_m),
        "rear_hub_az": (m.rear_wheel.x_m, m.rear_wheel.z_m),
        "deck_az": (0.0, 0.0),
    }
    points["handlebar_az"] = (m.handlebar.x_m, m.handlebar.z_m)
    sensors = case.baseline.get("sensors")
    if isinstance(sensors, dict):
        for c, pt in sensors.items():
            if isinstance(pt, dict) and all(isinstance(pt.get(k), (int, float)) for k in ("x_m", "z_m")):
                points[c] = (float(pt["x_m"]), float(pt["z_m"]))
    return (points["front_hub_az"][0], points["rear_hub_az"][0], points.get(channel, (0.0, 0.0))[1])


def model_values(family: Family, tire: str, p: dict[str, float]) -> dict[str, float]:
    """The core's keys (docs/model.md, "Outside-physics terms") a force family's parameters ``p`` set on ``tire``."""
    prefix = FORCE_PREFIX[tire]
    if family.depends_on == "wheel_rotation":
        # a sin(x/R + phi) = a cos(phi) sin(x/R) + a sin(phi) cos(x/R): fitted as the (sine, cosine)
        # parts, which enter linearly and have no wrap-around, reported as amplitude and phase.
        out = {}
        for n in (1, 2):
            s, c = p.get(f"runout{n}_sin_m", 0.0), p.get(f"runout{n}_cos_m", 0.0)
            out[f"{prefix}runout{n}_m"] = math.hypot(s, c)
            out[f"{prefix}runout{n}_phase_rad"] = math.atan2(c, s)
        return out
    out = {prefix + family.keys[k]: v for k, v in p.items()}
    out.update({prefix + k: v for k, v in family.fixed.items()})
    return out


def _param_name(term_name: str, fp_name: str, tire: str | None) -> str:
    return f"{term_name}.{fp_name}" + (f".{tire.split('_')[0]}" if tire else "")


def _force_term(family: Family, place: str, case: Case) -> Term:
    tires = ("front_tyre", "rear_tyre") if place == "tires" else (WHEEL_OF.get(place, place),)
    radius = {t: wheel_radius_m(case, t) or 0.1 for t in tires}
    name = f"{family.name}@{place}"
    params: list[Param] = []
    keyed: list[tuple[str, str, str | None]] = []  # (fitted name, family parameter, tire or None for shared)
    for fp in family.params:
        for t in tires if (fp.per_tire and len(tires) > 1) else (None,):
            n = _param_name(name, fp.name, t)
            params.append(Param(n, fp.starts[0], fp.lo, fp.hi, fp.unit, fp.label))
            keyed.append((n, fp.name, t))
    # A wheel's angle where each run starts is that run's own (as its time offset is): one per run and
    # wheel, fitted on that run only; the harmonics' amplitudes and phases are the wheel's, shared.
    angles: dict[str, list[tuple[str, str]]] = {t: [] for t in tires}
    if family.depends_on == "wheel_rotation":
        for t in tires:
            for r in case.runs:
                n = _param_name(name, f"{WHEEL_ANGLE}.{r.id}", t if len(tires) > 1 else None)
                params.append(
                    Param(
                        n,
                        0.0,
                        -2 * math.pi,
                        2 * math.pi,
                        "rad",
                        f"the wheel's angle in run {r.id}",
                        run=r.id,
                        scale=1.0,
                    )
                )
                angles[t].append((r.id, n))
    grids = [[(n, s) for s in next(fp.starts for fp in family.params if fp.name == f)] for n, f, _ in keyed]
    # Per-tire parameters start alike on both tires (the grid over one tire's starts, not their product).
    by_family: dict[str, list[list[tuple[str, float]]]] = {}
    for (_n, f, _), g in zip(keyed, grids):
        by_family.setdefault(f, []).append(g)
    axes = [[dict(pair) for pair in zip(*gs)] for gs in by_family.values()]
    starts = [{k: v for d in combo for k, v in d.items()} for combo in itertools.product(*axes)]
    at_rest = {n: 0.0 for t in tires for _, n in angles[t]}
    starts = [dict(st, **at_rest) for st in starts]

    def extend(m: ScooterModel, p: dict[str, float]) -> Variant:
        values: dict[str, float] = {}
        for t in tires:
            own = {f: p[n] for n, f, tt in keyed if tt in (t, None)}
            values.update(model_values(family, t, own))
        # A wheel's runout phase is referred to the road abscissa, turned by the wheel's angle in each run.
        phase = (
            tuple(
                (
                    TIRE_PREFIX[t],
                    radius[t],
                    0.0 if t == "front_tyre" else m.wheelbase_m,
                    tuple((rid, p[n]) for rid, n in angles[t]),
                )
                for t in tires
            )
            if family.depends_on == "wheel_rotation"
            else ()
        )
        return Variant(m.with_values(values), road_phase=phase)

    effect = Effect(
        name=name,
        params=params,
        starts=starts,
        applies=lambda m: True,
        extend=extend,
        physics=family.meaning,
        shows=f"depends on the {family.depends_on.replace('_', ' ')} at {place.replace('_', ' ')}",
        signature=Signature(frozenset(FORCE_CHANNELS), None, (0.0, 1e9)),
        evidence=None,
    )
    return Term(family, place, effect, tires)


def _measurement_term(family: Family, channel: str, geom: tuple[float, float, float]) -> Term:
    name = f"{family.name}@sensor:{channel}"
    fp = family.params[0]
    pname = _param_name(name, fp.name, None)

    def extend(m: ScooterModel, p: dict[str, float]) -> Variant:
        return Variant(m, readings=((channel, family.measurement, p[pname], geom),))

    effect = Effect(
        name=name,
        params=[Param(pname, fp.starts[0], fp.lo, fp.hi, fp.unit, fp.label)],
        starts=[{pname: s} for s in fp.starts],
        applies=lambda m: True,
        extend=extend,
        physics=family.meaning,
        shows=f"one sensor, {channel}: its reading depends on the {family.depends_on.replace('_', ' ')}",
        signature=Signature(frozenset({channel}), None, (0.0, 1e9)),
        evidence=None,
    )
    return Term(family, f"sensor:{channel}", effect, (), channel)


def has_element(model: ScooterModel, place: str) -> bool:
    """Whether ``model`` has the linear element at ``place``: a biodynamic rider's legs, its hands, a compliant stem."""
    rider = model.rider
    if place == "rider":
        return isinstance(rider, BiodynamicRider)
    if place == "hands":
        return isinstance(rider, BiodynamicRider) and rider.hand_arm is not None
    return model.handlebar_flex is not None


def terms(case: Case, families: tuple[Family, ...] = FAMILIES) -> list[Term]:
    """Every family at every place the case has (a runout needs the wheel's radius; a sensor term, its channel)."""
    out = []
    for fam in families:
        for place in fam.places:
            if place == "sensor:*":
                out += [_measurement_term(fam, c, geometry(case, c)) for c in case.channels]
            elif fam.depends_on == "wheel_rotation" and wheel_radius_m(case, WHEEL_OF[place]) is None:
                continue
            elif place in ELEMENT_PREFIX and not has_element(case.model, place):
                continue
            else:
                out.append(_force_term(fam, place, case))
    return out


def _channel_weights(run: Run) -> dict[str, float]:
    """Each channel's weight in the fit's cost (:func:`nrmse.residual_scale`)."""
    return {c: 1.0 / residual_scale(y) for c, y in run.channels.items()}


def _weighted_residuals(runs: list[Run], sims: dict, bias: dict) -> dict[tuple[str, str], np.ndarray]:
    """Per (run, channel) the residual weighted as in the fit (its squares sum to the cost's share)."""
    out = {}
    for r in runs:
        w = _channel_weights(r)
        for c, y in r.channels.items():
            out[(r.id, c)] = (y - sims[r.id][c] - bias.get(c, 0.0)) * w[c]
    return out


def wheel_positions_m(run: Run, al: Alignment, tire: str, wheelbase_m: float) -> np.ndarray:
    """Distance the wheel has rolled at each sample (FORMAT.md time base; the rear wheel one wheelbase behind), m."""
    t = np.arange(run.n_samples) / run.sample_rate_hz
    x = run.front_wheel_start_x_m + al.speed_mps * (t + al.tau_s)
    return x if tire == "front_tyre" else x - wheelbase_m


def screen(
    term: Term,
    case: Case,
    runs: list[Run],
    sims: dict,
    bias: dict,
    align: dict[str, Alignment],
    reference: tuple[list[Effect], dict[str, float]],
) -> tuple[float, dict[str, float]]:
    """(share of the fit runs' residual energy the term can explain before any fit, a start read off it).

    ``wheel_rotation``: the residual's least-squares projection, per run and channel, on the first two
    harmonics of the wheel's rotation (a runout drives the scooter at the wheel's revolution frequency
    and twice it); ``regression``: the channel residual's regression on the term's reading (exact for
    a measurement term: it is linear in its parameter), whose coefficient is the start; ``response``: the
    residual's projection on the term's own simulated response (:func:`response_screen`). ``reference`` is
    the model the residual is of: ``(effects, parameters)``.
    """
    e = _weighted_residuals(runs, sims, bias)
    total = sum(float(np.sum(v**2)) for v in e.values()) or 1.0
    fam = term.family
    if fam.screen == "regression":
        num = den = 0.0
        for r in runs:
            if term.channel not in r.channels:
                continue
            w = _channel_weights(r)[term.channel]
            geom = geometry(case, term.channel)
            g = READINGS[fam.measurement](sims[r.id], term.channel, _SCREEN_STEP, geom) / _SCREEN_STEP * w
            num += float(np.dot(e[(r.id, term.channel)], g))
            den += float(np.dot(g, g))
        if den <= 0:
            return 0.0, {}
        fp = fam.params[0]
        beta = float(np.clip(num / den, fp.lo, fp.hi))
        return num * num / den / total, {term.effect.params[0].name: beta}
    if fam.screen == "wheel_rotation":
        tire = term.tires[0]
        radius = wheel_radius_m(case, tire)
        assert radius is not None
        explained = 0.0
        for r in runs:
            x = wheel_positions_m(r, align[r.id], tire, case.model.wheelbase_m)
            basis = np.column_stack([f(n * x / radius) for n in (1, 2) for f in (np.sin, np.cos)])
            for c in r.channels:
                y = e[(r.id, c)]
                coef, *_ = np.linalg.lstsq(basis, y, rcond=None)
                explained += float(np.sum((basis @ coef) ** 2))
        return explained / total, {}
    return response_screen(term, case, runs, sims, bias, align, reference)


#: Share of a parameter's upper bound a probe takes where the term's start leaves it off (a zero start).
_PROBE_SHARE = 0.1


def _probes(term: Term) -> list[dict[str, float]]:
    """The points a response screen simulates the term at: its starts, each parameter that a start leaves at
    zero (the term off, e.g. a drift rate) moved to a tenth of its upper bound instead."""
    out = []
    for st in term.effect.starts:
        probe = dict(st)
        for q in term.effect.params:
            if q.run is None and probe.get(q.name, q.x0) == 0.0:
                probe[q.name] = _PROBE_SHARE * q.hi
        if probe not in out:
            out.append(probe)
    return out


#: The recalibrated factors that act at each place a force term may take: the screen judges a term on what
#: its response adds beyond what these already do (params.BASELINE_FACTORS; rider_k with the standing rider).
FACTORS_AT = {
    "front_tyre": ("tire_front_k", "tire_front_c"),
    "rear_tyre": ("tire_rear_k", "tire_rear_c"),
    "rider": ("rider_k",),
}
#: Relative step of a factor's response in the screen (the response stays linear).
_FACTOR_STEP = 0.02


def response_screen(
    term: Term,
    case: Case,
    runs: list[Run],
    sims: dict,
    bias: dict,
    align: dict[str, Alignment],
    reference: tuple[list[Effect], dict[str, float]],
) -> tuple[float, dict[str, float]]:
    """A model term's screen: (share of the residual energy its own response can explain, the probe that does).

    The term is simulated in the reference model at each probe (:func:`_probes`); g, the change of every
    weighted channel it makes, is the shape the term's force gives the recordings, and the residual e's
    least-squares projection on it explains (e.g)^2 / (g.g) of the residual's energy. A term whose
    parameters cannot be negative (a friction force, the stiffness of a stop) may only add its response
    (e.g > 0), else the term would have to act the other way. Each family is judged on the response its
    own law makes, so friction, a stop and a cubic stiffness are told apart before any fit. A single-
    parameter term's start is its probe scaled by the projection's coefficient.

    Only what the response adds beyond the recalibrated factors at the term's places (:data:`FACTORS_AT`)
    counts: g is taken orthogonal to those factors' own responses before the projection. A tyre whose
    stiffness drifts during a run changes the run's mean stiffness as well, which the recalibration has
    already fitted; unprojected, that common part made the drift's response look unlike its residual
    (2 % of it where the drift explains most).
    """
    effects, p_ref = reference
    build = build_with(case.model, list(effects) + [term.effect])
    probes = _probes(term)
    factors = [n for place in term.tires for n in FACTORS_AT.get(place, ()) if n in p_ref]
    items = [(build(dict(p_ref, **st)), r, align[r.id]) for st in probes for r in runs]
    ref_build = build_with(case.model, list(effects))
    items += [
        (ref_build(dict(p_ref, **{n: p_ref[n] * (1 + _FACTOR_STEP)})), r, align[r.id]) for n in factors for r in runs
    ]
    out = simulate_many(items)
    e = _weighted_residuals(runs, sims, bias)
    total = sum(float(np.sum(v**2)) for v in e.values()) or 1.0
    weights = {r.id: _channel_weights(r) for r in runs}

    def change(k: int) -> np.ndarray:
        """The weighted change of every fit-run channel that simulation block ``k`` makes, as one vector."""
        return np.concatenate(
            [
                (out[k * len(runs) + j][c] - sims[r.id][c]) * weights[r.id][c]
                for j, r in enumerate(runs)
                for c in r.channels
            ]
        )

    ev = np.concatenate([e[(r.id, c)] for r in runs for c in r.channels])
    basis = np.column_stack([change(len(probes) + m) for m in range(len(factors))]) if factors else None
    if basis is not None:
        q_basis, _ = np.linalg.qr(basis)
    signed = any(q.lo < 0 for q in term.effect.params if q.run is None)
    best: tuple[float, dict[str, float]] = (0.0, {})
    for i, st in enumerate(probes):
        g = change(i)
        if basis is not None:
            g = g - q_basis @ (q_basis.T @ g)
        num, den = float(np.dot(ev, g)), float(np.dot(g, g))
        if den <= 0 or not (signed or num > 0):
            continue
        share = num * num / den / total
        if share > best[0]:
            start = dict(st)
            if len(term.family.params) == 1:
                # One amplitude (on each tire alike): the projection's coefficient scales it.
                for q in term.effect.params:
                    start[q.name] = float(np.clip(st[q.name] * num / den, q.lo, q.hi))
            best = (share, start)
    return best


#: Runout of the unit responses that :func:`runout_start` regresses on, m (small: the response stays linear).
_UNIT_RUNOUT_M = 1e-4


def runout_start(
    term: Term,
    case: Case,
    runs: list[Run],
    sims: dict,
    bias: dict,
    align: dict[str, Alignment],
    reference: tuple[list[Effect], dict[str, float]],
) -> dict[str, float]:
    """A wheel-rotation term's start read off the residual: each run's best runout, by linear least squares.

    ``reference`` is the model the residual is of: ``(effects, parameters)``. The response to a small
    runout is linear in its (sine, cosine) parts, so four simulations per run (each part of each
    harmonic at :data:`_UNIT_RUNOUT_M`) and a regression of that run's weighted residual on them give
    the run's amplitudes A_n and phases psi_n. The wheel's angle in run r is read off the larger
    harmonic (delta_r = psi_n / n), the shared amplitude is the mean of the runs', and the other
    harmonic's shared part the mean of its runs' parts turned back by n delta_r.
    """
    effects, p_ref = reference
    build = build_with(case.model, list(effects) + [term.effect])
    base = dict(p_ref, **{q.name: q.x0 for q in term.effect.params})
    parts = [_param_name(term.name, f"runout{n}_{f}_m", None) for n in (1, 2) for f in ("sin", "cos")]
    items = [(build(dict(base, **{nm: _UNIT_RUNOUT_M})), r, align[r.id]) for nm in parts for r in runs]
    out = simulate_many(items)
    e = _weighted_residuals(runs, sims, bias)
    coef: dict[str, np.ndarray] = {}
    for j, r in enumerate(runs):
        cols = []
        w = _channel_weights(r)
        for i in range(len(parts)):
            unit = out[i * len(runs) + j]
            cols.append(np.concatenate([(unit[c] - sims[r.id][c]) * w[c] / _UNIT_RUNOUT_M for c in r.channels]))
        y = np.concatenate([e[(r.id, c)] for c in r.channels])
        coef[r.id] = np.linalg.lstsq(np.column_stack(cols), y, rcond=None)[0]
    z = {r.id: (complex(coef[r.id][0], coef[r.id][1]), complex(coef[r.id][2], coef[r.id][3])) for r in runs}
    lead = 0 if sum(abs(v[0]) ** 2 for v in z.values()) >= sum(abs(v[1]) ** 2 for v in z.values()) else 1
    delta = {rid: float(np.angle(v[lead])) / (lead + 1) for rid, v in z.items()}
    start: dict[str, float] = {}
    by_name = {q.name: q for q in term.effect.params}
    for n in (0, 1):
        shared = (
            np.mean([v[n] * np.exp(-1j * (n + 1) * delta[rid]) for rid, v in z.items()])
            if n != lead
            else np.mean([abs(v[n]) for v in z.values()])
        )
        for k, part in enumerate((complex(shared).real, complex(shared).imag)):
            q = by_name[parts[2 * n + k]]
            start[q.name] = float(np.clip(part, q.lo, q.hi))
    for q in term.effect.params:
        if q.run is not None:
            # A run outside ``runs`` (the held-out one) keeps its angle's start: its validation scans it.
            start[q.name] = delta.get(q.run, q.x0)
    return start


def readings_of(term: Term, params: dict[str, float]) -> dict[str, dict[str, float]]:
    """Per place (each tire of a force term, or the sensor), the family's parameters in SI from the fitted ones."""
    out: dict[str, dict[str, float]] = {}
    places = [t if term.family.depends_on != "wheel_rotation" else term.place for t in term.tires] or [term.place]
    for place, tire in zip(places, term.tires or (None,)):
        own: dict[str, float] = {}
        for q in term.effect.params:
            fam_name = q.name[len(term.name) + 1 :].split(".")[0]
            suffix = q.name.rsplit(".", 1)[-1]
            if tire is None or suffix == fam_name or suffix == tire.split("_")[0]:
                own[fam_name] = params[q.name]
        out[place] = own
    return out


def si_parameters(
    term: Term, own: dict[str, float], sigma: dict[str, float], tire: str | None, case: Case
) -> tuple[dict[str, float], dict[str, float]]:
    """The law's parameters in SI units (a runout as amplitude and phase, with the wheel's radius) and their sigma."""
    fam = term.family
    if fam.depends_on == "wheel_rotation":
        vals: dict[str, float] = {}
        sig: dict[str, float] = {}
        for n in (1, 2):
            s, c = own.get(f"runout{n}_sin_m", 0.0), own.get(f"runout{n}_cos_m", 0.0)
            ss, sc = sigma.get(f"runout{n}_sin_m", float("nan")), sigma.get(f"runout{n}_cos_m", float("nan"))
            a = math.hypot(s, c)
            vals[f"runout{n}_m"] = a
            vals[f"runout{n}_phase_rad"] = math.atan2(c, s)
            sig[f"runout{n}_m"] = math.sqrt((s * ss) ** 2 + (c * sc) ** 2) / a if a > 0 else max(ss, sc)
            sig[f"runout{n}_phase_rad"] = math.sqrt((c * ss) ** 2 + (s * sc) ** 2) / (a * a) if a > 0 else float("nan")
        radius = wheel_radius_m(case, tire or term.tires[0])
        if radius is not None:
            vals["R_m"] = radius
        return vals, sig
    return dict(own) | {k: v for k, v in fam.fixed.items()}, {k: sigma[k] for k in own if k in sigma}


def term_curve(fam: Family, si: dict[str, float]) -> tuple[np.ndarray, np.ndarray, str, str]:
    """(x, y, x label, y label): a found term (its family, its SI parameters) against its variable, for the report's
    plot."""
    if fam.depends_on == "wheel_rotation":
        phi = np.linspace(0.0, 2 * math.pi, 361)
        h = si.get("runout1_m", 0.0) * np.sin(phi + si.get("runout1_phase_rad", 0.0)) + si.get(
            "runout2_m", 0.0
        ) * np.sin(2 * phi + si.get("runout2_phase_rad", 0.0))
        return np.degrees(phi), 1e3 * h, "wheel angle x/R (deg)", "extra road height (mm)"
    if fam.depends_on == "deflection_rate":
        v = np.linspace(-0.2, 0.2, 401)
        return (
            v,
            si.get("friction_n", 0.0) * np.tanh(v / fam.fixed.get("friction_v0_mps", 0.01)),
            "deflection rate d' (m/s)",
            "force (N)",
        )
    if fam.depends_on == "deflection":
        d = np.linspace(0.0, 0.03, 301)
        if "cubic_n_per_m3" in si:
            return 1e3 * d, si["cubic_n_per_m3"] * d**3, "tire deflection d (mm)", "extra force (N)"
        return (
            1e3 * d,
            si.get("bump_stop_n_per_m", 0.0) * np.maximum(0.0, d - si.get("bump_stop_gap_m", 0.0)),
            "tire deflection d (mm)",
            "extra force (N)",
        )
    if fam.depends_on == "time":
        t = np.linspace(0.0, 10.0, 101)
        return t, 1 + si.get("stiffness_drift_per_s", 0.0) * t, "time from the run's start (s)", "stiffness factor"
    a = np.linspace(-200.0, 200.0, 401)
    k = next(iter(si.values()), 0.0)
    if fam.measurement == "pitch_offset":
        return a, k * a, "pitch acceleration (rad/s^2)", "extra reading (m/s^2)"
    if fam.measurement == "tilt":
        return a, math.sin(k) * a, "fore-aft acceleration (m/s^2)", "extra reading (m/s^2)"
    return a, k * a, "vertical acceleration (m/s^2)", "extra reading (m/s^2)"


#: Share of the larger tyre's force parameter the other tyre's must reach to be reported as well.
_SECOND_PLACE_SHARE = 0.2


def found_entries(
    term: Term, params: dict[str, float], sigma: dict[str, float], fit: dict[str, list[float]], case: Case
) -> list[dict]:
    """FORMAT.md ``found`` entries of an accepted term: one per place it is resolved at.

    A force term on both tires gives an entry for each tire whose force parameter is at least twice its
    sigma and a fifth of the larger one's (and the larger one always): a friction fitted on both tires and
    found on one is reported there. The Gauss-Newton sigma is optimistic (the residual's samples are
    correlated), so it alone would report a tyre the fit barely moved (a drift of -0.3 %/s +- 0.008 on the
    front beside -6.2 %/s on the rear).
    """
    fam = term.family
    per_place = readings_of(term, params)
    sig_place = readings_of(term, {k: sigma.get(k, float("nan")) for k in params})
    main = fam.params[0].name
    entries = []
    for i, (place, own) in enumerate(per_place.items()):
        tire = term.tires[i] if term.tires else None
        si, si_sigma = si_parameters(term, own, sig_place[place], tire, case)
        entries.append((place, si, si_sigma, abs(own.get(main, 0.0)), sig_place[place].get(main, float("nan"))))
    biggest = max(e[3] for e in entries) if entries else 0.0
    out = []
    for place, si, si_sigma, size, s in entries:
        if size < biggest and not (math.isfinite(s) and size >= 2 * s and size >= _SECOND_PLACE_SHARE * biggest):
            continue
        reading = {
            rd.label: f"{si[rd.param] * rd.scale:.4g} {rd.unit}"
            + (
                f" +- {si_sigma[rd.param] * rd.scale:.2g}"
                if math.isfinite(si_sigma.get(rd.param, float("nan")))
                else ""
            )
            for rd in fam.readings
            if rd.param in si
        }
        if fam.measurement == "pitch_offset" and term.channel:
            # At constant speed a tilt reads the same regressor (dx = -h sin(alpha)): give its reading too.
            h = geometry(case, term.channel)[2]
            dx = si.get(fam.params[0].name, 0.0)
            if h != 0 and abs(dx / h) <= 1:
                reading["or a tilt in the pitch plane (the same reading at constant speed)"] = (
                    f"{math.degrees(math.asin(-dx / h)):.3g} deg"
                )
        out.append(
            {
                "where": place,
                "depends_on": fam.depends_on,
                "family": fam.name,
                "name": fam.physical_name,
                "law": fam.law,
                "parameters": {k: _round(v) for k, v in si.items()},
                "sigma": {k: _round(v) for k, v in si_sigma.items()},
                "reading": reading,
                "meaning": fam.meaning,
                "fit": fit,
            }
        )
        if fam.depends_on == "wheel_rotation":
            out[-1]["wheel_angle_per_run_rad"] = {
                q.run: _round(params[q.name]) for q in term.effect.params if q.run is not None and q.name in params
            }
    return out


def _round(v: float) -> float | None:
    return float(f"{v:.5g}") if math.isfinite(v) else None
