"""Write diagnosis.json, PNG plots and a self-contained report.html (plots embedded as base64).

The report is for a person: every number in a table with its unit, every column explained under its
table, NRMSE defined once at the top, the recording drawn on top of the model in the plots.
"""

from __future__ import annotations

import base64
import html
import json
from pathlib import Path
from typing import Any

import numpy as np

from .result import MeasuredRoadDiagnosis


def save_figure(fig: Any, plt: Any, out: Path, name: str, caption: str) -> tuple[str, str]:
    """Lay a report figure out, write it to ``out / name`` (90 dpi) and close it; its (file name, caption)."""
    fig.tight_layout()
    fig.savefig(out / name, dpi=90)
    plt.close(fig)
    return name, caption


def _plots(d: MeasuredRoadDiagnosis, out: Path) -> list[tuple[str, str]]:
    """(file name, caption) of each PNG written; needs matplotlib (the ``plot`` extra)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    written = []
    final_label = (
        "final model ("
        + (", ".join(d.effects) if d.effects and d.effects != ["unexplained"] else "recalibrated baseline")
        + ")"
    )
    for r in d.case.runs:
        chans = list(r.channels)
        fig, axes = plt.subplots(len(chans), 1, figsize=(10, 1.9 * len(chans) + 0.6), sharex=True, squeeze=False)
        t = r.t_s
        for ax, c in zip(axes[:, 0], chans):
            for reg in d.located:
                if reg["run"] == r.id and reg["channel"] == c:
                    ax.axvspan(reg["t_start_s"], reg["t_end_s"], color="orange", alpha=0.15, lw=0)
            ax.plot(
                t, d.baseline.sims[r.id][c], color="tab:red", lw=0.7, alpha=0.6, label="baseline as given", zorder=1
            )
            ax.plot(t, d.final.sims[r.id][c], color="tab:blue", lw=1.0, label=final_label, zorder=2)
            # The recording last, on top: it is what the models are judged against.
            ax.plot(t, r.channels[c] - d.final.bias.get(c, 0.0), color="k", lw=0.6, label="recording − bias", zorder=3)
            ax.set_ylabel(f"{c}\nm/s²", fontsize=8)
            ax.tick_params(labelsize=7)
        axes[0, 0].legend(fontsize=7, loc="upper right", ncol=3)
        axes[-1, 0].set_xlabel("t, s")
        fig.suptitle(f"{d.case.name} {r.id}: recording on top of the models (orange: located regions)", fontsize=9)
        written.append(
            save_figure(
                fig,
                plt,
                out,
                f"diagnosis_{r.id}_time.png",
                f"{r.id}: the recording (black, on top) against the baseline as given (red) and the final model "
                "(blue), per channel",
            )
        )
        fig, ax = plt.subplots(figsize=(10, 3))
        for label, f, col in (("recalibrated baseline", d.recalibrated, "tab:red"), (final_label, d.final, "tab:blue")):
            e = np.sum([np.abs(np.fft.rfft(r.channels[c] - f.sims[r.id][c] - f.bias[c])) ** 2 for c in chans], axis=0)
            fr = np.fft.rfftfreq(r.n_samples, 1 / r.sample_rate_hz)
            ax.semilogy(fr[1:], e[1:] + 1e-12, color=col, lw=0.8, label=f"residual, {label}")
        ax.set_xlabel("frequency, Hz")
        ax.set_ylabel("residual periodogram\n(all channels)", fontsize=8)
        ax.legend(fontsize=7)
        written.append(
            save_figure(
                fig,
                plt,
                out,
                f"diagnosis_{r.id}_spectrum.png",
                f"{r.id}: residual power spectrum (recording − model) of the recalibrated baseline and of the final "
                "model",
            )
        )
    written += _found_plots(d, out, plt)
    return written


def _found_plots(d: MeasuredRoadDiagnosis, out: Path, plt) -> list[tuple[str, str]]:
    """Per found term: the term against its variable, and the fit with and without it where it matters most."""
    from .families import BY_FAMILY
    from .found import term_curve

    written = []
    for i, f in enumerate(d.found):
        x, y, xl, yl = term_curve(BY_FAMILY[f["family"]], {k: v for k, v in f["parameters"].items() if v is not None})
        fig, ax = plt.subplots(figsize=(6, 3))
        ax.plot(x, y, color="tab:purple")
        ax.axhline(0.0, color="0.6", lw=0.5)
        ax.set_xlabel(xl)
        ax.set_ylabel(yl)
        ax.set_title(f"found: {f['name'] or f['family']} at {f['where']}", fontsize=9)
        written.append(
            save_figure(
                fig,
                plt,
                out,
                f"diagnosis_found{i + 1}_law.png",
                f"found term {i + 1} ({f['name']} at {f['where']}): {f['law']}, at the fitted parameters",
            )
        )
    if d.found and d.found_without:
        # The run and channel the found terms improve most.
        best = None
        for r in d.case.runs:
            for c, y in r.channels.items():
                b = d.final.bias.get(c, 0.0)
                gain = float(
                    np.sum((y - d.found_without[r.id][c] - b) ** 2) - np.sum((y - d.final.sims[r.id][c] - b) ** 2)
                ) / float(np.sum(y**2))
                if best is None or gain > best[0]:
                    best = (gain, r, c)
        assert best is not None
        _, r, c = best
        fig, ax = plt.subplots(figsize=(10, 3))
        ax.plot(r.t_s, d.found_without[r.id][c], color="tab:red", lw=0.8, label="final model without the found terms")
        ax.plot(r.t_s, d.final.sims[r.id][c], color="tab:blue", lw=1.0, label="final model with them")
        ax.plot(r.t_s, r.channels[c] - d.final.bias.get(c, 0.0), color="k", lw=0.6, label="recording − bias")
        ax.set_xlabel("t, s")
        ax.set_ylabel(f"{c}, m/s²", fontsize=8)
        ax.legend(fontsize=7, loc="upper right", ncol=3)
        written.append(
            save_figure(
                fig,
                plt,
                out,
                "diagnosis_found_fit.png",
                f"{r.id} {c}, where the found terms matter most: the recording (black) against the final model with "
                "them (blue) and without them (red)",
            )
        )
    return written


def headline(d: MeasuredRoadDiagnosis, verdict: str) -> str:
    """The report's answer line: the names, what was found outside the library, and a residual still above the floors.

    It never names less than the page shows is missing: the library effects in the model, every found
    term, and, where the residual check says ``above``, that part of the mismatch is still unexplained.
    """
    if not d.effects:
        text = "none (recalibration explains the recordings)"
    elif d.effects == ["unexplained"] and d.found:
        terms = "; ".join(
            f"{f['name'] or f['family']} at {f['where']} ({f['depends_on'].replace('_', ' ')})" for f in d.found
        )
        lib = f", with the library's {', '.join(d.library_in_model)}" if d.library_in_model else ""
        text = f"outside the library (unexplained by it{lib}): found {terms}"
    else:
        text = ", ".join(d.effects)
    if verdict == "above" and d.effects != ["unexplained"]:
        text += "; and more: the residual left is above the floors, part of the mismatch is not explained"
    elif verdict == "above" and d.found:
        text += "; the residual left is still above the floors"
    return text


def _fmt(x: Any) -> str:
    if x is None:
        return "–"
    if isinstance(x, bool):
        return "yes" if x else ""
    if isinstance(x, float):
        return f"{x:.4g}"
    if isinstance(x, (list, tuple)):
        return ", ".join(_fmt(v) for v in x)
    return str(x)


def _table(rows: list[list[Any]], head: list[str], notes: list[tuple[str, str]] | None = None) -> str:
    """An HTML table (in a scrolling box, so a wide one never widens the page) and the meaning of its columns."""
    h = "".join(f"<th>{html.escape(str(x))}</th>" for x in head)
    b = "".join("<tr>" + "".join(f"<td>{html.escape(_fmt(x))}</td>" for x in r) + "</tr>" for r in rows)
    legend = ""
    if notes:
        legend = (
            "<dl class='cols'>"
            + "".join(f"<dt>{html.escape(k)}</dt><dd>{html.escape(v)}</dd>" for k, v in notes)
            + "</dl>"
        )
    return f"<div class='tw'><table><thead><tr>{h}</tr></thead><tbody>{b}</tbody></table></div>{legend}"


def _library_names() -> set[str]:
    from .effects import BY_NAME

    return set(BY_NAME)


def _params_text(p: dict[str, float]) -> str:
    return "; ".join(f"{k} = {v:.4g}" for k, v in p.items()) or "–"


def _sections(d: MeasuredRoadDiagnosis, j: dict[str, Any]) -> list[tuple[str, str]]:
    fit = j["fit"]
    out: list[tuple[str, str]] = []
    rc = j["residual_check"]
    out.append(("What is left", f"<p class='verdict {rc['verdict']}'>{html.escape(rc['text'])}</p>"))
    for i, f in enumerate(j["found"]):
        rows = [[k, v, f["sigma"].get(k)] for k, v in f["parameters"].items()]
        body = (
            f"<p><b>{html.escape(f['name'] or f['family'])}</b> at <b>{html.escape(f['where'])}</b>, depending on the "
            f"{html.escape(f['depends_on'].replace('_', ' '))}: {html.escape(f['meaning'])}.</p>"
            f"<p>Law: <code>{html.escape(f['law'])}</code></p>"
            + _table(
                rows,
                ["parameter (SI)", "fitted", "sigma"],
                [("sigma", "1-sigma from the Gauss-Newton covariance of the final fit (optimistic, see Parameters)")],
            )
            + "<p>Reading: "
            + html.escape("; ".join(f"{k}: {v}" for k, v in f["reading"].items()))
            + "</p>"
            + _table(
                [["fit runs", *f["fit"]["fit_nrmse"]], ["held-out runs", *f["fit"]["held_out_nrmse"]]],
                ["runs", "RMS NRMSE without the term", "with it"],
                [
                    ("without", "the model the term was fitted on top of, refitted the same way"),
                    ("with", "the term fitted jointly with the recalibrated parameters"),
                ],
            )
        )
        out.append((f"Found outside the library ({i + 1}): {f['name'] or f['family']} at {f['where']}", body))
    if j["effects"] == ["unexplained"] and not j["found"]:
        tried = [c for c in d.candidates if c.effect not in _library_names()]
        where = "; ".join(
            f"{g['run']} {g['channel']}, {g['event']} {g['t_start_s']:.2f}-{g['t_end_s']:.2f} s, "
            f"{g['band_hz'][0]:g}-{g['band_hz'][1]:g} Hz, {g['share_of_residual']:.0%} of the residual energy"
            for g in d.located[:5]
        )
        out.append(
            (
                "Nothing found explains the residual",
                f"<p>No library effect and no term of the dictionary ({len(tried)} tried: "
                f"{html.escape(', '.join(c.effect for c in tried) or 'none passed the screen')}) explains what is "
                f"left. It lives in: {html.escape(where)}.</p>",
            )
        )
    tl = j.get("time_local")
    if tl and tl["tested_runs"]:
        rows = [
            [
                rid,
                r["fitting_part"],
                r["before_s"],
                r["after_s"],
                r["fitting_part_nrmse"],
                r["other_part_nrmse"],
                r["other_part_own_fit_nrmse"],
                "yes" if r["time_local"] else "no",
                r["change_s"],
            ]
            for rid, r in tl["runs"].items()
        ]
        out.append(
            (
                "Does the residual change within a run?",
                _table(
                    rows,
                    [
                        "run",
                        "part that fits",
                        "before part ends, s",
                        "after part starts, s",
                        "its local NRMSE",
                        "other part under its parameters",
                        "other part, own parameters",
                        "local in time",
                        "departs at, s",
                    ],
                    [
                        (
                            "part that fits",
                            "the part of the run (before or after its middle) that the baseline's factors, "
                            "recalibrated on that part alone, fit best",
                        ),
                        ("local NRMSE", "NRMSE of the part against its own signal, the noise removed"),
                        (
                            "other part under its parameters",
                            "the other part simulated with those parameters: much worse while the part that fits is "
                            "at the numerics level means a change during the run",
                        ),
                        (
                            "departs at",
                            "where the residual under the fitting part's parameters leaves that part's level (on an "
                            "obstacle run, the change may be earlier: it shows at the next obstacle)",
                        ),
                    ],
                ),
            )
        )
    loc = j["located"]
    if loc and "explained_share" in loc[0]:
        rows = [
            [
                x["run"],
                x["channel"],
                x["event"],
                f"{x['t_start_s']:.2f}–{x['t_end_s']:.2f}",
                f"{x['band_hz'][0]:g}–{x['band_hz'][1]:g}",
                x["peak_hz"],
                f"{x['window_share']:.1%}",
                f"{x['final_window_share']:.1%}",
            ]
            for x in loc
        ]
        out.append(
            (
                "Where the accepted physics acts",
                _table(
                    rows,
                    ["run", "channel", "window", "t, s", "dominant band, Hz", "peak, Hz", "without it", "final model"],
                    [
                        (
                            "window",
                            "event window of the run: approach, front impact, rear impact, free decay (obstacle "
                            "runs) or the whole random road",
                        ),
                        (
                            "without it",
                            "residual energy of the final model with the accepted effects removed (its factors "
                            "kept), as a share of that model's whole residual",
                        ),
                        ("final model", "what the final model leaves in the same window, on the same scale"),
                        (
                            "dominant band, peak",
                            "the frequency band holding most of the window's residual, and its peak",
                        ),
                    ],
                ),
            )
        )
    rows = [
        [
            x["run"],
            x["channel"],
            x["event"],
            f"{x['t_start_s']:.2f}–{x['t_end_s']:.2f}",
            f"{x['band_hz'][0]:g}–{x['band_hz'][1]:g}",
            x["peak_hz"],
            f"{x['share_of_residual']:.1%}",
            x["tf_ratio"],
        ]
        for x in j["located_recalibrated"]
    ]
    out.append(
        (
            "Where the recalibrated baseline is off",
            _table(
                rows,
                ["run", "channel", "window", "t, s", "band, Hz", "peak, Hz", "share of residual", "|rec|/|model|"],
                [
                    (
                        "share of residual",
                        "this region's part of the whole case's residual energy (weighted as in the fit, so all "
                        "regions add to 100 %)",
                    ),
                    (
                        "|rec|/|model|",
                        "recording's over the model's spectral amplitude in the window and band: > 1 the recording "
                        "has energy the model lacks, < 1 the model rings where the recording does not",
                    ),
                ],
            ),
        )
    )
    rows = []
    for c in j["candidates"]:
        fitted = c["fitted"]
        rows.append(
            [
                c["round"],
                c["effect"],
                ", ".join(c["on_top_of"]) or "–",
                c["signature_rank"],
                c["reference_fit_nrmse"],
                c["fit_nrmse"] if fitted else None,
                c.get("without_effect_fit_nrmse") if fitted else None,
                f"{c['score']:+.1%}" if fitted else "not fitted",
                c["reference_validation_nrmse"],
                c["validation_nrmse"],
                c["delta_bic"],
                "yes" if c["accepted"] else "",
                _params_text(c["params"]),
            ]
        )
    out.append(
        (
            "Candidates",
            _table(
                rows,
                [
                    "round",
                    "effect",
                    "on top of",
                    "signature rank",
                    "reference, fit runs",
                    "fit runs",
                    "without the effect",
                    "score",
                    "reference, held out",
                    "held out",
                    "ΔBIC",
                    "accepted",
                    "fitted parameters",
                ],
                [
                    (
                        "round",
                        "forward selection: round 1 fits every applicable effect on top of the recalibrated "
                        "baseline; each later round every remaining one on top of the effects accepted so far",
                    ),
                    (
                        "signature rank",
                        "order by where the effect should show (channels, windows, band) in the residual, before any "
                        "fit (1 = the signature points to it first)",
                    ),
                    (
                        "reference, fit runs",
                        "RMS NRMSE on the fit runs of the round's reference: the model accepted so far, refitted the "
                        "same way as every candidate",
                    ),
                    (
                        "fit runs",
                        "RMS NRMSE on the fit runs with the candidate added (baseline factors and its parameters "
                        "fitted together)",
                    ),
                    (
                        "without the effect",
                        "RMS NRMSE on the fit runs of the candidate's own fit with its effect taken out (the fitted "
                        "factors and time bases kept): below the reference, part of the fall is a better fit of the "
                        "factors, not the effect",
                    ),
                    (
                        "score",
                        "relative fall of the fit runs' RMS NRMSE against the reference or, where lower, the fit "
                        "without the effect (the effect's own part of the gain); 'not fitted': its best starting "
                        f"point already costs more than {d.rules.hopeless_cost_ratio:g} x the reference",
                    ),
                    (
                        "reference, held out / held out",
                        "RMS NRMSE of the held-out run (never fitted) under the reference / the candidate, with its "
                        "parameters frozen and only the run's own speed and offset fitted",
                    ),
                    (
                        "ΔBIC",
                        "Schwarz criterion of the candidate minus the reference's on the fit runs; negative favours "
                        "the candidate",
                    ),
                    ("accepted", "the rule: " + fit["validation"]["rule"]),
                ],
            )
            + _selection_note(j.get("selection", {})),
        )
    )
    val = fit["validation"]
    rows = [
        [r, c, val["nrmse"]["recalibrated"][r][c], val["nrmse"]["final"].get(r, {}).get(c)]
        for r in val["held_out_runs"]
        for c in val["nrmse"]["recalibrated"].get(r, {})
    ]
    if rows:
        rows.append(["RMS", "all", val["recalibrated_nrmse"], val["final_nrmse"]])
        out.append(
            (
                "Validation on the held-out run",
                _table(
                    rows,
                    ["held-out run", "channel", "NRMSE, recalibrated baseline", "NRMSE, final model"],
                    [
                        (
                            "held-out run",
                            "the last run, never used to fit any model: its speed and time offset are fitted, "
                            "nothing else",
                        ),
                    ],
                ),
            )
        )
    else:
        out.append(
            (
                "Validation on the held-out run",
                "<p>One run only: nothing could be held out, so no effect is accepted below the numerics level.</p>",
            )
        )
    rows = [
        [
            p["what"],
            p["unit"],
            p["baseline"],
            p["fitted"],
            (f"{p['change_pct']:+.1f} %" if p["change_pct"] is not None else "new physics"),
            p["sigma"],
            p["effect"] or "baseline",
        ]
        for p in j["parameters"]
    ]
    out.append(
        (
            "Fitted parameters of the final model",
            _table(
                rows,
                ["quantity", "unit", "baseline", "fitted", "change", "σ (optimistic)", "from"],
                [
                    (
                        "σ (optimistic)",
                        "1-sigma from the Gauss-Newton covariance; it treats the residual's samples as independent "
                        "while an impact response's are correlated over ~10 samples, so the true uncertainty is "
                        "larger (about 3 x)",
                    ),
                    (
                        "change",
                        "fitted against the baseline's value; 'new physics': a parameter of an accepted effect, "
                        "absent from the baseline",
                    ),
                ],
            ),
        )
    )
    if j["correlations"]:
        names = {p["name"]: p["what"] for p in j["parameters"]}
        rows = [[names.get(c["a"], c["a"]), names.get(c["b"], c["b"]), c["rho"]] for c in j["correlations"]]
        out.append(
            (
                "Which parameters trade off",
                _table(
                    rows,
                    ["parameter", "with", "correlation ρ"],
                    [
                        (
                            "correlation ρ",
                            "of the two estimates (Gauss-Newton); |ρ| near 1: the recordings constrain a combination "
                            f"of the two, not each (listed from |ρ| >= {d.rules.report_min_correlation:g})",
                        ),
                    ],
                ),
            )
        )
    rows = [
        [t["run"], t["role"], t["nominal_kmh"], t["fitted_kmh"], f"{t['speed_change_pct']:+.2f} %", t["tau_ms"]]
        for t in j["time_bases"]
    ]
    out.append(
        (
            "Time base of each run",
            _table(
                rows,
                ["run", "role", "nominal speed, km/h", "fitted speed, km/h", "change", "start offset τ, ms"],
                [
                    (
                        "start offset τ",
                        "FORMAT.md's time base: the front contact is at x0 + v (t + τ); both v and τ are fitted per "
                        "run",
                    ),
                ],
            ),
        )
    )
    rows = []
    for r in d.case.runs:
        for c in r.channels:
            rows.append(
                [
                    r.id,
                    c,
                    fit["baseline"]["nrmse"][r.id][c],
                    fit["recalibrated"]["nrmse"][r.id][c],
                    fit["final"]["nrmse"][r.id][c],
                    j["noise_floor_nrmse"][r.id][c],
                ]
            )
    rows.append(
        [
            "RMS",
            "all",
            fit["baseline"]["rms_nrmse"],
            fit["recalibrated"]["rms_nrmse"],
            fit["final"]["rms_nrmse"],
            val["noise_floor_rms_nrmse"],
        ]
    )
    out.append(
        (
            "NRMSE per run and channel",
            _table(
                rows,
                ["run", "channel", "baseline as given", "recalibrated", "final", "noise floor"],
                [
                    ("baseline as given", "the baseline's own parameters on its coarse time base"),
                    (
                        "recalibrated",
                        "the baseline with its uncertain factors (tyres, rider mass, pitch inertia) and every run's "
                        "time base fitted on all runs",
                    ),
                    ("final", "the final model (accepted effects, or the recalibrated baseline) refitted on all runs"),
                ],
            ),
        )
    )
    rows = [[k, v] for k, v in j["timings_s"].items()]
    out.append(("Stages and their times", _table(rows, ["stage", "s"])))
    return out


def write_measured_report(d: MeasuredRoadDiagnosis, out_dir: str | Path) -> dict[str, Path]:
    """diagnosis.json, report.html and the PNG plots of a diagnosis on measured roads."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    j = d.to_json()
    (out / "diagnosis.json").write_text(json.dumps(j, indent=1, default=float))
    try:
        plots = _plots(d, out)
    except ImportError:
        plots = []
    imgs = (
        "".join(
            f'<figure><img alt="{html.escape(cap)}" '
            f'src="data:image/png;base64,{base64.b64encode((out / n).read_bytes()).decode()}">'
            f"<figcaption>{html.escape(cap)}</figcaption></figure>"
            for n, cap in plots
        )
        or "<p>No plots: matplotlib is not installed (pip install 'escooter_rs[plot]').</p>"
    )
    effects = headline(d, j["residual_check"]["verdict"])
    body = "".join(f"<section><h2>{html.escape(t)}</h2>{c}</section>" for t, c in _sections(d, j))
    page = f"""<!DOCTYPE html><html lang="en"><head><meta charset="utf-8"><meta name="viewport" \
content="width=device-width, initial-scale=1">
<title>Diagnosis {html.escape(d.case.name)}</title>
<style>
body{{font-family:system-ui,sans-serif;max-width:1100px;margin:0 auto;padding:0 16px;line-height:1.4;color:#222}}
h1{{font-size:1.5em}} h2{{font-size:1.15em;margin-top:1.6em;border-bottom:1px solid #ddd}}
.tw{{overflow-x:auto;max-width:100%}} table{{border-collapse:collapse;font-size:13px}} \
td,th{{border:1px solid #bbb;padding:2px 6px;text-align:left;vertical-align:top}}
th{{background:#f2f2f2}} dl.cols{{font-size:12px;color:#444;margin:4px 0 0}} \
dl.cols dt{{font-weight:600;display:inline}} dl.cols dt:after{{content:": "}}
dl.cols dd{{display:inline;margin:0}} dl.cols dd:after{{content:"";display:block}}
img{{max-width:100%;height:auto}} figure{{margin:8px 0}} figcaption{{font-size:12px;color:#444}}
.answer{{font-size:1.2em}} .verdict{{padding:6px 10px;border-left:4px solid #888}} \
.verdict.above{{border-color:#c33;background:#fdeeee}}
.verdict.noise,.verdict.numerics{{border-color:#393;background:#eef8ee}} \
.defn{{font-size:13px;background:#f7f7f7;padding:6px 10px}}
</style></head><body>
<h1>Diagnosis of case {html.escape(d.case.name)}</h1>
<p class="answer"><b>Missing physics:</b> {html.escape(effects)}</p>
<p>{html.escape(d.explanation)}</p>
<p class="defn"><b>NRMSE</b> (used in every table): {html.escape(j["nrmse_definition"])}</p>
{body}
<section><h2>Plots</h2>{imgs}</section>
<p>Warnings: {html.escape("; ".join(d.case.warnings) or "none")}</p></body></html>"""
    (out / "report.html").write_text(page)
    return {"json": out / "diagnosis.json", "html": out / "report.html", **{n: out / n for n, _ in plots}}


def _selection_note(sel: dict) -> str:
    """A line under the candidate table: how many rounds forward selection ran and why it stopped."""
    if not sel:
        return ""
    return f"<p>Forward selection: {sel['rounds']} round(s); stopped because {html.escape(sel['stop_reason'])}.</p>"
