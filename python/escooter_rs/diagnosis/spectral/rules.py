"""Every threshold and setting of the unmeasured-road (spectral) diagnosis, in one frozen place.

docs/diagnosis.md, section "Roads nobody measured", gives the reason for each value. The values
are chosen on the examples ex07-ex09 and the development seeds of the unmeasured-road suite
(seed base 0); the held-out seeds test them (docs/diagnosis.md section 10.8).
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class SpectralRules:
    # --- the analysed band and the descriptor -------------------------------------------------
    f_low_hz: float = 1.0
    """Lower edge of the analysed band: below ~1 Hz a road's acceleration is buried in noise."""
    band_top_share: float = 0.97
    """Upper edge = this x nominal speed x the road band's top (cycles/m): the actual speed may be 3 % lower."""
    max_band_hz: float = 120.0
    """Never above this (or 0.4 x the sample rate): the linear model's validity, and aliasing."""
    trim_s: float = 1.0
    """Time dropped at each end of a run's cross-relation residuals: the channel filters (the wheelbase
    delay, poles of damping ratio >= pole_damping) and the resampling low-pass reach this far; inside,
    the residual is exact."""
    pole_damping: float = 0.7
    """The cross-relations' filters replace every mode lighter than this by one of this damping ratio."""
    min_kept_s: float = 4.0
    """A run must keep at least this much after trimming."""
    noise_gap_hz: float = 2.0
    """The white-noise level is the median PSD from 1.3 x the band top + this, to 0.45 x the sample rate ..."""
    noise_near_factor: float = 2.0
    """... or, where larger, the median over the nearest stretch, up to this x its start: a noise white only up to
    the sensor's own bandwidth keeps its in-band level there. Through a first-order 40 Hz pole the whole stretch
    gave ~1/3 of the in-band noise, and a parameter-only case whose residual is that noise came out ``unexplained``."""
    welch_segment_s: float = 2.0
    """Segment of the Welch estimate of the noise level."""
    coherence_segment_s: float = 5.0
    """Segment of the coherence reported with each located region: a lightly damped body mode rings for
    ~1 / (zeta w) ~ 1 s, and a segment not much longer than that biases the coherence low (leakage)."""
    # --- the fit ---------------------------------------------------------------------------------
    speed_half_range: float = 0.06
    """Each run's actual speed within +-6 % of nominal (FORMAT: about +-3 %)."""
    speed_scan_points: int = 25
    """Coarse scan of each run's speed (the wheelbase delay) before a local fit."""
    max_iter: int = 15
    """Levenberg-Marquardt iterations of a local fit (each one Jacobian)."""
    # --- selection (as the time-domain rule, on the profile-independent descriptor) -------------
    accept_gain: float = 0.35
    """A candidate must cut the fit runs' RMS NRMSE by this share against the refitted reference."""
    validation_slack: float = 1.02
    """... and not make the held-out run worse than this x the reference's."""
    held_out_gain: float = 0.35
    """Alternative: half the fit-run gain, when the held-out run improves by this share."""
    floor_ratio: float = 1.5
    """Nothing is explained (and nothing is ``unexplained``) unless the recalibrated RMS NRMSE exceeds this x
    the expected NRMSE of a perfect model (the noise floor, computed from each channel's noise level).
    The parameter-only cases of the development seeds sit at 0.95-1.07 x their floor; the acceptance
    gain alone already needs > 1 / (1 - accept_gain) = 1.54 x (a model cannot remove noise). 2.0 hides
    the hands at 3.6 and 2.4 kN/m (1.6 x their floor, candidates cutting 44 % of the fit runs' NRMSE)."""
    abs_floor_nrmse: float = 0.01
    """... and this: what a right model leaves against the truth simulator (1e-4 in the exactness
    tests; its RK4 step and integrate-and-dump interpolation at 200 Hz leave more), with margin."""
    low_residual_held_out_gain: float = 0.10
    """Between the noise floor x floor_ratio and abs_floor_nrmse, a candidate must also cut the held-out run's
    NRMSE by this share (as the time-domain rule; with abs_floor_nrmse below the noise floor it rarely applies)."""
    bic_bandwidth_share: float = 1.0
    """Independent residual samples: 2 x bandwidth x kept time per channel, times this share."""
    # --- where the linear descriptor does not hold -------------------------------------------
    unload_share: float = 0.1
    """Stretches where a tyre's implied force falls below this x its static load are left out of the
    descriptor (the contact is then not the linear one, whatever the baseline says) ..."""
    unload_guard_s: float = 0.3
    """... with this much either side: the cross-relation filters reach that far."""
    # --- lift-off evidence (a non-linearity the linear descriptor cannot fit) --------------------
    tension_share_of_load: float = 0.15
    """A reconstructed tyre force below -this x static load counts as tension (a tyre cannot pull)."""
    tension_min_s: float = 0.05
    """... for this long in total in one run: a bilateral baseline needs a pulling tyre, the wheel left the road."""


RULES = SpectralRules()
