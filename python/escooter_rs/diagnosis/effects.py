"""The library of physics a baseline can leave out, each as a model extension with few parameters.

Each effect turns (baseline model, recalibrated factors, its own parameters) into a
:class:`Variant`. ``starts`` is a small grid of starting points: the fit begins from
the best of them, because mode frequencies make the residual multimodal. Each effect also
carries its :class:`Signature` (where in the located residual it should show) and, where the
recordings can prove it directly, its evidence test. Adding an effect is one entry in
:data:`LIBRARY`; an entry without a signature is refused when it is built.
"""

from __future__ import annotations

import dataclasses
import functools
import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ..model import BiodynamicRider, HandArm, HandlebarFlex, RigidPart, ScooterModel, Tire, biodynamic_rider
from ..simulation import SENSOR_CHANNELS
from .align import Variant
from .case import Case
from .locate import WINDOWS
from .nrmse import residual_scale
from .params import Param, apply_baseline
from .rules import Rules

HUBS = ("front_hub_az", "rear_hub_az")


@dataclass(frozen=True)
class Signature:
    """Where an effect's residual should sit among the located regions (docs/diagnosis.md section 5).

    ``channels`` / ``windows``: the sensor channels and event windows (``locate.WINDOWS``) it shows
    in, ``None`` meaning every one (said explicitly, never a default); ``band_hz``: the frequency
    range a region's dominant band must lie inside.
    """

    channels: frozenset[str] | None
    windows: frozenset[str] | None
    band_hz: tuple[float, float]

    def __post_init__(self) -> None:
        if self.channels is not None and not set(self.channels) <= set(SENSOR_CHANNELS):
            raise ValueError(
                f"Signature.channels: unknown channel(s) {sorted(set(self.channels) - set(SENSOR_CHANNELS))} (known: "
                f"{', '.join(SENSOR_CHANNELS)})"
            )
        if self.windows is not None and not set(self.windows) <= set(WINDOWS):
            raise ValueError(
                f"Signature.windows: unknown window(s) {sorted(set(self.windows) - set(WINDOWS))} (known: "
                f"{', '.join(WINDOWS)})"
            )
        lo, hi = self.band_hz
        if not 0 <= lo < hi:
            raise ValueError(f"Signature.band_hz = {self.band_hz!r}: need 0 <= low < high")

    def matches(self, region: dict) -> bool:
        return (
            (self.channels is None or region["channel"] in self.channels)
            and (self.windows is None or region["event"] in self.windows)
            and region["band_hz"][0] >= self.band_hz[0]
            and region["band_hz"][1] <= self.band_hz[1]
        )


@dataclass(frozen=True)
class Evidence:
    """What an effect's evidence test found in the recordings themselves (not in a fit)."""

    decisive: bool
    """The recordings show the effect unmistakably: its signature score counts in full."""
    findings: tuple[str, ...]
    """One phrase per finding, for the explanation."""
    summary: str = ""
    """What the findings mean, appended after them."""


@dataclass(frozen=True, kw_only=True)
class Effect:
    name: str
    params: list[Param]
    starts: list[dict[str, float]]
    applies: Callable[[ScooterModel], bool]
    extend: Callable[[ScooterModel, dict[str, float]], Variant]
    physics: str
    """What the effect is, in a phrase."""
    shows: str
    """How it shows in the recordings, in a phrase."""
    signature: Signature
    """Where it should show among the located regions (required: a forgotten signature is an error, not
    match-everything)."""
    evidence: Callable[[Case, dict[str, float], Rules], Evidence] | None
    """Its test on the recordings themselves, (case, per-channel bias, rules) -> :class:`Evidence`; None: the signature
    is the only prior evidence."""
    data_starts: Callable[[list, dict, dict], list[dict[str, float]]] | None = None
    """Extra starting points read off the recalibrated residual: (runs, sims, bias) -> starts."""
    reading: Callable[[dict[str, float]], str] | None = None
    """Its fitted parameters in physical words, params -> phrase; None: each parameter's label, value and unit."""
    descriptor_note: str = ""
    """What the profile-independent descriptor (roads nobody measured) cannot tell of its parameters, if anything."""

    def __post_init__(self) -> None:
        if not isinstance(self.signature, Signature):
            raise TypeError(
                f"effect {self.name!r}: signature must be a Signature (channels, windows, band), got {self.signature!r}"
            )
        names = [p.name for p in self.params]
        for s in self.starts:
            if set(s) != set(names):
                raise ValueError(f"effect {self.name!r}: start {s!r} must set exactly its parameters {names}")

    def describe(self, params: dict[str, float]) -> str:
        """The fitted effect in a phrase (its ``reading`` of ``params``); every text about an effect comes from it."""
        if self.reading is not None:
            return self.reading(params)
        return ", ".join(
            f"{q.label or q.name} {params[q.name]:.4g}{' ' + q.unit if q.unit else ''}"
            for q in self.params
            if q.name in params
        )

    def signature_score(self, regions: list[dict], case: Case, bias: dict[str, float], rules: Rules) -> float:
        """Share of the recalibrated residual where the signature says the effect should be (0-1); 1 with decisive
        evidence."""
        if self.evidence is not None and self.evidence(case, bias, rules).decisive:
            return 1.0
        return float(sum(g["share_of_residual"] for g in regions if self.signature.matches(g)))


def free_fall_s(y: np.ndarray, fs: float, rules: Rules) -> float:
    """Time a (bias-removed) hub channel reads below the free-fall threshold, s."""
    return float((y < rules.free_fall_ms2).sum()) / fs


def _airborne(case: Case, bias: dict[str, float], rules: Rules) -> Evidence:
    """Lift-off's evidence: a hub reading free fall (-g, gravity removed) for ``rules.free_fall_min_s`` or longer."""
    found = []
    for r in case.runs:
        for c in HUBS:
            if c in r.channels:
                s = free_fall_s(r.channels[c] - bias.get(c, 0.0), r.sample_rate_hz, rules)
                if s >= rules.free_fall_min_s:
                    found.append(
                        f"{r.id} {c.split('_')[0]} hub about {1000 * s:.0f} ms below {rules.free_fall_ms2:g} m/s^2"
                    )
    return Evidence(
        bool(found),
        tuple(found),
        "the wheel was airborne (free fall reads -9.81 m/s^2), while the bilateral baseline's tyre pulled it back down",
    )


def _liftoff(m: ScooterModel, p: dict[str, float]) -> Variant:
    return Variant(m.with_contact("unilateral"))


def _quadratic(m: ScooterModel, p: dict[str, float]) -> Variant:
    """F = a1 d + a2 d^2 with the same static tangent stiffness as the (recalibrated) linear tyre.

    ``hardening`` h is the quadratic term's share of that tangent stiffness k at the static
    deflection d0: a1 = (1 - h) k and 2 a2 d0 = h k, so F(d0) = static load gives
    d0 = load / (k (1 - h/2)). h = 0 is the linear tyre, h -> 1 a purely quadratic one. Keeping
    the tangent (what a bench test of the baseline's tyre measures, and what the recalibration
    already fitted through the hop frequency) makes h a direction of its own in the fit: a
    curvature parameter on top of the linear a1 = k instead would have to be traded against
    the stiffness factor, whose bounds then block the fit.
    """
    loads = m.info().static_load_n
    h = p["hardening"]
    tires = []
    for t, load in ((m.tire_front, loads[0]), (m.tire_rear, loads[1])):
        k = float(t.k_n_per_m)
        d0 = load / (k * (1 - 0.5 * h))
        tires.append(Tire("quadratic", t.c_ns_per_m, t.contact, a1_n_per_m=(1 - h) * k, a2_n_per_m2=h * k / (2 * d0)))
    return Variant(m.replace(tire_front=tires[0], tire_rear=tires[1]))


#: Shortest contact patch the enveloping effect may fit, m.
MIN_PATCH_M = 0.005


def _enveloping(m: ScooterModel, p: dict[str, float]) -> Variant:
    return Variant(m, patch_m=p["patch_length_m"])


@functools.lru_cache(maxsize=64)
def _table4_rider(mass_kg: float) -> BiodynamicRider:
    """Seed 000's 2-DOF rider of ``mass_kg`` without ankle and hands, built once per mass (the
    diagnosis builds a model per Jacobian column; the rider is frozen, so one instance serves all)."""
    return biodynamic_rider(mass_kg, ankle=False, hands=False)


def _biodynamic(m: ScooterModel, p: dict[str, float]) -> Variant:
    """Seed 000's 2-DOF rider (Table 4 x mass) with its modes scaled in frequency and damping ratio.

    ``rider_freq_scale`` f scales both springs by f^2 (every mode's frequency by f) and
    ``rider_zeta_scale`` z the dampers by f z (every damping ratio by z). The two act on different
    features of the response, where (k scale, c scale) both moved the damping ratio.
    """
    assert isinstance(m.rider, RigidPart)
    r = _table4_rider(m.rider.mass_kg)
    f, z = p["rider_freq_scale"], p["rider_zeta_scale"]
    r = dataclasses.replace(
        r,
        k_a_n_per_m=r.k_a_n_per_m * f * f,
        k_b_n_per_m=r.k_b_n_per_m * f * f,
        c_a_ns_per_m=r.c_a_ns_per_m * f * z,
        c_b_ns_per_m=r.c_b_ns_per_m * f * z,
    )
    return Variant(m.replace(rider=r))


def _hand_arm(m: ScooterModel, p: dict[str, float]) -> Variant:
    """Seed 000 Table 3's hands: a vertical spring-damper (k_C, c_C) between the handlebar point and
    the rider's upper mass, and a fore-aft one (k_D, c_D) resisting the handlebar's fore-aft motion.

    The baseline's 2-DOF rider has no pitch: it stays upright and moves fore and aft with its feet,
    so the fore-aft element acts on the handlebar's fore-aft displacement relative to the deck,
    ``z_h theta`` (the core's ``HandArm`` without a rider pitch DOF): a pitch spring-damper
    ``k_D z_h^2``, ``c_D z_h^2`` on the scooter. Its damping is what shows: c_D = 125 N s/m of
    Table 3 at z_h = 1 m more than doubles the tyres' pitch damping of a biodynamic baseline's
    light frame.
    """
    assert isinstance(m.rider, BiodynamicRider)
    ha = HandArm(
        p["hand_k_n_per_m"], p["hand_c_ns_per_m"], p["hand_kx_n_per_m"], p["hand_cx_ns_per_m"], HAND_SHOULDER_M
    )
    return Variant(m.replace(rider=dataclasses.replace(m.rider, hand_arm=ha)))


#: Shoulder height the core's HandArm requires (> 0); without a rider pitch DOF it does not enter the model.
HAND_SHOULDER_M = 1.4
#: Seed 000 Table 3: k_D / k_C = 2000 / 800 and c_D / c_C = 125 / 40, the fore-aft starts' ratios.
TABLE3_KX_PER_K = 2.5
TABLE3_CX_PER_C = 3.125


def _frame_flex(m: ScooterModel, p: dict[str, float]) -> Variant:
    w = 2 * math.pi * p["flex_hz"]
    mh = p["handlebar_mass_kg"]
    return Variant(m.replace(handlebar_flex=HandlebarFlex(mh, mh * w * w, 2 * p["flex_zeta"] * mh * w)))


#: Relative spread of the frequency starts around the residual's spectral peak; the basin of a mode
#: with damping ratio zeta is about +-zeta * f wide (its half-power bandwidth), a few per cent.
FLEX_START_SPREAD = (0.98, 1.0, 1.02)


def residual_peak_hz(runs, sims: dict, bias: dict, channel: str, lo_hz: float, hi_hz: float) -> float | None:
    """Frequency of the largest peak in [lo_hz, hi_hz] of ``channel``'s residual power, summed over runs.

    Each run's residual (recording - simulation - bias, weighted as in the fit) is Hann-windowed
    and zero-padded 16 x, so the peak is located to a small fraction of the 1 / T resolution.
    """
    total = None
    grid = np.linspace(lo_hz, hi_hz, int(20 * (hi_hz - lo_hz)) + 1)
    for r in runs:
        y = r.channels.get(channel)
        if y is None or r.id not in sims:
            continue
        e = (y - sims[r.id][channel] - bias.get(channel, 0.0)) / residual_scale(y)
        e = (e - e.mean()) * np.hanning(len(e))
        n = 16 * len(e)
        spec = np.abs(np.fft.rfft(e, n)) ** 2
        f = np.fft.rfftfreq(n, 1 / r.sample_rate_hz)
        if f[-1] < lo_hz:
            continue
        part = np.interp(grid, f, spec, right=0.0)
        total = part if total is None else total + part
    if total is None or not np.any(total > 0):
        return None
    return float(grid[int(np.argmax(total))])


def _flex_starts(runs, sims: dict, bias: dict) -> list[dict[str, float]]:
    """Starts at the handlebar residual's spectral peak: a lightly damped mode's basin is too narrow for a fixed
    grid."""
    f = residual_peak_hz(runs, sims, bias, "handlebar_az", 10.0, 90.0)
    if f is None:
        return []
    return [
        {"flex_hz": min(90.0, max(10.0, f * s)), "flex_zeta": 0.03, "handlebar_mass_kg": m}
        for s in FLEX_START_SPREAD
        for m in (0.2, 0.5)
    ]


def _quiet_sigma(e: np.ndarray, n: int = 50) -> float:
    """Standard deviation of the quietest ``n``-sample stretch (the noise, where the model fits)."""
    w = np.lib.stride_tricks.sliding_window_view(e, min(len(e), n))[::10]
    return float(np.min(np.std(w, axis=1)))


def sensor_gain_estimate(runs, sims: dict, bias: dict, lo_hz: float = 5.0) -> tuple[np.ndarray, np.ndarray] | None:
    """(frequencies, |recording| / |model| power ratio) summed over runs and channels, the noise's power removed.

    The model's channels already include the nominal acquisition (the integrate-and-dump), so the ratio
    is what the sensors add beyond it: 1 where they are ideal, |H(f)|^2 under a sensor low-pass. Bins
    where the model's power is under 10 x the noise's are left out (their ratio is noise).
    """
    acc: dict[float, list[np.ndarray]] = {}
    for r in runs:
        if r.id not in sims:
            continue
        fs = r.sample_rate_hz
        grid = np.geomspace(lo_hz, 0.45 * fs, 40)
        pr = np.zeros(len(grid) - 1)
        ps = np.zeros(len(grid) - 1)
        pn = np.zeros(len(grid) - 1)
        for c, y in r.channels.items():
            yy = y - bias.get(c, 0.0)
            sim = sims[r.id][c]
            w = np.hanning(len(y))
            f = np.fft.rfftfreq(len(y), 1 / fs)
            X = np.abs(np.fft.rfft(w * yy)) ** 2
            S = np.abs(np.fft.rfft(w * sim)) ** 2
            N = _quiet_sigma(yy - sim) ** 2 * float(np.sum(w**2))
            idx = np.digitize(f, grid) - 1
            ok = (idx >= 0) & (idx < len(grid) - 1)
            pr += np.bincount(idx[ok], X[ok], len(grid) - 1)
            ps += np.bincount(idx[ok], S[ok], len(grid) - 1)
            pn += np.bincount(idx[ok], np.full(ok.sum(), N), len(grid) - 1)
        key = fs
        acc.setdefault(
            key,
            [np.sqrt(grid[1:] * grid[:-1]), np.zeros(len(grid) - 1), np.zeros(len(grid) - 1), np.zeros(len(grid) - 1)],
        )
        acc[key][1] += pr
        acc[key][2] += ps
        acc[key][3] += pn
    if not acc:
        return None
    fs = max(acc)
    fc, pr, ps, pn = acc[fs]
    ok = (ps > 10 * pn) & (pr > pn)
    if ok.sum() < 4:
        return None
    return fc[ok], (pr[ok] - pn[ok]) / ps[ok]


def _lowpass_starts(runs, sims: dict, bias: dict) -> list[dict[str, float]]:
    """Starts at the low-pass that best matches the recording-to-model power ratio (a gain free).

    A first-order or a high-frequency sensor sits in a narrow basin of the time-domain cost once
    the offset has absorbed its delay (at 200 Hz sampling the grid's starts missed a 54 Hz filter
    whose fit from the truth cut the residual by 38 %); the spectra's ratio points at it directly.
    """
    est = sensor_gain_estimate(runs, sims, bias)
    if est is None:
        return []
    f, g2 = est
    per_zeta = []
    for z in (0.5, 0.71, 1.0, 2.0, 4.0):
        best = None
        for fc in np.geomspace(10.0, 440.0, 60):
            w = f / lowpass_natural_hz(fc, z)
            h2 = 1.0 / ((1 - w**2) ** 2 + (2 * z * w) ** 2)
            d = np.log(g2) - np.log(h2)
            err = float(np.sum((d - d.mean()) ** 2))
            if best is None or err < best[0]:
                best = (err, float(fc), z)
        per_zeta.append(best)
    # The best cut-off for each shape (the shape is poorly resolved near the Nyquist frequency), and
    # around the best of all.
    _, fc, z = min(per_zeta)
    out = [{"cutoff_hz": float(np.clip(f_ * k, 5.0, 450.0)), "lowpass_zeta": z} for k in (0.85, 1.15) for f_ in (fc,)]
    return out + [{"cutoff_hz": float(np.clip(f_, 5.0, 450.0)), "lowpass_zeta": z_} for _, f_, z_ in per_zeta]


def lowpass_natural_hz(cutoff_hz: float, zeta: float) -> float:
    """Natural frequency f_n of w_n^2 / (s^2 + 2 zeta w_n s + w_n^2) whose -3 dB point is ``cutoff_hz``.

    |H(j w)|^2 = 1/2 at w / w_n = sqrt(1 - 2 zeta^2 + sqrt((1 - 2 zeta^2)^2 + 1)).
    """
    a = 1.0 - 2.0 * zeta * zeta
    return cutoff_hz / math.sqrt(a + math.sqrt(a * a + 1.0))


def _lowpass(m: ScooterModel, p: dict[str, float]) -> Variant:
    """An analog sensor low-pass w_n^2 / (s^2 + 2 zeta w_n s + w_n^2) on every channel's acceleration.

    ``cutoff_hz`` is the -3 dB frequency and ``lowpass_zeta`` the shape: 0.71 is a Butterworth, 1
    two equal real poles, and a large zeta one pole near ``cutoff_hz`` and the other far above it,
    i.e. a first-order sensor (zeta = 4: the second pole 62 x higher). Parameterised by the -3 dB
    point so that a first-order pole of any frequency stays inside the bounds (by w_n, a first-order
    100 Hz pole needs w_n ~ 800 Hz).

    The core applies it to the continuous signal ahead of the integrate-and-dump (stepped with
    the RK4 step), as a real sensor does; a digital filter on the dumped samples would depend on how
    well 2-5 samples resolve an impact. A pure delay is indistinguishable from the run's time offset
    tau, which was fitted without the filter: the run is advanced by the filter's low-frequency
    group delay 2 zeta / w_n, so the candidate is judged on the filter's shape, not on a delay the
    offset already absorbed.
    """
    fn = lowpass_natural_hz(p["cutoff_hz"], p["lowpass_zeta"])
    return Variant(m, sensor=(fn, p["lowpass_zeta"]), advance_s=2 * p["lowpass_zeta"] / (2 * math.pi * fn))


IMPACTS = frozenset({"front impact", "rear impact", "random road"})
LIBRARY: list[Effect] = [
    Effect(
        name="tire_liftoff",
        params=[],
        starts=[{}],
        applies=lambda m: "bilateral" in (m.tire_front.contact, m.tire_rear.contact),
        extend=_liftoff,
        physics="unilateral tyre contact: the wheel leaves the ground and the tyre cannot pull it down",
        shows="hub channels sit near -9.8 m/s^2 (free fall) after an impact or drop-off",
        signature=Signature(frozenset(HUBS), frozenset({"rear impact", "free decay", "random road"}), (0.0, 40.0)),
        evidence=_airborne,
    ),
    Effect(
        name="tire_nonlinear_stiffness",
        params=[
            Param(
                "hardening", 0.3, 0.0, 0.95, "", "quadratic share h of the tangent stiffness at the static deflection"
            )
        ],
        starts=[{"hardening": h} for h in (0.0, 0.3, 0.6, 0.85)],
        applies=lambda m: True,
        extend=_quadratic,
        reading=lambda p: f"{p.get('hardening', 0):.0%} of the tangent stiffness at the static deflection quadratic",
        physics="a hardening (quadratic) radial tyre law",
        shows="impact peaks grow faster than the obstacle height",
        signature=Signature(frozenset({*HUBS, "deck_az"}), IMPACTS, (4.0, 100.0)),
        evidence=None,
    ),
    # A patch of at least 5 mm: a scooter tyre's geometric contact patch 2 sqrt(2 R d) is ~28 mm even
    # for R = 0.1 m at 1 mm deflection, while a box of a few mm is numerics-level smoothing (the
    # scale of an RK4 step's travel, 0.55 mm at 20 km/h, where the truth simulator's discretisation
    # differs from the core's): a fitted 2.5 mm patch on a held-out hand-arm case cut the fit runs'
    # NRMSE by 59 % by fitting exactly that, and was accepted as the wrong effect.
    Effect(
        name="tire_enveloping",
        params=[Param("patch_length_m", 0.015, MIN_PATCH_M, 0.12, "m", "contact-patch length")],
        starts=[{"patch_length_m": x} for x in (0.008, 0.015, 0.03, 0.06)],
        applies=lambda m: True,
        extend=_enveloping,
        physics="a finite contact patch that filters short obstacles",
        shows="impact peaks on short obstacles are smaller and smoother than modelled",
        signature=Signature(frozenset(HUBS), IMPACTS, (12.0, 1e9)),
        evidence=None,
        reading=lambda p: f"contact patch {p.get('patch_length_m', 0) * 1000:.1f} mm long",
    ),
    # Frequency scale 0.6-4: from a rider softer than Table 4 (upper-body mode ~3.3 Hz) up to one
    # whose modes lie above the scooter's bounce and pitch (x 4: ~22 and ~56 Hz), where a 2-DOF rider
    # moves with the deck and only its missing pitch inertia still tells it from the rigid one: the
    # family reaches the rigid limit instead of stopping short of it (a k scale <= 2.5, i.e.
    # f <= 1.58, leaves stiff riders unexplained). Starts log-spaced: the modes make the cost multimodal.
    Effect(
        name="rider_biodynamics",
        params=[
            Param("rider_freq_scale", 1.0, 0.6, 4.0, "", "2-DOF rider: mode frequencies x (Table 4 x rider mass)"),
            Param("rider_zeta_scale", 1.0, 0.3, 3.0, "", "2-DOF rider: damping ratios x"),
        ],
        starts=[{"rider_freq_scale": f, "rider_zeta_scale": 1.0} for f in (0.8, 1.0, 1.4, 2.0, 2.8, 3.6)],
        applies=lambda m: isinstance(m.rider, RigidPart),
        extend=_biodynamic,
        physics="a 2-DOF standing rider (legs and trunk) instead of a rigid one",
        shows="low-frequency (2-15 Hz) residual on deck and hubs after impacts",
        signature=Signature(frozenset({"deck_az", "handlebar_az", *HUBS}), None, (0.0, 12.0)),
        evidence=None,
        reading=lambda p: (
            f"rider modes x {p.get('rider_freq_scale', 1):.2f} in frequency, damping ratios x "
            f"{p.get('rider_zeta_scale', 1):.2f} (Table 4's rider scaled to the rider's mass)"
        ),
    ),
    # The fore-aft element's bounds start at a negligible 20 N/m and 1 N s/m (against ~30 kN m/rad and
    # ~30 N m s/rad of tyre pitch stiffness and damping at a 1 m lever) so that it is log-scaled like
    # the vertical one; starts without it and at Table 3's ratios to the vertical element.
    Effect(
        name="hand_arm_coupling",
        params=[
            Param("hand_k_n_per_m", 4000.0, 300.0, 40000.0, "N/m", "hands, vertical stiffness k_C"),
            Param("hand_c_ns_per_m", 50.0, 5.0, 600.0, "N s/m", "hands, vertical damping c_C"),
            Param(
                "hand_kx_n_per_m",
                20.0,
                20.0,
                100000.0,
                "N/m",
                "hands, fore-aft stiffness k_D (relative to the deck, lever z_h)",
            ),
            Param("hand_cx_ns_per_m", 1.0, 1.0, 2000.0, "N s/m", "hands, fore-aft damping c_D"),
        ],
        starts=[
            {
                "hand_k_n_per_m": k,
                "hand_c_ns_per_m": c,
                "hand_kx_n_per_m": max(20.0, a * TABLE3_KX_PER_K * k),
                "hand_cx_ns_per_m": max(1.0, a * TABLE3_CX_PER_C * c),
            }
            for k in (1500.0, 6000.0, 20000.0)
            for c in (30.0, 150.0)
            for a in (0.0, 1.0)
        ],
        applies=lambda m: isinstance(m.rider, BiodynamicRider) and m.rider.hand_arm is None,
        extend=_hand_arm,
        physics=(
            "the hands' spring-dampers: vertical between handlebar and the rider's upper body, fore-aft "
            "resisting the handlebar's fore-aft motion (the scooter's pitch)"
        ),
        shows=(
            "handlebar and deck residual at the rider's upper-body mode (4-12 Hz), and a better-damped pitch (hub "
            "channels in opposition)"
        ),
        signature=Signature(None, None, (0.0, 40.0)),
        evidence=None,
        reading=lambda p: (
            f"hands {p.get('hand_k_n_per_m', 0) / 1000:.2f} kN/m, {p.get('hand_c_ns_per_m', 0):.0f} N s/m vertically, "
            f"{p.get('hand_kx_n_per_m', 0) / 1000:.2f} kN/m, {p.get('hand_cx_ns_per_m', 0):.0f} N s/m fore-aft"
        ),
    ),
    Effect(
        name="frame_flex",
        params=[
            Param("flex_hz", 30.0, 10.0, 90.0, "Hz", "stem mode frequency (uncoupled)"),
            Param("flex_zeta", 0.03, 0.003, 0.3, "", "stem mode damping ratio"),
            Param(
                "handlebar_mass_kg", 0.5, 0.1, 1.0, "kg", "moving handlebar mass (not identified by these recordings)"
            ),
        ],
        starts=[{"flex_hz": f, "flex_zeta": 0.03, "handlebar_mass_kg": 0.5} for f in (15.0, 22.0, 30.0, 42.0, 60.0)]
        + [{"flex_hz": 90.0, "flex_zeta": 0.3, "handlebar_mass_kg": 0.1}],
        applies=lambda m: True,
        extend=_frame_flex,
        physics="a compliant stem: the handlebar as a mass on a spring",
        shows="a lightly damped tens-of-Hz ringing on handlebar_az",
        signature=Signature(frozenset({"handlebar_az"}), None, (12.0, 100.0)),
        evidence=None,
        data_starts=_flex_starts,
        reading=lambda p: (
            f"stem mode {p.get('flex_hz', 0):.1f} Hz, damping ratio {p.get('flex_zeta', 0):.3f}, moving handlebar "
            f"mass {p.get('handlebar_mass_kg', 0):.2f} kg"
        ),
        descriptor_note=(
            "its damping and mass are not identified: the mode lies above the road's band, whose top shows only its "
            "quasi-static rise"
        ),
    ),
    Effect(
        name="sensor_lowpass",
        params=[
            Param("cutoff_hz", 60.0, 5.0, 450.0, "Hz", "sensor -3 dB cut-off"),
            Param(
                "lowpass_zeta", 0.7, 0.3, 4.0, "", "sensor low-pass shape zeta (0.71 Butterworth, large: first order)"
            ),
        ],
        starts=[{"cutoff_hz": f, "lowpass_zeta": z} for f in (30.0, 60.0, 120.0, 240.0) for z in (0.7, 3.0)]
        + [{"cutoff_hz": 440.0, "lowpass_zeta": 0.7}],
        applies=lambda m: True,
        extend=_lowpass,
        physics="accelerometer/DAQ low-pass on every channel",
        shows="every channel's impact peaks delayed and rounded alike",
        signature=Signature(None, IMPACTS, (40.0, 1e9)),
        evidence=None,
        data_starts=_lowpass_starts,
        reading=lambda p: (
            f"-3 dB cut-off {p.get('cutoff_hz', 0):.1f} Hz, shape zeta {p.get('lowpass_zeta', 0):.2f} (0.71: "
            "Butterworth; large: first order)"
        ),
    ),
]
BY_NAME: dict[str, Effect] = {e.name: e for e in LIBRARY}


def build_with(base: ScooterModel, effects: list[Effect]):
    """Build function over the merged parameter dict: baseline factors, then each effect."""

    def build(p: dict[str, float]) -> Variant:
        m = apply_baseline(base, p)
        v = Variant(m)
        for e in effects:
            ev = e.extend(v.model, p)
            v = Variant(
                ev.model,
                max(v.patch_m, ev.patch_m),
                ev.sensor or v.sensor,
                ev.advance_s or v.advance_s,
                v.readings + ev.readings,
                v.road_phase + ev.road_phase,
                max(v.step_divisor, ev.step_divisor),
            )
        return v

    return build
