"""Every threshold and tunable of the diagnosis, in one frozen, documented dataclass with nested sections.

``run_diagnosis(case, rules=Rules(...))`` (and ``diagnose(case_dir, rules=...)``) takes them;
nothing in the pipeline hides a literal of its own. Each field carries its unit and the reason
for its default in the field's metadata (``Rules.describe()`` lists them; docs/diagnosis.md
explains the choices). The spectral method's (roads nobody measured) are the nested section
``Rules().spectral`` (:class:`SpectralRules`). Numerics that are properties of the simulation rather
than choices of the selection (the RK4 step, the simulated road's padding, the finite-difference
encoding) stay documented constants of ``align.py`` and ``recalibrate.py``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from .rule_field import check_numbers, section
from .rule_field import describe as _describe
from .rule_field import rule as _rule


@dataclass(frozen=True)
class SpectralRules:
    """The spectral method's thresholds and settings: ``Rules().spectral`` (each field with its unit and reason)."""

    # --- the analysed band and the descriptor -------------------------------------------------
    f_low_hz: float = _rule(
        1.0, "Hz", "Lower edge of the analysed band: below ~1 Hz a road's acceleration is buried in noise."
    )
    band_top_share: float = _rule(
        0.97,
        "fraction",
        "Upper edge = this x nominal speed x the road band's top (cycles/m): the actual speed may be 3 % lower.",
    )
    max_band_hz: float = _rule(
        120.0, "Hz", "Never above this (or 0.4 x the sample rate): the linear model's validity, and aliasing."
    )
    trim_s: float = _rule(
        1.0,
        "s",
        "Time dropped at each end of a run's cross-relation residuals: the channel filters (the wheelbase "
        "delay, poles of damping ratio >= pole_damping) and the resampling low-pass reach this far; inside, the"
        " residual is exact.",
    )
    pole_damping: float = _rule(
        0.7,
        "damping ratio",
        "The cross-relations' filters replace every mode lighter than this by one of this damping ratio.",
    )
    min_kept_s: float = _rule(4.0, "s", "A run must keep at least this much after trimming.")
    noise_gap_hz: float = _rule(
        2.0,
        "Hz",
        "The white-noise level is the median PSD from 1.3 x the band top + this, to 0.45 x the sample rate ...",
    )
    noise_near_factor: float = _rule(
        2.0,
        "ratio",
        "... or, where larger, the median over the nearest stretch, up to this x its start: a noise white only "
        "up to the sensor's own bandwidth keeps its in-band level there. Through a first-order 40 Hz pole the "
        "whole stretch gave ~1/3 of the in-band noise, and a parameter-only case whose residual is that noise "
        "came out ``unexplained``.",
    )
    welch_segment_s: float = _rule(2.0, "s", "Segment of the Welch estimate of the noise level.")
    coherence_segment_s: float = _rule(
        5.0,
        "s",
        "Segment of the coherence reported with each located region: a lightly damped body mode rings for ~1 / "
        "(zeta w) ~ 1 s, and a segment not much longer than that biases the coherence low (leakage).",
    )
    # --- the fit ---------------------------------------------------------------------------------
    speed_half_range: float = _rule(
        0.06, "fraction", "Each run's actual speed within +-6 % of nominal (FORMAT: about +-3 %)."
    )
    speed_scan_points: int = _rule(
        25, "count", "Coarse scan of each run's speed (the wheelbase delay) before a local fit."
    )
    max_iter: int = _rule(15, "count", "Levenberg-Marquardt iterations of a local fit (each one Jacobian).")
    # --- selection (as the time-domain rule, on the profile-independent descriptor) -------------
    accept_gain: float = _rule(
        0.35, "fraction", "A candidate must cut the fit runs' RMS NRMSE by this share against the refitted reference."
    )
    validation_slack: float = _rule(
        1.02, "ratio", "... and not make the held-out run worse than this x the reference's."
    )
    held_out_gain: float = _rule(
        0.35, "fraction", "Alternative: half the fit-run gain, when the held-out run improves by this share."
    )
    floor_ratio: float = _rule(
        1.5,
        "ratio",
        "Nothing is explained (and nothing is ``unexplained``) unless the recalibrated RMS NRMSE exceeds this x"
        " the expected NRMSE of a perfect model (the noise floor, computed from each channel's noise level). "
        "The parameter-only cases of the development seeds sit at 0.95-1.07 x their floor; the acceptance gain "
        "alone already needs > 1 / (1 - accept_gain) = 1.54 x (a model cannot remove noise). 2.0 hides the "
        "hands at 3.6 and 2.4 kN/m (1.6 x their floor, candidates cutting 44 % of the fit runs' NRMSE).",
    )
    abs_floor_nrmse: float = _rule(
        0.01,
        "NRMSE",
        "... and this: what a right model leaves against the truth simulator (1e-4 in the exactness tests; its "
        "RK4 step and integrate-and-dump interpolation at 200 Hz leave more), with margin.",
    )
    low_residual_held_out_gain: float = _rule(
        0.10,
        "fraction",
        "Between the noise floor x floor_ratio and abs_floor_nrmse, a candidate must also cut the held-out "
        "run's NRMSE by this share (as the time-domain rule; with abs_floor_nrmse below the noise floor it "
        "rarely applies).",
    )
    max_effects: int = _rule(
        2,
        "count",
        "At most this many fitted effects (a further one on top of the first, or a pair); lift-off is judged apart.",
    )
    bic_bandwidth_share: float = _rule(
        1.0, "fraction", "Independent residual samples: 2 x bandwidth x kept time per channel, times this share."
    )
    # --- where the linear descriptor does not hold -------------------------------------------
    unload_share: float = _rule(
        0.1,
        "fraction of static load",
        "Stretches where a tyre's implied force falls below this x its static load are left out of the "
        "descriptor (the contact is then not the linear one, whatever the baseline says) ...",
    )
    unload_guard_s: float = _rule(
        0.3, "s", "... with this much either side: the cross-relation filters reach that far."
    )
    # --- lift-off evidence (a non-linearity the linear descriptor cannot fit) --------------------
    tension_share_of_load: float = _rule(
        0.15,
        "fraction of static load",
        "A reconstructed tyre force below -this x static load counts as tension (a tyre cannot pull).",
    )
    tension_min_s: float = _rule(
        0.05,
        "s",
        "... for this long in total in one run: a bilateral baseline needs a pulling tyre, the wheel left the road.",
    )

    def __post_init__(self) -> None:
        check_numbers(self, "Rules.spectral")
        for name in ("speed_scan_points", "max_iter", "max_effects"):
            if getattr(self, name) < 1:
                raise ValueError(f"Rules.spectral.{name} = {getattr(self, name)!r}: must be at least 1")


#: The rules that may be negative (a threshold on a signed acceleration).
_SIGNED = frozenset({"free_fall_ms2"})


@dataclass(frozen=True)
class Rules:
    """Thresholds and budgets of the diagnosis (defaults: the values the suite was developed with)."""

    # --- acceptance of a candidate effect (docs/diagnosis.md section 5) ---
    accept_gain: float = _rule(
        0.35,
        "fraction",
        "relative fall of the fit runs' RMS NRMSE a candidate must bring against the refitted reference; at 0.20 an "
        "out-of-library rear suspension is named sensor_lowpass (it cuts 0.74 -> 0.54); true effects remove 55-80 %",
    )
    validation_slack: float = _rule(
        1.02,
        "ratio",
        "the held-out run's NRMSE under the candidate may be at most this times the reference's: an effect must not "
        "make an unseen run worse",
    )
    held_out_fit_gain: float = _rule(
        0.175,
        "fraction",
        "the smaller fit-run gain accepted when the held-out run shows the effect strongly (held_out_val_ratio): "
        "numerics cap the fit runs' gain of weak hand-arm springs near 27 % while the unseen run improves by 40 %",
    )
    held_out_val_ratio: float = _rule(
        0.65, "ratio", "held-out NRMSE (candidate / reference) at or below which held_out_fit_gain suffices"
    )
    bic_samples_per_dof: float = _rule(
        10.0,
        "samples",
        "samples per independent residual sample in the Schwarz criterion: an impact response's residual is "
        "correlated over ~10 samples at 500 Hz",
    )
    hopeless_cost_ratio: float = _rule(
        10.0,
        "ratio",
        "a candidate whose best starting point costs more than this times the reference is reported but not fitted "
        "(it cannot reach accept_gain)",
    )
    # --- forward selection: further effects on top of the accepted ones ---
    max_effects: int = _rule(
        3,
        "effects",
        "forward selection stops after this many accepted effects: each round refits every remaining candidate on "
        "top of the accepted model and accepts the best by the same rule; two at once are in the examples, a third "
        "only where the data supports it",
    )
    pair_members: int = _rule(
        3,
        "candidates",
        "when no single candidate is accepted, the best this many are fitted in pairs (jointly, from their single "
        "fits): two effects on the same channels (a stem mode damped by the hands) each explain too little alone",
    )
    # --- floors: when there is something to explain ---
    noise_ratio: float = _rule(
        3.0,
        "ratio",
        "nothing is accepted (and nothing is unexplained) unless the recalibrated RMS NRMSE exceeds this times the "
        "noise floor",
    )
    numerics_floor_ratio: float = _rule(
        3.0,
        "ratio",
        "the numerics level of a case is this times its measured numerics floor (numerics.numerics_floor: RMS over "
        "runs and channels of what halving the RK4 step changes), as noise_ratio is to the noise floor: the floor "
        "is the time step's error at the recalibrated model, not the fit's nor the truth's",
    )
    numerics_level_min_nrmse: float = _rule(
        0.06,
        "NRMSE",
        "the numerics level is never below this: what halving the step does not see (the shipped cases' "
        "recordings, made by an older truth simulator with edges sampled point-wise: parameter-only controls at "
        "0.029-0.033 with measured floors of 0.007; what is left of a lift-off's step error); below the level a "
        "candidate needs held-out evidence and a residual left is never unexplained",
    )
    numerics_floor_nrmse: float = _rule(
        0.10,
        "NRMSE",
        "the time-local test's level (timelocal.py): a part of a run fitted by its own parameters to this (local "
        "NRMSE, the noise removed) is explained there; the selection's level is numerics.numerics_level",
    )
    explain_min_excess: float = _rule(
        0.03,
        "NRMSE",
        "below both floors candidates are still tried (on held-out evidence only) when the recalibrated residual "
        "beyond the noise (per channel sqrt(NRMSE^2 - floor^2)) exceeds this: a weak sensor low-pass at 200 Hz "
        "sampling leaves ~0.05",
    )
    low_residual_held_out_gain: float = _rule(
        0.10, "fraction", "below the numerics level a candidate must cut the held-out run's NRMSE by this share"
    )
    # --- terms outside the library (families.py, found.py) ---
    found_entry_excess_nrmse: float = _rule(
        0.10,
        "NRMSE",
        "the dictionary's terms are tried only when the reference of a round (no library effect accepted in it) "
        "leaves more than this beyond the noise on the fit runs (RMS over runs and channels of sqrt(NRMSE^2 - "
        "floor^2)), or in one channel beyond the noise and the measured numerics floor (a sensor's own error lives "
        "in one channel): below it the library's answer stands",
    )
    found_min_screen: float = _rule(
        0.05,
        "fraction",
        "a term is fitted only if its screen (found.screen) can explain at least this share of the residual energy",
    )
    found_max_candidates: int = _rule(
        3, "terms", "the best-screened terms fitted in a round (each costs as much as a library candidate)"
    )
    weak_candidate_score: float = _rule(
        0.10, "fraction", "an answer [] mentions the best candidate when it cut the fit runs' NRMSE by more than this"
    )
    # --- changes within a run (timelocal.py) ---
    time_local_settle_s: float = _rule(
        0.3,
        "s",
        "the part after a run's split is judged from this long after it: the transient of a state reached under the "
        "other part's parameters (the slowest body modes decay by e^-1 in ~0.1-0.2 s)",
    )
    time_local_part: float = _rule(
        0.4,
        "fraction",
        "each part of a run's time-local test holds this share of its road excitation (|dh| under both wheels), the "
        "middle 20 % between them left out",
    )
    time_local_min_share: float = _rule(
        0.2,
        "fraction",
        "a run is tested only if both parts hold at least this share of each wheel's road excitation: "
        "one obstacle (the two impacts 0.1-0.2 s apart) cannot be split into parts excited alike",
    )
    time_local_fit_nfev: int = _rule(8, "evaluations", "evaluations of each part's own recalibration")
    time_local_ratio: float = _rule(
        3.0,
        "ratio",
        "the other part, under the fitting part's parameters, must be left this many times worse (local NRMSE)",
    )
    time_local_min_excess: float = _rule(
        0.2,
        "NRMSE",
        "... and at least this bad (twice the numerics level): a difference a recalibration of the whole run could "
        "not have hidden by chance",
    )
    time_local_window_s: float = _rule(
        0.1, "s", "windows of the local NRMSE whose change point dates the change (a few periods of the body modes)"
    )
    time_local_min_run_excess: float = _rule(
        0.05,
        "NRMSE",
        "a run is tested only if the final model leaves it more than this (noise-corrected): a run fitted at the "
        "numerics level has nothing local to find",
    )
    # --- noise floor ---
    noise_window_samples: int = _rule(
        50,
        "samples",
        "length of the stretches whose quietest standard deviation is the channel's noise (the at-rest start of an "
        "obstacle run)",
    )
    noise_window_stride: int = _rule(10, "samples", "step between those stretches")
    # --- evidence: free fall (tire_liftoff) ---
    free_fall_ms2: float = _rule(
        -8.5,
        "m/s^2",
        "a hub reading below this is in free fall (an airborne wheel reads -9.81 m/s^2 with gravity removed); "
        "nothing else in the library reads it",
    )
    free_fall_min_s: float = _rule(
        0.010,
        "s",
        "free fall counts as evidence once it lasts this long on a hub (5 samples at 500 Hz): a single impact spike "
        "is shorter",
    )
    # --- location ---
    located_top: int = _rule(6, "regions", "located regions reported (all of them feed the signature scores)")
    report_min_correlation: float = _rule(
        0.7,
        "|rho|",
        "pairs of fitted parameters reported as trading off (their Gauss-Newton correlation at least this in "
        "magnitude)",
    )
    # --- recalibration and candidate fits: evaluation budgets ---
    recal_stiffness_trials: tuple[float, ...] = _rule(
        (0.9, 1.1, 1.2),
        "factor",
        "tyre stiffness factors tried (besides nominal) for the first coarse time bases: the hop frequency must be "
        "roughly right for the cross-correlation",
    )
    refine_rounds: int = _rule(
        2, "rounds", "alternations of (parameter fit at fixed time bases, time-base re-estimate) before the joint fit"
    )
    final_refine_rounds: int = _rule(
        1,
        "rounds",
        "alternations of the final refit on all runs: it starts from the accepted model's fit on the fit runs (every "
        "time base already fitted), so one round before the joint fit suffices",
    )
    refine_fixed_nfev: int = _rule(
        10,
        "evaluations",
        "least-squares evaluations of each fixed-time-base parameter fit of the recalibration and the final refit",
    )
    refine_joint_nfev: int = _rule(
        15,
        "evaluations",
        "evaluations of the joint (parameters + time bases) fit closing the recalibration and the final refit",
    )
    candidate_starts_fitted: int = _rule(
        1,
        "starts",
        "distinct starting points (the cheapest by cost at the current factors) whose fixed-time-base fit is run, "
        "the best one continued; with the best start read off the data (Effect.data_starts) besides",
    )
    candidate_fixed_nfev: int = _rule(
        12,
        "evaluations",
        "evaluations of a candidate's parameter fit at fixed time bases: with 8 a hardening tyre's fit can stop short "
        "(h = 0.12 on a held-out case, which is then called unexplained)",
    )
    candidate_joint_nfev: int = _rule(
        10,
        "evaluations",
        "evaluations of a candidate's joint stage with the fit runs' time bases (a far-off baseline's time bases are "
        "off too)",
    )
    held_out_nfev: int = _rule(
        6, "evaluations", "evaluations of the held-out run's own time-base fit under frozen model parameters"
    )
    # --- time base ---
    coarse_speed_span: float = _rule(
        0.04,
        "fraction",
        "first coarse time base: speeds within this of nominal (FORMAT.md: the actual speed is within about 3 %)",
    )
    coarse_speed_count: int = _rule(13, "speeds", "grid points of the first coarse speed search")
    realign_speed_span: float = _rule(0.012, "fraction", "re-estimates search speeds within this of the current one")
    realign_speed_count: int = _rule(7, "speeds", "grid points of a re-estimate")
    align_event_step_m: float = _rule(
        0.0005, "m", "a height step between road nodes above this is part of a road event (an obstacle's edge)"
    )
    align_event_gap_s: float = _rule(
        0.5,
        "s",
        "road events are separate where this much travel passes between them without such a step (longer than "
        "an impact's ringing lasts)",
    )
    align_event_shift_s: float = _rule(
        0.001,
        "s",
        "a speed grid is refined while one grid step shifts the run's last road event by more than this against its "
        "first (two blocks 2.5 s apart: a 0.7 % step is 17 ms, and the fit then holds the second block a ringing "
        "period off)",
    )
    align_refine_shift_s: float = _rule(
        0.002, "s", "each refined grid step aims to shift the last event by at most this (within the count's limit)"
    )
    align_refine_half_count: int = _rule(8, "speeds", "a refined grid has at most 2 x this + 1 speeds")
    align_refine_levels: int = _rule(3, "grids", "refined speed grids at most, one after the other")
    max_lag_s: float = _rule(0.2, "s", "largest time offset the cross-correlation searches")
    onset_window_s: float = _rule(
        0.012,
        "s",
        "after a quiet approach the lag is searched only this close to the lag that puts the first-impact onsets "
        "together (without it a far-off model's front impact can lock onto the rear one: tau -0.199 s, true -0.021 s)",
    )
    onset_quiet_s: float = _rule(
        0.1, "s", "an onset is used only after at least this much quiet approach (a random road excites from the start)"
    )
    onset_fraction: float = _rule(
        0.2,
        "fraction",
        "the onset is where the channels' summed normalised magnitude first crosses this share of its peak",
    )
    onset_background_factor: float = _rule(
        2.0,
        "x",
        "the onset is read at least this many times the approach's own level up the first impact (a vibration before "
        "it is not the impact)",
    )
    onset_max_fraction: float = _rule(
        0.4,
        "fraction",
        "no onset where the impact would be read above this share of its peak (an approach louder than a fifth of "
        "the impact is not quiet)",
    )
    rest_bias_samples: int = _rule(
        50,
        "samples",
        "first samples (at rest on flat ground) whose mean is the initial per-channel bias of the coarse alignment",
    )
    fit_speed_span: float = _rule(0.06, "fraction", "a fitted speed may move this far from its coarse estimate")
    speed_nominal_span: float = _rule(
        0.06,
        "fraction",
        "no fit or re-estimate moves a run's speed further than this from its nominal one (FORMAT.md: within about 3 "
        "%)",
    )
    fit_tref_half_range_s: float = _rule(
        0.2, "s", "a fitted event time t_ref may move this far from its coarse estimate"
    )
    # --- the spectral method (roads nobody measured: diagnosis/spectral/) ---
    spectral: SpectralRules = section(
        SpectralRules, "thresholds and settings of the diagnosis on roads nobody measured (docs/diagnosis.md)"
    )

    def __post_init__(self) -> None:
        check_numbers(self, "Rules", _SIGNED)
        for name in (
            "coarse_speed_count",
            "realign_speed_count",
            "align_refine_half_count",
            "noise_window_samples",
            "refine_fixed_nfev",
            "refine_joint_nfev",
        ):
            if getattr(self, name) < 1:
                raise ValueError(f"Rules.{name} = {getattr(self, name)!r}: must be at least 1")

    @classmethod
    def describe(cls) -> list[dict[str, Any]]:
        """Every rule with its default, unit and reason (for docs and reports); ``spectral.*``: the spectral
        method's."""
        return _describe(cls)


DEFAULT_RULES = Rules()
