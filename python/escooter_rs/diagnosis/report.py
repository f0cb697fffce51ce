"""Write diagnosis.json, PNG plots and a self-contained report.html (plots embedded as base64)."""

from __future__ import annotations

import base64
import html
import json
from pathlib import Path
from typing import Any

import numpy as np

from .result import Diagnosis


def _plots(d: Diagnosis, out: Path) -> list[tuple[str, str]]:
    """(file name, caption) of each PNG written; needs matplotlib (the ``plot`` extra)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    written = []
    for r in d.case.runs:
        chans = list(r.channels)
        fig, axes = plt.subplots(len(chans), 1, figsize=(9, 2.0 * len(chans)), sharex=True, squeeze=False)
        t = r.t_s
        for ax, c in zip(axes[:, 0], chans):
            ax.plot(t, r.channels[c] - d.final.bias.get(c, 0.0), "k", lw=0.8, label="recording − bias")
            ax.plot(t, d.baseline.sims[r.id][c], color="tab:red", lw=0.7, alpha=0.8, label="baseline")
            ax.plot(t, d.final.sims[r.id][c], color="tab:blue", lw=0.8, label="final model")
            for reg in d.located:
                if reg["run"] == r.id and reg["channel"] == c:
                    ax.axvspan(reg["t_start_s"], reg["t_end_s"], color="orange", alpha=0.2)
            ax.set_ylabel(f"{c}\nm/s²", fontsize=8)
        axes[0, 0].legend(fontsize=7, loc="upper right")
        axes[-1, 0].set_xlabel("t, s")
        fig.suptitle(f"{d.case.name} {r.id}: recording vs baseline vs final (located regions shaded)", fontsize=9)
        fig.tight_layout()
        name = f"diagnosis_{r.id}_time.png"
        fig.savefig(out / name, dpi=90)
        plt.close(fig)
        written.append((name, f"{r.id}: time histories"))
        fig, ax = plt.subplots(figsize=(9, 3))
        for label, f, col in (("recalibrated", d.recalibrated, "tab:red"), ("final", d.final, "tab:blue")):
            e = np.sum([np.abs(np.fft.rfft(r.channels[c] - f.sims[r.id][c] - f.bias[c])) ** 2 for c in chans], axis=0)
            fr = np.fft.rfftfreq(r.n_samples, 1 / r.sample_rate_hz)
            ax.semilogy(fr[1:], e[1:] + 1e-12, color=col, lw=0.8, label=f"residual, {label}")
        ax.set_xlabel("frequency, Hz")
        ax.set_ylabel("residual periodogram\n(all channels)")
        ax.legend(fontsize=7)
        fig.tight_layout()
        name = f"diagnosis_{r.id}_spectrum.png"
        fig.savefig(out / name, dpi=90)
        plt.close(fig)
        written.append((name, f"{r.id}: residual spectra before and after"))
    return written


def _table(rows: list[list[Any]], head: list[str]) -> str:
    h = "".join(f"<th>{html.escape(str(x))}</th>" for x in head)
    b = "".join("<tr>" + "".join(f"<td>{html.escape(str(x))}</td>" for x in r) + "</tr>" for r in rows)
    return f"<table><tr>{h}</tr>{b}</table>"


def write_report(d: Diagnosis, out_dir: str | Path) -> dict[str, Path]:
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    j = d.to_json()
    (out / "diagnosis.json").write_text(json.dumps(j, indent=1, default=float))
    try:
        plots = _plots(d, out)
    except ImportError:
        plots = []
    fit = j["fit"]
    nr_rows = []
    for r in d.case.runs:
        for c in r.channels:
            nr_rows.append([r.id, c, fit["baseline"]["nrmse"][r.id][c], fit["recalibrated"]["nrmse"][r.id][c], fit["final"]["nrmse"][r.id][c], j["noise_floor_nrmse"][r.id][c]])
    cand_rows = [[c["effect"], c["score"], c["fit_nrmse"], c["validation_nrmse"], "yes" if c["accepted"] else "", json.dumps(c["params"])] for c in j["candidates"]]
    loc_rows = [[x["run"], x["channel"], x["event"], f'{x["t_start_s"]}–{x["t_end_s"]}', f'{x["band_hz"][0]}–{x["band_hz"][1]}', x["peak_hz"], x["share_of_residual"]] for x in j["located"]]
    par_rows = [[k, v, fit["final"]["sigma"].get(k, "")] for k, v in fit["final"]["params"].items()]
    imgs = "".join(
        f'<figure><img alt="{html.escape(cap)}" src="data:image/png;base64,{base64.b64encode((out / n).read_bytes()).decode()}"><figcaption>{html.escape(cap)}</figcaption></figure>'
        for n, cap in plots
    )
    effects = ", ".join(d.effects) if d.effects else "none (recalibration only)"
    page = f"""<!DOCTYPE html><html><head><meta charset="utf-8"><title>Diagnosis {html.escape(d.case.name)}</title>
<style>body{{font-family:sans-serif;max-width:1000px;margin:auto}}table{{border-collapse:collapse;font-size:12px}}td,th{{border:1px solid #bbb;padding:2px 6px}}img{{max-width:100%}}</style></head><body>
<h1>Diagnosis of case {html.escape(d.case.name)}</h1>
<p><b>Effects:</b> {html.escape(effects)}</p><p>{html.escape(d.explanation)}</p>
<h2>Located residual (recalibrated baseline)</h2>{_table(loc_rows, ["run", "channel", "event", "t, s", "band, Hz", "peak, Hz", "share of residual"])}
<h2>Candidates</h2>{_table(cand_rows, ["effect", "score (fit gain)", "fit NRMSE", "validation NRMSE", "accepted", "params"])}
<p>Validation: {html.escape(json.dumps(fit["validation"]))}</p>
<h2>Final parameters (1σ, Gauss–Newton, optimistic)</h2>{_table(par_rows, ["parameter", "value", "σ"])}
<h2>NRMSE per run and channel</h2>{_table(nr_rows, ["run", "channel", "baseline", "recalibrated", "final", "noise floor"])}
<h2>Plots</h2>{imgs}
<p>Warnings: {html.escape("; ".join(d.case.warnings) or "none")}</p></body></html>"""
    (out / "report.html").write_text(page)
    return {"json": out / "diagnosis.json", "html": out / "report.html", **{n: out / n for n, _ in plots}}
