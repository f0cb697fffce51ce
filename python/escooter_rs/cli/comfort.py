"""``escooter comfort``: ISO 2631-1 figures of one recorded channel."""

from __future__ import annotations

import argparse
import json
import sys
from typing import Any

from ..iso2631 import WEIGHTINGS, comfort
from ..recording import read_recording
from .options import add_command

#: The keys of ``--json``, in order (issue 4).
JSON_KEYS = ("a_w_ms2", "mtvv_ms2", "vdv_ms175", "crest_factor", "comfort_classes", "colour", "weighting", "fs_hz")


def add_parser(sub: Any) -> None:
    """Register ``comfort``."""
    p = add_command(sub, "comfort", help="ISO 2631-1 comfort figures of a recording", description=__doc__,
                    examples=["escooter comfort recording.csv --column deck_az --json", "escooter comfort ride.csv --weighting Wd --plot ride.png"])
    p.add_argument("recording", help="CSV file with a header line (e.g. a case's runN.csv)")
    p.add_argument("--column", default="deck_az", help="acceleration column, m/s^2 (default deck_az)")
    p.add_argument("--fs-hz", type=float, help="sample rate (Hz); default: from the time column")
    p.add_argument("--time-column", default="t_s", help="time column in s, used when --fs-hz is not given (default t_s)")
    p.add_argument("--weighting", default="Wk", help=f"frequency weighting: {', '.join(WEIGHTINGS)} (default Wk)")
    p.add_argument("--integration-time-s", type=float, default=1.0, help="running-RMS integration time for MTVV (default 1 s)")
    p.add_argument("--json", action="store_true", help="print the figures as JSON")
    p.add_argument("--plot", metavar="OUT.png", help="draw raw and weighted signals and the running RMS")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    rec = read_recording(args.recording, args.column, time_column=args.time_column, fs_hz=args.fs_hz)
    r = comfort(rec.a_ms2, rec.fs_hz, args.weighting, integration_time_s=args.integration_time_s)
    if args.plot:
        _plot(rec, r.weighting, args.integration_time_s, args.plot)
    if args.json:
        d = r.to_dict()
        json.dump({k: d[k] for k in JSON_KEYS}, sys.stdout, indent=1)
        print()
        return 0
    print(f"{rec.file} [{rec.column}], {r.weighting} at {r.fs_hz:g} Hz, {float(r.duration_s):.3f} s")
    print(f"a_w   {float(r.a_w_ms2):9.4f} m/s^2")
    print(f"MTVV  {float(r.mtvv_ms2):9.4f} m/s^2  (ratio {float(r.mtvv_ratio):.2f}, limit 1.5)")
    print(f"VDV   {float(r.vdv_ms175):9.4f} m/s^1.75  (ratio {float(r.vdv_ratio):.2f}, limit 1.75)")
    print(f"crest {float(r.crest_factor):9.2f}" + ("  > 9: report MTVV/VDV with a_w" if float(r.crest_factor) > 9 else ""))
    print(f"comfort: {' / '.join(r.comfort_classes)}  colour: {r.colour}")
    if r.additional_measures_required:
        print("note: the basic method may underestimate here (ISO 2631-1 6.3.3): quote MTVV and VDV as well")
    if args.plot:
        print(f"wrote {args.plot}")
    return 0


def _plot(rec: Any, weighting: str, integration_time_s: float, out: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    from .. import _core

    weighted, running = _core.comfort_trace(np.ascontiguousarray(rec.a_ms2), rec.fs_hz, weighting, integration_time_s=integration_time_s)
    t = np.arange(rec.a_ms2.size) / rec.fs_hz
    fig, ax = plt.subplots(2, 1, sharex=True, figsize=(9, 5.5))
    ax[0].plot(t, rec.a_ms2, lw=0.6, color="0.5", label=f"raw {rec.column}")
    ax[0].plot(t, weighted, lw=0.8, color="C0", label=f"{weighting}-weighted")
    ax[0].set_ylabel("acceleration (m/s²)")
    ax[0].legend(loc="upper right")
    ax[1].plot(t, running, color="C1", label=f"running RMS, τ = {integration_time_s:g} s")
    ax[1].axhline(float(np.sqrt(np.mean(weighted**2))), color="C0", ls="--", lw=0.8, label="a_w")
    ax[1].set_xlabel("t (s)")
    ax[1].set_ylabel("m/s²")
    ax[1].legend(loc="upper right")
    fig.suptitle(f"{rec.file}")
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    plt.close(fig)
