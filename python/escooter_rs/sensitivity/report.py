"""Results on disk: tables (parquet, or CSV when pyarrow is absent), a JSON summary and plots.

``write_sensitivity(result, DIR)``::

    DIR/indices.parquet    one row per (output, speed, parameter): S1, ST (or μ*, μ, σ), their
                           95 % intervals and the sampling / MC half-widths
    DIR/samples.parquet    every sample point: parameter values and outputs per speed
    DIR/summary.json       settings, notes (assumptions, lift-off range, MC error), indices, runtime
    DIR/indices_<output>.png, DIR/response_<output>.png   (matplotlib; skipped with a message without it)

``write_optimisation(result, DIR)``: ``optimum.json``, ``reevaluation``, ``history``, ``response``,
``pareto`` / ``explored_front`` tables, ``pareto.png`` and ``response.png``.
Without pyarrow the tables are CSV (``indices.csv``, ...) and ``summary.json`` says so.
"""

from __future__ import annotations

import importlib.util
import json
import logging
import math
import re
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import MissingDependencyError, ParameterError

__all__ = ["write_sensitivity", "write_optimisation", "table_format", "write_table"]

log = logging.getLogger(__name__)


def table_format() -> str:
    """``parquet`` when pyarrow is installed, else ``csv``."""
    return "parquet" if importlib.util.find_spec("pyarrow") is not None else "csv"


def write_table(df: Any, out: Path, stem: str) -> Path:
    """``df`` as OUT/STEM.parquet (or .csv without pyarrow)."""
    fmt = table_format()
    path = out / f"{stem}.{fmt}"
    if fmt == "parquet":
        df.to_parquet(path, index=False)
    else:
        df.to_csv(path, index=False)
    return path


def _prepare(out: str | Path) -> Path:
    p = Path(out)
    if p.exists() and not p.is_dir():
        raise ParameterError(f"output {str(p)!r} exists and is not a directory", "out", str(p), "a directory")
    p.mkdir(parents=True, exist_ok=True)
    return p


def _json(doc: Any) -> str:
    def clean(v: Any) -> Any:
        if isinstance(v, dict):
            return {str(k): clean(x) for k, x in v.items()}
        if isinstance(v, (list, tuple)):
            return [clean(x) for x in v]
        if isinstance(v, np.generic):
            v = v.item()
        if isinstance(v, np.ndarray):
            return clean(v.tolist())
        if isinstance(v, float) and not math.isfinite(v):
            return None
        if isinstance(v, Path):
            return str(v)
        return v

    return json.dumps(clean(doc), indent=1, allow_nan=False)


def _slug(text: str) -> str:
    return re.sub(r"[^A-Za-z0-9_.-]+", "_", text)


def _plt() -> Any | None:
    try:
        from .._extras import require

        require("matplotlib", "plots")
    except MissingDependencyError as e:
        log.warning("no plots: %s", e)
        return None
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def samples_table(result: Any) -> Any:
    import pandas as pd

    df = pd.DataFrame(result.samples, columns=list(result.names))
    ev = result.evaluation
    for c, lab in enumerate(ev.labels):
        for o, out in enumerate(ev.outputs):
            df[f"{out}@{lab}"] = ev.values[:, c, o]
    return df


def write_sensitivity(
    result: Any, out: str | Path, *, plots: bool = True, extra: dict[str, Any] | None = None
) -> dict[str, Any]:
    """Write a Sobol' or Morris result to ``out`` (module docstring); returns the summary document."""
    p = _prepare(out)
    files = {
        "indices": str(write_table(result.to_pandas(), p, "indices")),
        "samples": str(write_table(samples_table(result), p, "samples")),
    }
    doc = result.to_json()
    doc["tables_format"] = table_format()
    doc.update(extra or {})
    if plots:
        plt = _plt()
        if plt is not None:
            files.update(_plot_indices(plt, result, p))
            files.update(_plot_response(plt, result, p))
    doc["files"] = files
    (p / "summary.json").write_text(_json(doc) + "\n")
    return doc


def _save_figure(fig: Any, plt: Any, path: Path) -> str:
    """Lay a figure out, write it to ``path`` (110 dpi) and close it; the path, as the summary lists it."""
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return str(path)


def _plot_indices(plt: Any, result: Any, out: Path) -> dict[str, str]:
    files = {}
    sobol = hasattr(result, "ST")
    for o, name in enumerate(result.outputs):
        L = len(result.labels)
        fig, axes = plt.subplots(1, L, figsize=(3.2 * L + 1.5, 3.6), squeeze=False, sharey=True)
        x = np.arange(len(result.names))
        for c, lab in enumerate(result.labels):
            ax = axes[0, c]
            if sobol:
                h1, ht = result.half_width("S1")[o, c], result.half_width("ST")[o, c]
                ax.bar(x - 0.2, result.S1[o, c], 0.4, yerr=h1, capsize=2, label="S1 (first order)")
                ax.bar(x + 0.2, result.ST[o, c], 0.4, yerr=ht, capsize=2, label="ST (total)")
                ax.set_ylim(min(-0.05, float(np.nanmin(result.S1[o, c] - h1)) - 0.02), 1.05)
            else:
                ax.bar(x, result.mu_star[o, c], 0.6, yerr=result.half_width()[o, c], capsize=2, label="μ*")
            ax.set_xticks(x)
            ax.set_xticklabels(result.names, rotation=60, ha="right", fontsize=7)
            ax.set_title(f"{lab} km/h" if lab not in ("weighted", "all") else lab, fontsize=9)
            ax.axhline(0, color="k", lw=0.5)
        axes[0, 0].set_ylabel("Sobol' index (95 % CI)" if sobol else "Morris μ* (95 % CI)")
        axes[0, 0].legend(fontsize=7)
        fig.suptitle(f"{name}: {'Sobol' if sobol else 'Morris'} ({result.notes.get('method', '')})", fontsize=10)
        files[f"indices_{name}"] = _save_figure(fig, plt, out / f"indices_{_slug(name)}.png")
    return files


def _plot_response(plt: Any, result: Any, out: Path) -> dict[str, str]:
    """The output against each parameter over the sample, with the binned mean (the first-order effect E[Y | x_i])."""
    files = {}
    ev = result.evaluation
    c = len(ev.labels) - 1  # the aggregate when there is one, else the last speed
    D = len(result.names)
    for o, name in enumerate(result.outputs):
        y = ev.values[:, c, o]
        fig, axes = plt.subplots(1, D, figsize=(2.6 * D, 2.8), squeeze=False, sharey=True)
        for j, pname in enumerate(result.names):
            ax = axes[0, j]
            xj = result.samples[:, j]
            ax.plot(xj, y, ".", ms=1.5, alpha=0.3, color="0.5")
            edges = np.unique(np.quantile(xj, np.linspace(0, 1, 13)))
            if len(edges) > 2:
                k = np.clip(np.searchsorted(edges, xj, side="right") - 1, 0, len(edges) - 2)
                centres = [xj[k == b].mean() for b in range(len(edges) - 1) if np.any(k == b)]
                means = [y[k == b].mean() for b in range(len(edges) - 1) if np.any(k == b)]
                ax.plot(centres, means, "-o", ms=3, color="C3")
            ax.set_xlabel(pname, fontsize=7)
            ax.tick_params(labelsize=7)
        axes[0, 0].set_ylabel(f"{name} at {ev.labels[c]}", fontsize=8)
        files[f"response_{name}"] = _save_figure(fig, plt, out / f"response_{_slug(name)}.png")
    return files


def write_optimisation(
    result: Any, out: str | Path, *, plots: bool = True, extra: dict[str, Any] | None = None
) -> dict[str, Any]:
    """Write an optimisation result to ``out`` (module docstring); returns the summary document."""
    p = _prepare(out)
    files = {
        "reevaluation": str(write_table(result.reevaluation, p, "reevaluation")),
        "history": str(write_table(result.history, p, "history")),
        "response": str(write_table(result.response, p, "response")),
    }
    if result.pareto is not None:
        files["pareto"] = str(write_table(result.pareto, p, "pareto"))
        files["explored_front"] = str(write_table(result.explored_front, p, "explored_front"))
    doc = result.to_json()
    doc["tables_format"] = table_format()
    doc.update(extra or {})
    if plots:
        plt = _plt()
        if plt is not None:
            files.update(_plot_optimisation(plt, result, p))
    doc["files"] = files
    (p / "optimum.json").write_text(_json(doc) + "\n")
    return doc


def _plot_optimisation(plt: Any, result: Any, out: Path) -> dict[str, str]:
    files = {}
    names = list(result.names)
    fig, axes = plt.subplots(1, len(names), figsize=(2.8 * len(names), 2.8), squeeze=False, sharey=True)
    label = result.problem.objective.label
    for j, n in enumerate(names):
        d = result.response[result.response.parameter == n]
        ax = axes[0, j]
        ax.plot(d.value, d[label], "-o", ms=3)
        ax.axvline(result.optimum[n], color="C3", lw=0.8, label="optimum")
        ax.axvline(result.reference[n], color="0.4", lw=0.8, ls="--", label="reference")
        ax.set_xlabel(n, fontsize=7)
        ax.tick_params(labelsize=7)
    axes[0, 0].set_ylabel(label, fontsize=8)
    axes[0, 0].legend(fontsize=6)
    fig.suptitle("objective along each parameter through the optimum", fontsize=9)
    files["response_plot"] = _save_figure(fig, plt, out / "response.png")
    if result.pareto is not None:
        f1, f2 = result.problem.pareto
        fig, ax = plt.subplots(figsize=(5, 4))
        h = result.history
        ax.plot(h[f1.label], h[f2.label], ".", ms=2, color="0.75", label="evaluated")
        e = result.explored_front
        ax.plot(e[f1.label], e[f2.label], ".", ms=4, color="C0", label="non-dominated (explored)")
        pf = result.pareto
        ax.plot(pf.f1, pf.f2, "-o", color="C3", label="ε-constraint front")
        ax.errorbar(
            pf.f1_mc_mean,
            pf.f2_mc_mean,
            xerr=[pf.f1_mc_mean - pf.f1_mc_ci95_lo, pf.f1_mc_ci95_hi - pf.f1_mc_mean],
            yerr=[pf.f2_mc_mean - pf.f2_mc_ci95_lo, pf.f2_mc_ci95_hi - pf.f2_mc_mean],
            fmt="s",
            ms=3,
            color="C2",
            label="front re-evaluated (MC, 95 % CI)",
        )
        ax.set_xlabel(f1.label, fontsize=8)
        ax.set_ylabel(f2.label, fontsize=8)
        ax.legend(fontsize=6)
        files["pareto_plot"] = _save_figure(fig, plt, out / "pareto.png")
    return files
