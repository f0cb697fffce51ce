"""diagnosis.json, PNG plots and a self-contained report.html for an unmeasured-road diagnosis.

Per run: the measured transmissibility of each channel to ``deck_az`` (Welch H1) against the
recalibrated and the final model's ratio; each channel as recorded (band-limited) against its
prediction from the other channels by both models; and the descriptor's residual spectrum.
"""

from __future__ import annotations

import base64
import html
import json
from pathlib import Path
from typing import Any

import numpy as np

from ..report import save_figure
from .fit import Problem

#: A :class:`.pipeline.SpectralDiagnosis` (not imported: the report is a layer above the pipeline's result).
SpectralDiagnosis = Any


def _models(d: SpectralDiagnosis):
    from ..params import baseline_params

    bp = baseline_params(d.case.model)
    P_r = Problem(d.case.model, [], bp, d.spectra)
    P_f = Problem(d.case.model, d.final_effects, bp, d.spectra)
    return (("recalibrated", P_r, d.recalibrated, "tab:red"), ("final", P_f, d.final, "tab:blue"))


def _plots(d: SpectralDiagnosis, out: Path) -> list[tuple[str, str]]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from scipy import signal

    written = []
    models = _models(d)
    for r in d.case.runs:
        S = d.spectra[r.id]
        terms = {label: P.response(P.variant(f.params), S, f.speeds[r.id]) for label, P, f, _ in models}
        Gb = {label: S.split(t[0])[1] for label, t in terms.items()}
        ref = "deck_az" if "deck_az" in S.channels else S.channels[0]
        iref = S.channels.index(ref)
        others = [c for c in S.channels if c != ref]
        fig, axes = plt.subplots(len(others), 1, figsize=(9, 2.2 * len(others)), sharex=True, squeeze=False)
        nper = int(min(S.n, round(4.0 * S.fs)))
        y = {c: r.channels[c] - r.channels[c].mean() for c in S.channels}
        fw, Prr = signal.welch(y[ref], fs=S.fs, nperseg=nper)
        band = (fw >= S.band_hz[0]) & (fw <= S.band_hz[1])
        for ax, c in zip(axes[:, 0], others):
            _, Pcr = signal.csd(y[ref], y[c], fs=S.fs, nperseg=nper)
            ax.semilogy(fw[band], np.abs(Pcr[band] / Prr[band]), "k", lw=0.9, label="recording (Welch H1, 4 s)")
            i = S.channels.index(c)
            for label, _, _, col in models:
                ax.semilogy(S.f_band, np.abs(Gb[label][i] / Gb[label][iref]), color=col, lw=0.8, label=f"{label} model")
            ax.set_ylabel(f"|{c} / {ref}|", fontsize=8)
        axes[0, 0].legend(fontsize=7, loc="upper left")
        axes[-1, 0].set_xlabel("frequency, Hz")
        fig.suptitle(f"{d.case.name} {r.id}: transmissibility between channels (independent of the road)", fontsize=9)
        written.append(
            save_figure(
                fig,
                plt,
                out,
                f"diagnosis_{r.id}_transmissibility.png",
                f"{r.id}: channel-to-channel transmissibility, recording vs models",
            )
        )
        # Each channel against its prediction from the other channels, over 2 s in the middle of the kept window.
        fig, axes = plt.subplots(len(S.channels), 1, figsize=(9, 2.0 * len(S.channels)), sharex=True, squeeze=False)
        rec_t = S.band_time(S.Yk)
        t = S.kept_s[0] + np.arange(rec_t.shape[1]) / S.fs_dec
        mid = 0.5 * (t[0] + t[-1])
        win = (t >= mid - 1.0) & (t <= mid + 1.0)
        preds = {label: S.band_time(S.Yk - S.loo_spectrum(tr[0], tr[2])) for label, tr in terms.items()}
        for i, (ax, c) in enumerate(zip(axes[:, 0], S.channels)):
            ax.plot(t[win], rec_t[i, win], "k", lw=0.9, label="recording (road band)")
            for label, _, _, col in models:
                ax.plot(
                    t[win], preds[label][i, win], color=col, lw=0.8, label=f"predicted from the other channels, {label}"
                )
            ax.set_ylabel(f"{c}\nm/s²", fontsize=8)
        axes[0, 0].legend(fontsize=7, loc="upper right")
        axes[-1, 0].set_xlabel("t, s")
        fig.suptitle(f"{d.case.name} {r.id}: each channel predicted from the others (no road needed)", fontsize=9)
        written.append(
            save_figure(
                fig,
                plt,
                out,
                f"diagnosis_{r.id}_prediction.png",
                f"{r.id}: channels vs their prediction from the other channels",
            )
        )
        fig, ax = plt.subplots(figsize=(9, 3))
        for label, _, _, col in models:
            E = S.loo_spectrum(terms[label][0], terms[label][2])
            ax.semilogy(
                S.f_band,
                np.sum(np.abs(E) ** 2 / S.den[:, None], axis=0) + 1e-30,
                color=col,
                lw=0.8,
                label=f"residual, {label}",
            )
        ax.set_xlabel("frequency, Hz")
        ax.set_ylabel("descriptor residual\n(all channels)")
        ax.legend(fontsize=7)
        written.append(
            save_figure(
                fig, plt, out, f"diagnosis_{r.id}_spectrum.png", f"{r.id}: descriptor residual spectra before and after"
            )
        )
    return written


def _table(rows: list[list[Any]], head: list[str]) -> str:
    h = "".join(f"<th>{html.escape(str(x))}</th>" for x in head)
    b = "".join("<tr>" + "".join(f"<td>{html.escape(str(x))}</td>" for x in r) + "</tr>" for r in rows)
    return f"<table><tr>{h}</tr>{b}</table>"


def body_html(d: SpectralDiagnosis, j: dict, plots: list[tuple[str, str]], out: Path) -> str:
    """The report's sections (shared with the mixed-case report)."""
    fit = j["fit"]
    nr_rows = [
        [
            r,
            c,
            fit["baseline"]["nrmse"][r][c],
            fit["recalibrated"]["nrmse"][r][c],
            fit["final"]["nrmse"][r][c],
            j["noise_floor_nrmse"][r][c],
        ]
        for r in fit["final"]["nrmse"]
        for c in fit["final"]["nrmse"][r]
    ]
    cand_rows = [
        [
            c["round"],
            c["effect"],
            ", ".join(c["on_top_of"]) or "–",
            c["status"],
            c["score"],
            c["fit_nrmse"],
            c["validation_nrmse"],
            "yes" if c["accepted"] else "",
            json.dumps(c["params"]) if c["params"] else json.dumps(c.get("evidence", {}).get("unloaded_s", "")),
        ]
        for c in j["candidates"]
    ]
    loc_rows = [
        [
            x["run"],
            " vs ".join(x["channel_pair"]),
            f"{x['band_hz'][0]}–{x['band_hz'][1]}",
            x["peak_hz"],
            x["share_of_residual"],
            x["tf_ratio"],
            x.get("coherence", ""),
        ]
        for x in j["located"]
    ]
    par_rows = [[k, v, fit["final"]["sigma"].get(k, "")] for k, v in fit["final"]["params"].items()]
    ni_rows = [[x["effect"], x["reason"]] for x in j["not_identifiable"]]
    lvl_rows = [
        [
            r,
            x["stated_class"],
            x["gd_n0_m3"],
            x["estimated_class"],
            "yes" if x["consistent_with_stated_class"] else "NO",
        ]
        for r, x in j["road_level"].items()
    ]
    tb_rows = [[r, x["speed_kmh"]] for r, x in fit["final"]["time_base"].items()]
    imgs = "".join(
        f'<figure><img alt="{html.escape(cap)}" '
        f'src="data:image/png;base64,{base64.b64encode((out / n).read_bytes()).decode()}">'
        f"<figcaption>{html.escape(cap)}</figcaption></figure>"
        for n, cap in plots
    )
    loc_cols = ["run", "channel vs", "band, Hz", "peak, Hz", "share of residual", "recorded / predicted", "coherence"]
    cand_cols = [
        "round",
        "effect",
        "on top of",
        "status",
        "score (fit gain)",
        "fit NRMSE",
        "validation NRMSE",
        "accepted",
        "params / evidence",
    ]
    lvl_cols = ["run", "stated class", "Gd(n0), m³", "estimated class", "consistent"]
    nr_cols = ["run", "channel", "baseline", "recalibrated", "final", "noise floor"]
    return f"""<p><b>Method:</b> {html.escape(j["method"])}. {html.escape(fit["descriptor"])}.</p>
<h2>Located residual (recalibrated baseline)</h2>{_table(loc_rows, loc_cols)}
<h2>Candidates</h2>{_table(cand_rows, cand_cols)}
<p>Selection: {html.escape(str(j["selection"].get("rounds", 0)))} round(s); stopped because
{html.escape(j["selection"].get("stop_reason", ""))}.</p>
<p>Validation: {html.escape(json.dumps(fit["validation"]))}</p>
<h2>Not testable on roads nobody measured</h2>{_table(ni_rows, ["effect", "why"])}
<h2>Final parameters (1σ, Gauss–Newton)</h2>{_table(par_rows, ["parameter", "value", "σ"])}
<h2>Speeds (from the wheelbase delay)</h2>{_table(tb_rows, ["run", "speed, km/h"])}
<h2>Road level implied through the final model</h2>{_table(lvl_rows, lvl_cols)}
<h2>Leave-one-channel-out NRMSE per run and channel</h2>{_table(nr_rows, nr_cols)}
<h2>Plots</h2>{imgs}"""


#: The pages' style sheet.
PAGE_STYLE = (
    "body{font-family:sans-serif;max-width:1000px;margin:auto}table{border-collapse:collapse;font-size:12px}"
    "td,th{border:1px solid #bbb;padding:2px 6px}img{max-width:100%}"
)


def write_spectral_report(d: SpectralDiagnosis, out_dir: str | Path) -> dict[str, Path]:
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    j = d.to_json()
    (out / "diagnosis.json").write_text(json.dumps(j, indent=1, default=float))
    try:
        plots = _plots(d, out)
    except ImportError:
        plots = []
    effects = ", ".join(d.effects) if d.effects else "none (recalibration only)"
    page = f"""<!DOCTYPE html><html><head><meta charset="utf-8"><title>Diagnosis {html.escape(d.case.name)}</title>
<style>{PAGE_STYLE}</style></head><body>
<h1>Diagnosis of case {html.escape(d.case.name)}</h1>
<p><b>Effects:</b> {html.escape(effects)}</p><p>{html.escape(d.explanation)}</p>
{body_html(d, j, plots, out)}
<p>Warnings: {html.escape("; ".join(j["warnings"]) or "none")}</p></body></html>"""
    (out / "report.html").write_text(page)
    return {"json": out / "diagnosis.json", "html": out / "report.html", **{n: out / n for n, _ in plots}}
