"""Generated phone-logger rides (tests only): a known three-axis signal, a known tilt, jittered stamps.

The layout is that of a phone sensor logger's accelerometer export: two preamble lines
(``Sensor: ...``, ``Vendor: ...``), a header ``TimestampAcc [ns]; AccX [m/s^2]; ...``,
``;`` separators with a trailing ``;`` on every row, time in ns since the phone booted,
gravity included. Options write the other layouts the readers accept (separators, time
units, epochs, clock times, g).

The signal is a sum of sines in the true (road) frame, evaluated at the jittered stamps:
no interpolation is involved, so its exact ISO 2631-1 figures follow in closed form
(:func:`exact_a_w`): a_w² = Σ (A_i |W(f_i)|)² / 2 over the sines of one axis.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from reference.iso2631_ref import analog_response

G_MS2 = 9.80665


@dataclass(frozen=True)
class PhoneRide:
    t_s: np.ndarray
    """Stamps from the first sample (s), jittered."""
    acc_sensor_ms2: np.ndarray
    """(n, 3) sensor-axis accelerations, gravity included."""
    true_ms2: np.ndarray
    """(n, 3) true-frame accelerations (x, y horizontal; z vertical, gravity excluded)."""
    sines: tuple[tuple[np.ndarray, np.ndarray, np.ndarray], ...]
    """Per true axis (x, y, z): amplitudes (m/s²), frequencies (Hz), phases (rad)."""
    rotation: np.ndarray
    """R (3x3): sensor = R @ true."""
    tilt_deg: float


def tilt_rotation(tilt_deg: float, about: str = "y") -> np.ndarray:
    """Rotation by ``tilt_deg`` about a true-frame axis: the sensor's axes tilted from the true ones."""
    c, s = math.cos(math.radians(tilt_deg)), math.sin(math.radians(tilt_deg))
    if about == "y":
        return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def phone_ride(
    duration_s: float = 60.0,
    rate_hz: float = 198.0,
    *,
    jitter_frac: float = 0.002,
    tilt_deg: float = 16.0,
    rotation: np.ndarray | None = None,
    f_max_hz: float = 60.0,
    vertical_rms_ms2: float = 1.0,
    horizontal_rms_ms2: float = 0.4,
    seed: int = 0,
) -> PhoneRide:
    """A ride of ``duration_s`` s at nominally ``rate_hz`` with Gaussian step jitter of ``jitter_frac`` (RMS, fraction
    of a step).

    The first and last stamps are on the nominal grid, so the time column's mean rate is ``rate_hz``.
    """
    rng = np.random.default_rng(seed)
    n = int(round(duration_s * rate_hz))
    t = np.arange(n) / rate_hz
    if jitter_frac:
        t[1:-1] += rng.normal(0.0, jitter_frac / rate_hz, n - 2)
    sines = []
    true = np.empty((n, 3))
    for k, rms in enumerate((horizontal_rms_ms2, horizontal_rms_ms2, vertical_rms_ms2)):
        m = 24
        # Whole cycles over the record (distinct multiples of 1/T): the sines are orthogonal over
        # it, so the closed form holds for this finite record, not only on average.
        span = n / rate_hz
        cycles = np.unique(np.round(np.exp(rng.uniform(math.log(1.0), math.log(f_max_hz), 4 * m)) * span))[:m]
        rng.shuffle(cycles)
        cycles = cycles[:m]
        f = cycles / span
        amp = rng.uniform(0.5, 1.0, m)
        amp *= rms / math.sqrt(float(np.sum(amp**2)) / 2)
        ph = rng.uniform(0, 2 * math.pi, m)
        sines.append((amp, f, ph))
        true[:, k] = np.sum(amp[None, :] * np.sin(2 * math.pi * f[None, :] * t[:, None] + ph[None, :]), axis=1)
    rot = tilt_rotation(tilt_deg) if rotation is None else rotation
    with_g = true + np.array([0.0, 0.0, G_MS2])
    sensor = with_g @ rot.T
    return PhoneRide(t, sensor, true, tuple(sines), rot, tilt_deg)


def exact_a_w(sines: tuple[np.ndarray, np.ndarray, np.ndarray], weighting: str, f_max_hz: float | None = None) -> float:
    """Closed-form a_w of a sum of sines under the analog weighting (up to ``f_max_hz`` if given)."""
    amp, f, _ = sines
    keep = np.ones(f.size, bool) if f_max_hz is None else f <= f_max_hz
    w = np.abs(analog_response(f[keep], weighting))
    return float(math.sqrt(float(np.sum((amp[keep] * w) ** 2)) / 2))


def fft_a_w(a: np.ndarray, fs_hz: float, weighting: str, f_max_hz: float | None = None) -> float:
    """a_w by the exact analog |W(f)| applied to the FFT of a uniformly sampled record (Parseval)."""
    x = np.asarray(a, float) - float(np.mean(a))
    spec = np.fft.rfft(x)
    f = np.fft.rfftfreq(x.size, 1 / fs_hz)
    w = np.abs(analog_response(np.maximum(f, 1e-9), weighting))
    w[0] = 0.0
    if f_max_hz is not None:
        w[f > f_max_hz] = 0.0
    y = np.fft.irfft(spec * w, x.size)
    return float(np.sqrt(np.mean(y**2)))


def write_phone_acc(
    path: Path,
    ride: PhoneRide,
    *,
    time: str = "boot_ns",
    sep: str = ";",
    trailing: bool = True,
    preamble: bool = True,
    units: str = "m/s^2",
    state_unit: bool = True,
    names: tuple[str, str, str] = ("AccX", "AccY", "AccZ"),
    time_name: str | None = None,
    boot_s: float = 687906.693116279,
    digits: int = 4,
) -> Path:
    """Write ``ride`` as a phone export; ``time``: boot_ns, us, ms, s, epoch_s, epoch_ms, epoch_ns or clock.

    Returns the path. The first sample's time on the file's clock is :func:`clock_start_s`.
    """
    t = ride.t_s
    if time == "boot_ns":
        cells = [str(int(round((boot_s + x) * 1e9))) for x in t]
        head = time_name or "TimestampAcc [ns]"
    elif time in ("us", "ms", "s"):
        scale = {"us": 1e6, "ms": 1e3, "s": 1.0}[time]
        dec = {"us": 0, "ms": 3, "s": 6}[time]
        cells = [f"{(boot_s + x) * scale:.{dec}f}" for x in t]
        head = time_name or f"Timestamp [{time}]"
    elif time == "epoch_s":
        cells = [f"{1.7e9 + x:.6f}" for x in t]
        head = time_name or "timestamp"
    elif time == "epoch_ms":
        cells = [str(int(round((1.7e9 + x) * 1e3))) for x in t]
        head = time_name or "timestamp"
    elif time == "epoch_ns":
        cells = [str(int(1.7e18) + int(round(x * 1e9))) for x in t]
        head = time_name or "timestamp"
    elif time == "clock":
        cells = []
        for x in t:
            s = 12 * 3600 + 31 * 60 + 5.0 + x
            cells.append(f"{int(s // 3600):02d}:{int(s % 3600 // 60):02d}:{s % 60:06.3f}")
        head = time_name or "time"
    else:
        raise ValueError(time)
    a = ride.acc_sensor_ms2 / (G_MS2 if units == "g" else 1.0)
    unit = f" [{units}]" if state_unit else ""
    end = sep if trailing else ""
    lines = []
    if preamble:
        lines += ["Sensor: bmi160 Accelerometer Non-wakeup", "Vendor: BOSCH"]
    lines.append(sep.join([head] + [f"{n}{unit}" for n in names]) + end)
    for c, row in zip(cells, a):
        lines.append(sep.join([c] + [f"{v:.{digits}f}" for v in row]) + end)
    path.write_text("\n".join(lines) + "\n")
    return path


def clock_start_s(time: str, boot_s: float = 687906.693116279) -> float:
    """The first sample's time on the clock ``write_phone_acc`` wrote (s)."""
    return {
        "boot_ns": boot_s,
        "us": boot_s,
        "ms": boot_s,
        "s": boot_s,
        "epoch_s": 1.7e9,
        "epoch_ms": 1.7e9,
        "epoch_ns": 1.7e9,
        "clock": 12 * 3600 + 31 * 60 + 5.0,
    }[time]
