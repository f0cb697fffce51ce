"""Figures and tolerance table for ``docs/comfort.md``.

``python -m escooter_rs.studies.weighting_figures [OUT_DIR]`` writes
``comfort_magnitude_Wk.png`` and ``comfort_magnitude_Wd.png`` (digital
filters at 200 Hz and 1 kHz against the ISO 2631-1 Table 3 factors) into
OUT_DIR (default ``docs/img``) and prints the deviation table in Markdown.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

from .. import _core
from ..iso2631 import TABLE3_FACTORS, weighting_magnitude

FS_PLOTTED_HZ = (200.0, 1000.0)
FS_TABLED_HZ = (200.0, 250.0, 500.0, 1000.0, 5000.0)


def deviations(weighting: str, fs_hz: float) -> tuple[np.ndarray, np.ndarray]:
    """(band frequencies, relative deviation digital/table − 1) for bands below fs/2."""
    f, v = np.array(TABLE3_FACTORS[weighting]).T
    keep = f < 0.5 * fs_hz
    return f[keep], weighting_magnitude(f[keep], weighting, fs_hz=fs_hz) / v[keep] - 1


def markdown_table() -> str:
    """Worst |deviation| from Table 3 and the worst phase error vs the analog chain.

    The deviation over 0.1–80 Hz, at 100 Hz, and over 125–400 Hz below fs/2; the phase error over
    f1/4 … min(f2, 0.45 fs).
    """
    lines = [
        "| weighting | fs (Hz) | design | sections | max dev. 0.1–80 Hz | at 100 Hz | max dev. 125–400 Hz (< fs/2) "
        "| max dev. from formula in band | max phase error in band |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for w in TABLE3_FACTORS:
        for fs in FS_TABLED_HZ:
            f, d = deviations(w, fs)
            flat, method, formula_err, phase_deg = _core.weighting_sos(w, fs)
            band = np.abs(d[f <= 80.0]).max()
            at100 = f"{d[f == 100.0][0]:+.2%}" if np.any(f == 100.0) else "(Nyquist: not measurable)"
            hi = d[f > 100.0]
            above = f"{np.abs(hi).max():.2%}" if hi.size else "—"
            lines.append(
                f"| {w} | {fs:g} | {method} | {len(flat) // 6} | {band:.2%} | {at100} | {above} | {formula_err:.3%} "
                f"| {phase_deg:.2f}° |"
            )
    return "\n".join(lines)


def plot(weighting: str, out: Path) -> None:
    """Magnitude of the digital filters vs the tabulated factors, with deviations."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    f_tab, v_tab = np.array(TABLE3_FACTORS[weighting]).T
    fig, (ax, ax_dev) = plt.subplots(2, 1, sharex=True, figsize=(8, 6.5), gridspec_kw={"height_ratios": [2, 1]})
    f = np.geomspace(0.08, 500, 800)
    ax.loglog(f, weighting_magnitude(f, weighting), color="k", lw=1, label="analog (Annex A)")
    for fs, c in zip(FS_PLOTTED_HZ, ("C3", "C0")):
        fd = f[f < 0.5 * fs]
        ax.loglog(
            fd, weighting_magnitude(fd, weighting, fs_hz=fs), color=c, lw=1.2, ls="--", label=f"digital, fs = {fs:g} Hz"
        )
        fb, d = deviations(weighting, fs)
        ax_dev.semilogx(fb, 100 * d, "o-", color=c, ms=3, lw=0.8, label=f"fs = {fs:g} Hz")
    ax.loglog(f_tab, v_tab, "s", mfc="none", color="C2", ms=5, label="ISO 2631-1 Table 3")
    ax.set_ylabel(f"|{weighting}(f)|")
    ax.set_ylim(1e-3 if weighting == "Wk" else 2e-4, 2)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(loc="lower center", fontsize=8)
    half_db = 100 * (10 ** (0.5 / 20) - 1)
    ax_dev.axhspan(-0.5, 0.5, color="0.92", label="table rounding (3 digits) ≈ ±0.5 %")
    ax_dev.text(
        0.99,
        0.95,
        f"ISO 8041 ±0.5 dB = ±{half_db:.1f} % is off this scale",
        transform=ax_dev.transAxes,
        ha="right",
        va="top",
        fontsize=8,
    )
    ax_dev.set_ylabel("digital / table − 1 (%)")
    ax_dev.set_xlabel("frequency (Hz)")
    ax_dev.set_ylim(-2, 2)
    ax_dev.grid(True, which="both", alpha=0.3)
    ax_dev.legend(loc="lower left", fontsize=8)
    fig.suptitle(f"{weighting}: digital filters vs the standard's factors")
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)


def main(argv: list[str] | None = None) -> int:
    args = sys.argv[1:] if argv is None else argv
    out_dir = Path(args[0]) if args else Path("docs/img")
    out_dir.mkdir(parents=True, exist_ok=True)
    for w in ("Wk", "Wd"):
        p = out_dir / f"comfort_magnitude_{w}.png"
        plot(w, p)
        print(f"wrote {p}", file=sys.stderr)
    print(markdown_table())
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
