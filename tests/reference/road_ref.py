"""Independent numpy truth for the road tests (no Rust): sums of sines, the
ISO 8608 PSD, and the expected windowed variance of a random-phase sum."""

from __future__ import annotations

import numpy as np


def sum_of_sines(
    x_m: np.ndarray, omega: np.ndarray, amp: np.ndarray, phase: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """h = Σ A sin(Ω x − φ) and dh/dx, by brute force (chunked over x)."""
    x = np.asarray(x_m, dtype=float)
    h = np.empty_like(x)
    s = np.empty_like(x)
    for i in range(0, x.size, 2048):
        arg = np.outer(x[i : i + 2048], omega) - phase
        h[i : i + 2048] = np.sin(arg) @ amp
        s[i : i + 2048] = np.cos(arg) @ (amp * omega)
    return h, s


def phi_iso8608(omega: np.ndarray, phi0_m3: float, waviness: float = 2.0) -> np.ndarray:
    """Φ(Ω) = Φ(Ω0) (Ω/Ω0)^−w, Ω0 = 1 rad/m."""
    return phi0_m3 * np.asarray(omega, dtype=float) ** (-waviness)


def gd_from_class(letter: str) -> float:
    """ISO 8608 geometric-mean Gd(n0), m³: A = 16e-6, ×4 per class."""
    return 16e-6 * 4.0 ** "ABCDEFGH".index(letter)


def expected_window_variance(omega: np.ndarray, amp: np.ndarray, length_m: float) -> float:
    """E over uniform phases of the variance (mean removed) of Σ A sin(Ω x − φ) over a
    window of length L: Σ A²/2 (1 − sinc²(Ω L / 2)) (cross terms average to zero)."""
    u = omega * length_m / 2
    return float(np.sum(0.5 * amp**2 * (1 - (np.sin(u) / u) ** 2)))
