"""Diagnosis of runs on roads nobody measured: compare what does not depend on the profile.

For one road track and a linear model every channel is the same unknown road input through its
own transfer function, so each channel can be predicted from the others through the model's
transfer-function ratios, with no road at all. That leave-one-channel-out residual is the
descriptor the recalibration, the candidate fits and the held-out validation use; see
docs/diagnosis.md, "Roads nobody measured".

One job per file (the thresholds: ``Rules().spectral``, diagnosis/rules.py): ``descriptors`` (a run's spectra and the
descriptor), ``transfer`` (the core's frequency response per axle), ``fit`` (frequency-domain
least squares), ``identifiability`` (what the descriptor can see), ``nonlinear`` (implied tyre
forces, coherence), ``locate``, ``road_level``, ``method`` (forward selection's spectral method),
``pipeline`` (recalibrate, hypothesise, select), ``explain``, ``report``.
"""

from __future__ import annotations

from ..rules import SpectralRules
from .pipeline import SpectralDiagnosis, run_spectral_diagnosis

__all__ = ["run_spectral_diagnosis", "SpectralDiagnosis", "SpectralRules"]
