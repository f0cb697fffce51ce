"""A simulated ride written as a phone logger's export: for tests, benchmarks and examples.

The model rides an ISO 8608 random road through legs of constant speed, one after the other; the
sensor channel's vertical acceleration, gravity and a little white noise on the horizontals are rotated
into a phone frame tilted by ``tilt_deg`` and written, with jittered time stamps on a
boot clock, as ``<name>_Acc.csv``; the GNSS fixes (1 Hz, a gently curving track, position
noise ``gnss_noise_m``) as ``<name>_GNSS.csv`` on the same clock; and a quiet
``<name>_Gyro.csv``. The layout is that of the logger's files (two preamble lines,
``;``-separated, trailing ``;``).
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np

from ..model import ScooterModel, preset
from ..road import Iso8608Road
from ..simulation import simulate
from .files import RideFiles
from .track import EARTH_RADIUS_M

__all__ = ["write_simulated_ride", "GRAVITY_MS2"]

GRAVITY_MS2 = 9.80665
#: A boot-clock origin, ns (the logger's clock counts from the phone's start).
_BOOT_NS = 687_906_693_116_279


def _rotation(tilt_deg: float, yaw_deg: float) -> np.ndarray:
    """World (east-ish, north-ish, up) to phone axes: a yaw, then a tilt about the phone's x axis."""
    a, b = np.radians(tilt_deg), np.radians(yaw_deg)
    rz = np.array([[np.cos(b), -np.sin(b), 0], [np.sin(b), np.cos(b), 0], [0, 0, 1]])
    rx = np.array([[1, 0, 0], [0, np.cos(a), -np.sin(a)], [0, np.sin(a), np.cos(a)]])
    return rx @ rz


def write_simulated_ride(
    folder: str | Path,
    *,
    road_class: str = "B",
    gd_n0_m3: float | None = None,
    speeds_kmh: Sequence[float] = (6.0, 8.0),
    leg_m: float = 150.0,
    model: ScooterModel | None = None,
    channel: str = "handlebar_az",
    rate_hz: float = 200.0,
    tilt_deg: float = 16.0,
    jitter: float = 0.003,
    gnss_noise_m: float = 0.5,
    seed: int = 0,
    lat0_deg: float = 40.2447,
    lon0_deg: float = -111.6414,
    heading_deg: float = 30.0,
    name: str | None = None,
    gyro: bool = True,
) -> RideFiles:
    """Simulate a ride and write its three files into ``folder`` (see the module doc)."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    name = name or folder.name
    rng = np.random.default_rng(seed)
    model = model or preset("cano2024")
    road = Iso8608Road(road_class=road_class if gd_n0_m3 is None else None, gd_n0_m3=gd_n0_m3, seed=seed)
    # Legs of constant speed, one after the other on the same road; each leg is simulated from
    # ``settle_s`` before its start (from static equilibrium) and that settling is dropped.
    settle_s = 2.0
    dt_s = 5e-4
    step = 1.0 / rate_hz
    out_dt = step if abs(step / dt_s - round(step / dt_s)) < 1e-9 else 1e-3
    pieces_t, pieces_a, pieces_v = [], [], []
    x0, t0 = 0.0, 0.0
    for v in speeds_kmh:
        leg_v_mps = float(v) / 3.6
        leg_s = leg_m / leg_v_mps
        run = simulate(
            model,
            road,  # type: ignore[arg-type]  # an ISO 8608 road is one of simulate's roads
            speed_kmh=float(v),
            duration_s=settle_s + leg_s,
            dt_s=dt_s,
            output_dt_s=out_dt,
            front_start_x_m=x0 - settle_s * leg_v_mps,
        )
        tt = np.asarray(run.t_s)
        keep = tt >= settle_s - 1e-12
        pieces_t.append(t0 + tt[keep] - settle_s)
        pieces_a.append(np.asarray(run[channel])[keep])
        pieces_v.append(np.full(int(keep.sum()), leg_v_mps))
        x0 += leg_m
        t0 = float(pieces_t[-1][-1]) + out_dt
    t, az, v_mps = np.concatenate(pieces_t), np.concatenate(pieces_a), np.concatenate(pieces_v)
    if out_dt != step:
        grid = np.arange(0.0, t[-1], step)
        az, v_mps, t = np.interp(grid, t, az), np.interp(grid, t, v_mps), grid
    n = t.size
    world = np.stack([0.15 * rng.standard_normal(n), 0.15 * rng.standard_normal(n), GRAVITY_MS2 + az], axis=1)
    phone = world @ _rotation(tilt_deg, 25.0).T
    # Jitter with the first and last stamps on the nominal grid, whose rate is a hair above
    # rate_hz (2 ppm): the file's mean rate is then not under rate_hz by round-off, so a 200 Hz
    # ride reads as holding ISO 2631-1's full band.
    noise = jitter / rate_hz * rng.standard_normal(n)
    noise[[0, -1]] = 0.0
    t_ns = _BOOT_NS + np.round((t / (1 + 2e-6) + noise) * 1e9).astype(np.int64)
    t_ns = np.maximum.accumulate(t_ns)
    acc_path = folder / f"{name}_Acc.csv"
    with open(acc_path, "w") as fh:
        fh.write(
            "Sensor: simulated Accelerometer Non-wakeup\nVendor: escooter_rs\nTimestampAcc [ns]; AccX [m/s^2]; AccY "
            "[m/s^2]; AccZ [m/s^2]\n"
        )
        fh.write("".join(f"{a};{x:.4f};{y:.4f};{z:.4f};\n" for a, (x, y, z) in zip(t_ns.tolist(), phone.tolist())))
    # Track: distance is the speed's integral; the heading turns slowly (a curve of radius 400 m).
    s = np.concatenate([[0.0], np.cumsum(0.5 * (v_mps[1:] + v_mps[:-1]) * np.diff(t))])
    theta = np.radians(heading_deg) + s / 400.0
    ds = np.diff(s, prepend=0.0)
    east, north = np.cumsum(ds * np.sin(theta)), np.cumsum(ds * np.cos(theta))
    t_fix = np.arange(1.5, t[-1] - 0.5, 1.0)
    e_fix = np.interp(t_fix, t, east) + gnss_noise_m * rng.standard_normal(t_fix.size)
    n_fix = np.interp(t_fix, t, north) + gnss_noise_m * rng.standard_normal(t_fix.size)
    lat = lat0_deg + np.degrees(n_fix / EARTH_RADIUS_M)
    lon = lon0_deg + np.degrees(e_fix / (EARTH_RADIUS_M * np.cos(np.radians(lat0_deg))))
    v_fix = np.interp(t_fix, t, v_mps) + 0.03 * rng.standard_normal(t_fix.size)
    head = np.degrees(np.interp(t_fix, t, theta)) % 360
    gnss_path = folder / f"{name}_GNSS.csv"
    with open(gnss_path, "w") as fh:
        fh.write(
            "TimestampGNSS [ns]; UTC time [ms]; Lat [deg]; Lon [deg]; Height [m]; Speed [m/s]; Heading [deg]; Hor "
            "Acc [m]; Vert Acc [m]; Speed Acc [m/s]; Heading Acc [deg]\n"
        )
        for tf, la, lo, vf, hd in zip(t_fix, lat, lon, v_fix, head):
            fh.write(
                f"{_BOOT_NS + int(round(tf * 1e9))};{1630095664000 + int(round(tf * 1e3))};"
                f"{la:.9f};{lo:.9f};1400.0;{vf:.4f};{hd:.1f};3.0;4.0;0.5;10.0;\n"
            )
    gyro_path = None
    if gyro:
        gyro_path = folder / f"{name}_Gyro.csv"
        g = 0.01 * rng.standard_normal((n, 3))
        with open(gyro_path, "w") as fh:
            fh.write(
                "Sensor: simulated Gyroscope Non-wakeup\nVendor: escooter_rs\nTimestampGyro [ns]; GyroX [rad/s]; "
                "GyroY [rad/s]; GyroZ [rad/s]\n"
            )
            fh.write("".join(f"{a};{x:.4f};{y:.4f};{z:.4f};\n" for a, (x, y, z) in zip(t_ns.tolist(), g.tolist())))
    return RideFiles(name, acc_path, gnss_path, gyro_path)
