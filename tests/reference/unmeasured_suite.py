"""Concealed-effect suite on roads nobody measured: confusion matrix, per-effect summary, every case.

    .venv/bin/python -m tests.reference.unmeasured_suite --variants 4 --out DIR [--seed-base B] [--effects a,b]
    [--write-docs]

Each variant is its own random case (tests/reference/unmeasured_truth.py ``make_unmeasured_case``),
at a strength from the geometric ladder 1 -> ``MIN_STRENGTH`` for the effects that have one. A
case already generated in ``--out`` with the same seed and strength is reused (generation is the
slow part: the numpy truth integrates 26 s per run) by the same generator version. Effects the descriptor cannot
identify (``NOT_IDENTIFIABLE``) are in the suite too: the honest answer for them is ``[]`` with the
effect listed as not testable, and their rows are counted as such. ``--write-docs`` replaces the
generated block of docs/diagnosis.md (``unmeasured-suite`` markers for seed base 0, the
development seeds; ``unmeasured-heldout`` for any other base) and writes
docs/diagnosis_unmeasured_suite[_heldout].json.
"""

from __future__ import annotations

import argparse
import json
import os
import time
from itertools import combinations
from pathlib import Path

from .concealed_suite import found_matches
from .suite_common import fit_figures, held_out_medians, strength_ladder, write_generated_block
from .truth_sim import STRENGTH, answer_of, components, found_of, strength_text
from .unmeasured_truth import GENERATOR, make_unmeasured_case

#: Two effects at once, concealed together (each at the case's strength), among those the descriptor can see
#: (and one with a sensor it cannot: the honest answer is the hands alone).
PAIRS = [
    "frame_flex+rider_biodynamics",
    "frame_flex+hand_arm_coupling",
    "rider_biodynamics+tire_liftoff",
    "frame_flex+tire_liftoff",
    "hand_arm_coupling+sensor_lowpass",
    "frame_flex+sensor_lowpass",
    "rider_biodynamics+tire_enveloping",
    "hand_arm_coupling+tire_liftoff",
]
#: A case's seed is seed_base + 1000 x its effect's index here + its variant: append, never reorder.
EFFECTS = [
    "none",
    "tire_liftoff",
    "tire_nonlinear_stiffness",
    "tire_enveloping",
    "rider_biodynamics",
    "hand_arm_coupling",
    "frame_flex",
    "sensor_lowpass",
    "rear_suspension",
    "none_biodynamic",
    *PAIRS,
    # physics outside the library (truth_sim.FOUND)
    "rear_runout2",
    "rider_knee_friction",
    "bar_sensor_tilt",
    "deck_sensor_offset",
]
MIN_STRENGTH = 0.3
VARIES = {
    "tire_nonlinear_stiffness",
    "tire_enveloping",
    "rider_biodynamics",
    "hand_arm_coupling",
    "frame_flex",
    "sensor_lowpass",
    *PAIRS,
}
#: A pair's ladder stops higher: the weaker effect must stay findable next to the stronger one.
MIN_STRENGTH_OF = {p: 0.6 for p in PAIRS}
#: What the descriptor cannot see (spectral/identifiability.py): the honest answer is [] with the effect named as not
#: testable.
NOT_IDENTIFIABLE = {"tire_nonlinear_stiffness", "tire_enveloping", "sensor_lowpass"}


def truth_label(effect: str) -> str:
    if len(components(effect)) > 1 or found_of(effect):
        return "+".join(answer_of(effect))
    return {"rear_suspension": "unexplained", "none_biodynamic": "none"}.get(effect, effect)


def honest_labels(effect: str) -> set[str]:
    """What an honest diagnosis answers: the effect where the descriptor can see it; else nothing, or, for a
    non-linearity (the hardening tyre) whose coherence loss leaves residual above the floors, ``unexplained``.
    A pair: every identifiable member, with or without the others."""
    parts = components(effect)
    if len(parts) > 1:
        must = [p for p in parts if p not in NOT_IDENTIFIABLE]
        may = [p for p in parts if p in NOT_IDENTIFIABLE]
        return {
            "+".join(sorted(must + list(extra))) or "none"
            for n in range(len(may) + 1)
            for extra in combinations(may, n)
        }
    if effect == "tire_nonlinear_stiffness":
        return {"none", "unexplained"}
    return {"none"} if effect in NOT_IDENTIFIABLE else {truth_label(effect)}


def honest_label(effect: str) -> str:
    return "|".join(sorted(honest_labels(effect)))


def is_honest(row: dict) -> bool:
    """An honest answer, and for physics outside the library an accepted found term (FORMAT.md)."""
    return row["diagnosed"] in honest_labels(row["effect"]) and row.get("found_ok", True)


def strengths(effect: str, n: int) -> list[float]:
    return strength_ladder(n, MIN_STRENGTH_OF.get(effect, MIN_STRENGTH) if effect in VARIES else None)


def generate(root: Path, effect: str, variant: int, strength: float, seed_base: int = 0) -> Path:
    """Write one case unless the folder already holds it (same seed, strength and generator version)."""
    case = root / f"{effect}_{variant}"
    seed = seed_base + 1000 * EFFECTS.index(effect) + variant
    tj = case / "truth.json"
    old = json.loads(tj.read_text()) if tj.exists() and (case / "case.json").exists() else None
    if not old or old.get("seed") != seed or old.get("strength") != strength or old.get("generator") != GENERATOR:
        make_unmeasured_case(case, effect, seed, strength=strength)
        t = json.loads(tj.read_text())
        t["seed"], t["generator"] = seed, GENERATOR
        tj.write_text(json.dumps(t, indent=1))
    return case


def run_case(root: Path, effect: str, variant: int, strength: float, seed_base: int = 0) -> dict:
    """Generate (or reuse) and diagnose one case; its row of the suite."""
    from escooter_rs.diagnosis import diagnose

    case = generate(root, effect, variant, strength, seed_base)
    seed = seed_base + 1000 * EFFECTS.index(effect) + variant
    truth = json.loads((case / "truth.json").read_text())
    t0 = time.perf_counter()
    j = diagnose(case).to_json()
    elapsed = time.perf_counter() - t0
    fitted = [c for c in j["candidates"] if c.get("fitted")]
    return {
        "case": case.name,
        "seed": seed,
        "effect": effect,
        "truth": truth_label(effect),
        "honest": honest_label(effect),
        "strength": strength,
        "diagnosed": "+".join(sorted(j["effects"])) or "none",
        "found": [{k: f.get(k) for k in ("where", "depends_on", "name")} for f in j.get("found", [])],
        "found_ok": found_matches(found_of(effect), j.get("found", [])),
        "runs": [f"{r['iso8608_class']}({r['gd_n0_m3']:.1e})@{r['speed_mps'] * 3.6:.1f}km/h" for r in truth["runs"]],
        "liftoff_nrmse": [round(r["liftoff_nrmse"], 3) for r in truth["runs"] if "liftoff_nrmse" in r],
        **fit_figures(j),
        "top_candidate": max(fitted, key=lambda c: c["score"])["effect"] if fitted else None,
        "top_score": round(max(fitted, key=lambda c: c["score"])["score"], 3) if fitted else None,
        "params": next((c["params"] for c in j["candidates"] if c["accepted"] and c["params"]), {}),
        "time_s": round(elapsed, 1),
    }


def matrix_md(rows: list[dict]) -> str:
    truths = list(dict.fromkeys(r["effect"] for r in rows))
    diag = (
        ["none"]
        + [d for d in sorted({r["diagnosed"] for r in rows}) if d not in ("none", "unexplained")]
        + ["unexplained"]
    )
    out = ["| true \\ diagnosed | " + " | ".join(diag) + " |", "|---" * (len(diag) + 1) + "|"]
    for e in truths:
        cells = []
        want = honest_labels(e)
        for g in diag:
            n = sum(1 for r in rows if r["effect"] == e and r["diagnosed"] == g)
            cells.append(f"**{n}**" if g in want else str(n))
        label = {
            "rear_suspension": "rear_suspension (out of library)",
            "none_biodynamic": "none (biodynamic baseline)",
        }.get(e, e)
        if e in NOT_IDENTIFIABLE:
            label += (
                " (not identifiable: honest answer "
                + " or ".join("[]" if h == "none" else h for h in sorted(honest_labels(e)))
                + ")"
            )
        out.append(f"| {label} | " + " | ".join(cells) + " |")
    return "\n".join(out)


def summary_md(rows: list[dict]) -> str:
    out = [
        "| true effect | honest answers | weakest strength found (what it scales) | held-out RMS NRMSE baseline → "
        "recalibrated → final (median) |",
        "|---|---|---|---|",
    ]
    for e in EFFECTS:
        rs = [r for r in rows if r["effect"] == e]
        if not rs:
            continue
        ok = [r for r in rs if is_honest(r)]
        weakest = min((r["strength"] for r in ok), default=None)
        med = held_out_medians(rs)
        if e in NOT_IDENTIFIABLE:
            ws = f"(not identifiable; {STRENGTH[e]})"
        elif e in VARIES:
            ws = (
                f"{weakest:g}" if weakest is not None else "not found"
            ) + f" ({strength_text(e) if '+' in e else STRENGTH[e]})"
        else:
            ws = strength_text(e)
        out.append(
            f"| {e} | {len(ok)}/{len(rs)} | {ws} | {med['baseline']:.3f} → {med['recalibrated']:.3f} → "
            f"{med['final']:.3f} |"
        )
    return "\n".join(out)


def cases_md(rows: list[dict]) -> str:
    out = [
        "| case | strength | runs: class (Gd(n0), m³) @ speed | diagnosed | RMS NRMSE baseline → recal → final | "
        "held-out (recal → final) | noise floor | top candidate (score) | s |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        mark = "" if is_honest(r) else " ✗"
        n, h = r["rms_nrmse"], r["held_out_nrmse"]
        top = f"{r['top_candidate']} ({r['top_score']:.2f})" if r["top_candidate"] else "–"
        out.append(
            f"| {r['case']} | {r['strength']:g} | {', '.join(r['runs'])} | {r['diagnosed']}{mark} | "
            f"{n['baseline']:.3f} → {n['recalibrated']:.3f} → {n['final']:.3f} | {h['recalibrated']:.3f} → "
            f"{h['final']:.3f} | {r['noise_floor']:.3f} | {top} | {r['time_s']:.1f} |"
        )
    return "\n".join(out)


BEGIN, END = "<!-- unmeasured-suite:begin -->", "<!-- unmeasured-suite:end -->"
HELD_BEGIN, HELD_END = "<!-- unmeasured-heldout:begin -->", "<!-- unmeasured-heldout:end -->"


def write_docs(text: str, rows: list[dict], variants: int, seed_base: int) -> None:
    begin, end, name = (
        (BEGIN, END, "diagnosis_unmeasured_suite.json")
        if seed_base == 0
        else (HELD_BEGIN, HELD_END, "diagnosis_unmeasured_suite_heldout.json")
    )
    cmd = (
        f"python -m tests.reference.unmeasured_suite --variants {variants}"
        + (f" --seed-base {seed_base}" if seed_base else "")
        + " --write-docs"
    )
    write_generated_block(begin, end, cmd, text, rows, name)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--variants", type=int, default=4)
    ap.add_argument("--out", required=True, help="case folder (cases already there with the same seed are reused)")
    ap.add_argument("--effects", default=",".join(EFFECTS))
    ap.add_argument(
        "--seed-base",
        type=int,
        default=0,
        help="added to every case seed: a base > 0 gives cases no rule was chosen on",
    )
    ap.add_argument("--write-docs", action="store_true")
    ap.add_argument(
        "--from-json", help="render (and with --write-docs, write) a finished run's suite.json instead of running"
    )
    ap.add_argument(
        "--generate-only",
        action="store_true",
        help="write the cases and stop (held-out seeds: generate early, diagnose once at the end)",
    )
    a = ap.parse_args()
    root = Path(a.out)
    root.mkdir(parents=True, exist_ok=True)
    if a.generate_only:
        for e in a.effects.split(","):
            for v, s in enumerate(strengths(e, a.variants)):
                print(generate(root, e, v, s, a.seed_base), flush=True)
        return
    if a.from_json:
        saved = json.loads(Path(a.from_json).read_text())
        rows, elapsed, load = saved["rows"], saved["elapsed_s"], saved["load_average"]
    else:
        rows = []
        t0 = time.perf_counter()
        for e in a.effects.split(","):
            if e not in EFFECTS:
                raise SystemExit(f"unknown effect {e!r}; known: {', '.join(EFFECTS)}")
            for v, s in enumerate(strengths(e, a.variants)):
                rows.append(run_case(root, e, v, s, a.seed_base))
                print(json.dumps(rows[-1]), flush=True)
        elapsed, load = time.perf_counter() - t0, os.getloadavg()[0]
        (root / "suite.json").write_text(
            json.dumps({"rows": rows, "elapsed_s": elapsed, "load_average": load}, indent=1)
        )
    right = sum(is_honest(r) for r in rows)
    ident = [r for r in rows if r["effect"] not in NOT_IDENTIFIABLE]
    right_ident = sum(r["diagnosed"] == r["truth"] and r.get("found_ok", True) for r in ident)
    wrong_name = sum(1 for r in rows if r["diagnosed"] not in ("none", "unexplained", r["truth"]))
    diag_s = sum(r["time_s"] for r in rows)
    head = (
        f"{len(rows)} cases ({a.variants} per effect, seed base {a.seed_base}): {right_ident}/{len(ident)} "
        f"identifiable cases right, {right}/{len(rows)} honest answers in all (an effect the descriptor cannot see "
        f"answered [] - or, for the hardening tyre, unexplained), {wrong_name} wrong names; diagnosis {diag_s:.0f} s "
        f"in all ({diag_s / max(1, len(rows)):.1f} s a case), suite {elapsed:.0f} s with case generation, on "
        f"{os.cpu_count()} CPUs (load average {load:.1f} at the end)."
    )
    text = "\n\n".join([head, matrix_md(rows), summary_md(rows), cases_md(rows)])
    print(text)
    if a.write_docs:
        write_docs(text, rows, a.variants, a.seed_base)


if __name__ == "__main__":
    main()
