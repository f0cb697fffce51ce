"""Concealed-effect suite: random truth cases per effect, diagnosed; confusion matrix, fit gain, weakest strength.

    .venv/bin/python -m tests.reference.concealed_suite --variants 4 [--out DIR] [--effects a,b] [--write-docs]

Each variant of an effect is its own random case (tests/reference/truth_sim.py ``make_case``:
rider mass, parameter errors, obstacles, speeds, offsets, noise, bias) at a strength from a
geometric ladder 1 -> ``MIN_STRENGTH`` (what the strength scales: ``truth_sim.STRENGTH``).
``--write-docs`` replaces the generated block of ``docs/diagnosis.md`` (between the
``concealed-suite`` markers) and writes ``docs/diagnosis_suite.json``. Not a pytest test (minutes of CPU);
tests/validation/test_diagnose_concealed.py runs a seeded subset through :func:`run_case`.
"""

from __future__ import annotations

import argparse
import json
import os
import tempfile
import time
from pathlib import Path

import numpy as np

from .suite_common import fit_figures, held_out_medians, strength_ladder, write_generated_block
from .truth_sim import answer_of, components, found_of, make_case, strength_text

#: A case's seed is seed_base + 1000 x its effect's index here + its variant: append, never reorder.
#: Two effects at once, across the library (ex05 and ex06 are the first two).
PAIRS = [
    "frame_flex+sensor_lowpass",
    "rider_biodynamics+tire_nonlinear_stiffness",
    "frame_flex+tire_liftoff",
    "sensor_lowpass+tire_enveloping",
    "frame_flex+tire_nonlinear_stiffness",
    "rider_biodynamics+tire_enveloping",
    "rider_biodynamics+tire_liftoff",
    "frame_flex+hand_arm_coupling",
    "frame_flex+tire_enveloping",
    "hand_arm_coupling+sensor_lowpass",
    "frame_flex+rider_biodynamics",
]
#: More pairs: a sensor low-pass, tyre enveloping and a flexible stem next to the others.
PAIRS_2 = [
    "frame_flex+rider_biodynamics",
    "tire_enveloping+tire_liftoff",
    "hand_arm_coupling+tire_enveloping",
    "tire_enveloping+tire_nonlinear_stiffness",
    "rider_biodynamics+sensor_lowpass",
    "sensor_lowpass+tire_nonlinear_stiffness",
]
#: Physics outside the library (truth_sim.FOUND: the right answer is unexplained with a found term),
#: and the parameter-errors-only control of the 5 s two-block runs.
OUTSIDE = [
    "rear_runout2",
    "front_bump_stop",
    "rider_knee_friction",
    "bar_sensor_tilt",
    "deck_sensor_offset",
    "rear_tire_softening",
    "none_long",
]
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
    # The hand-arm's fore-aft element, 200 Hz sensors (and their control), a time-local change
    "hand_arm_foreaft",
    "sensor_lowpass_200",
    "none_200",
    "posture_change",
    *PAIRS,
    *OUTSIDE,
    *PAIRS_2,
    # A wheel out of round whose angle at each run's start is its own.
    "front_runout1",
]
#: Effects whose strength the ladder varies, and the weakest rung of each ladder.
MIN_STRENGTH = 0.3
VARIES = {
    "tire_nonlinear_stiffness",
    "tire_enveloping",
    "rider_biodynamics",
    "hand_arm_coupling",
    "frame_flex",
    "sensor_lowpass",
    "hand_arm_foreaft",
    "sensor_lowpass_200",
    *PAIRS,
    *PAIRS_2,
}
#: Ladders that stop higher: a 2nd-order sensor far above 100 Hz is invisible at 200 Hz sampling; a pair's
#: weaker effect must stay findable next to the stronger one.
MIN_STRENGTH_OF = {"sensor_lowpass_200": 0.6, **{p: 0.6 for p in PAIRS + PAIRS_2}}
#: What an out-of-library or control class is called in the tables.
LABELS = {
    "rear_suspension": "rear_suspension → unexplained",
    "none_biodynamic": "none (biodynamic baseline)",
    "none_200": "none (200 Hz)",
    "posture_change": "posture_change (time-local) → unexplained",
    "hand_arm_foreaft": "hand_arm_coupling with its fore-aft element",
    "sensor_lowpass_200": "sensor_lowpass, 2nd order at 200 Hz",
}


def found_matches(expected: dict | None, found: list[dict]) -> bool:
    """FORMAT.md's rule: one ``found`` entry with an accepted ``where`` and ``depends_on`` (True where none is asked
    for)."""
    if not expected:
        return True
    return any(f.get("where") in expected["where"] and f.get("depends_on") in expected["depends_on"] for f in found)


def is_right(row: dict) -> bool:
    """The exact effect set, and for physics outside the library an accepted found term."""
    return row["diagnosed"] == row["truth"] and row.get("found_ok", True)


def truth_label(effect: str) -> str:
    return "+".join(answer_of(effect)) or "none"


def effect_label(effect: str) -> str:
    return LABELS.get(effect, effect)


def strengths(effect: str, n: int) -> list[float]:
    return strength_ladder(n, MIN_STRENGTH_OF.get(effect, MIN_STRENGTH) if effect in VARIES else None)


def run_case(root: Path, effect: str, variant: int, strength: float, seed_base: int = 0) -> dict:
    """Generate and diagnose one case; its row of the suite."""
    from escooter_rs.diagnosis import diagnose

    case = root / f"{effect}_{variant}"
    make_case(case, effect, seed=seed_base + 1000 * EFFECTS.index(effect) + variant, strength=strength)
    t = time.perf_counter()
    j = diagnose(case).to_json()
    truth = json.loads((case / "truth.json").read_text())
    return {
        "case": case.name,
        "seed": seed_base + 1000 * EFFECTS.index(effect) + variant,
        "effect": effect,
        "truth": truth_label(effect),
        "strength": strength,
        "diagnosed": "+".join(sorted(e for e in j["effects"] if e != "none")) or "none",
        "found": [{k: f.get(k) for k in ("where", "depends_on", "name")} for f in j.get("found", [])],
        "found_ok": found_matches(found_of(effect), j.get("found", [])),
        "runs": [f"{r['obstacle']}@{r['speed_mps'] * 3.6:.1f}km/h" for r in truth["runs"]],
        **fit_figures(j),
        "top_candidate": max(j["candidates"], key=lambda c: c["score"])["effect"] if j["candidates"] else None,
        "time_s": round(time.perf_counter() - t, 1),
        "load_average": round(os.getloadavg()[0], 1),
    }


def _run_case_args(args: tuple) -> dict:
    return run_case(*args)


def matrix_md(rows: list[dict]) -> str:
    """Confusion matrix of the one-effect classes (rows: the class concealed; bold: the right answer)."""
    singles = [e for e in EFFECTS if len(components(e)) == 1 and any(r["effect"] == e for r in rows)]
    diag = (
        ["none"]
        + [
            d
            for d in sorted({r["diagnosed"] for r in rows if r["effect"] in singles})
            if d not in ("none", "unexplained")
        ]
        + ["unexplained"]
    )
    out = ["| true \\ diagnosed | " + " | ".join(diag) + " |", "|---" * (len(diag) + 1) + "|"]
    for e in singles:
        cells = []
        for g in diag:
            n = sum(1 for r in rows if r["effect"] == e and r["diagnosed"] == g)
            cells.append(f"**{n}**" if g == truth_label(e) else str(n))
        out.append(f"| {effect_label(e)} | " + " | ".join(cells) + " |")
    return "\n".join(out)


def jaccard(a: str, b: str) -> float:
    """The scorer's partial credit |A n B| / |A u B| ("none" is the empty set; two empty sets score 1)."""
    sa, sb = (set(x.split("+")) - {"none"} for x in (a, b))
    return 1.0 if not sa and not sb else len(sa & sb) / len(sa | sb)


def pairs_md(rows: list[dict]) -> str:
    """Two-effect classes: how many exactly right, one of the two, a wrong name; mean partial credit."""
    pairs = [e for e in EFFECTS if len(components(e)) > 1 and any(r["effect"] == e for r in rows)]
    if not pairs:
        return ""
    out = [
        "| two effects concealed | both (exact) | one of the two only | a wrong name | none / unexplained | mean "
        "partial credit | diagnosed |",
        "|---|---|---|---|---|---|---|",
    ]
    for e in pairs:
        rs = [r for r in rows if r["effect"] == e]
        truth = set(answer_of(e))
        got = [set(r["diagnosed"].split("+")) - {"none"} for r in rs]
        exact = sum(g == truth for g in got)
        one = sum(bool(g) and g < truth for g in got)
        wrong = sum(bool(g - truth - {"unexplained"}) for g in got)
        empty = sum(not g or g == {"unexplained"} for g in got)
        credit = float(np.mean([jaccard(r["diagnosed"], r["truth"]) for r in rs]))
        out.append(
            f"| {e} | {exact}/{len(rs)} | {one} | {wrong} | {empty} | {credit:.2f} | "
            f"{', '.join(r['diagnosed'] for r in rs)} |"
        )
    return "\n".join(out)


def outside_md(rows: list[dict]) -> str:
    """Physics outside the library: the answer, the found terms and whether one has an accepted place and dependence."""
    rs = [r for r in rows if found_of(r["effect"])]
    if not rs:
        return ""
    out = ["| case | concealed | diagnosed | found (where / depends_on) | accepted |", "|---|---|---|---|---|"]
    for r in rs:
        exp = found_of(r["effect"]) or {}
        got = ", ".join(f"{f['where']} / {f['depends_on']}" for f in r.get("found", [])) or "-"
        want = f"{'|'.join(exp['where'])} / {'|'.join(exp['depends_on'])}"
        out.append(
            f"| {r['case']} | {r['effect']} ({want}) | {r['diagnosed']} | {got} | {'yes' if is_right(r) else 'no'} |"
        )
    return "\n".join(out)


def summary_md(rows: list[dict]) -> str:
    out = [
        "| true effect | right | weakest strength found (what it scales) | held-out RMS NRMSE baseline → "
        "recalibrated → final (median) |",
        "|---|---|---|---|",
    ]
    for e in EFFECTS:
        rs = [r for r in rows if r["effect"] == e]
        if not rs:
            continue
        ok = [r for r in rs if is_right(r)]
        weakest = min((r["strength"] for r in ok), default=None)
        med = held_out_medians(rs)
        ws = (
            strength_text(e)
            if e not in VARIES
            else (f"{weakest:g}" if weakest is not None else "not found") + f" ({strength_text(e)})"
        )
        out.append(
            f"| {effect_label(e)} | {len(ok)}/{len(rs)} | {ws} | {med['baseline']:.3f} → {med['recalibrated']:.3f} → "
            f"{med['final']:.3f} |"
        )
    return "\n".join(out)


def cases_md(rows: list[dict]) -> str:
    out = [
        "| case | strength | runs | diagnosed | RMS NRMSE baseline → recal → final | held-out (recal → final) | "
        "noise floor | s (load) |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        mark = "" if is_right(r) else " ✗"
        n, h = r["rms_nrmse"], r["held_out_nrmse"]
        out.append(
            f"| {r['case']} | {r['strength']:g} | {', '.join(r['runs'])} | {r['diagnosed']}{mark} | "
            f"{n['baseline']:.3f} → {n['recalibrated']:.3f} → {n['final']:.3f} | {h['recalibrated']:.3f} → "
            f"{h['final']:.3f} | {r['noise_floor']:.3f} | {r['time_s']:.0f} "
            f"({r.get('load_average', float('nan')):.1f}) |"
        )
    return "\n".join(out)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--variants", type=int, default=3)
    ap.add_argument(
        "--pair-variants", type=int, default=None, help="variants of each two-effect class (default: --variants)"
    )
    ap.add_argument("--jobs", type=int, default=1, help="cases diagnosed at once (each in its own process)")
    ap.add_argument("--out", help="case folder (default: a temporary one)")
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
        "--cases",
        help=(
            "only these cases, as effect:variant,... (each at its ladder's strength for --variants / "
            "--pair-variants); replaces --effects"
        ),
    )
    a = ap.parse_args()
    if a.from_json:
        saved = json.loads(Path(a.from_json).read_text())
        rows, elapsed, load = saved["rows"], saved["elapsed_s"], saved["load_average"]
    else:
        root = Path(a.out) if a.out else Path(tempfile.mkdtemp(prefix="concealed_"))
        rows = []
        t0 = time.perf_counter()
        todo = []
        picked = (
            [c.rsplit(":", 1) for c in a.cases.split(",")] if a.cases else [(e, None) for e in a.effects.split(",")]
        )
        for e, only in picked:
            if e not in EFFECTS:
                raise SystemExit(f"unknown effect {e!r}; known: {', '.join(EFFECTS)}")
            n = a.pair_variants if a.pair_variants is not None and len(components(e)) > 1 else a.variants
            ladder = list(enumerate(strengths(e, n)))
            if only is not None:
                if not only.isdigit() or int(only) >= n:
                    raise SystemExit(
                        f"--cases {e}:{only}: the variant must be a whole number below the class's {n} variants"
                    )
                ladder = [ladder[int(only)]]
            todo += [(root, e, v, s, a.seed_base) for v, s in ladder]
        if a.jobs > 1:
            from concurrent.futures import ProcessPoolExecutor

            with ProcessPoolExecutor(a.jobs) as ex:
                for row in ex.map(_run_case_args, todo):
                    rows.append(row)
                    print(json.dumps(row), flush=True)
        else:
            for args in todo:
                rows.append(run_case(*args))
                print(json.dumps(rows[-1]), flush=True)
        elapsed, load = time.perf_counter() - t0, os.getloadavg()[0]
        (root / "suite.json").write_text(
            json.dumps({"rows": rows, "elapsed_s": elapsed, "load_average": load}, indent=1)
        )
    right = sum(is_right(r) for r in rows)
    pv = a.pair_variants if a.pair_variants is not None else a.variants
    head = (
        f"{len(rows)} cases ({a.variants} per one-effect class, {pv} per two-effect class, seed base {a.seed_base}), "
        f"{right} diagnosed right (exact set); {elapsed:.0f} s on {os.cpu_count()} CPUs (load average {load:.1f} at "
        "the end)."
    )
    text = "\n\n".join(
        t for t in [head, matrix_md(rows), pairs_md(rows), outside_md(rows), summary_md(rows), cases_md(rows)] if t
    )
    print(text)
    if a.write_docs:
        write_docs(text, rows, a.variants, a.seed_base, a.pair_variants)


BEGIN, END = "<!-- concealed-suite:begin -->", "<!-- concealed-suite:end -->"
HELD_BEGIN, HELD_END = "<!-- concealed-heldout:begin -->", "<!-- concealed-heldout:end -->"


def write_docs(
    text: str, rows: list[dict], variants: int, seed_base: int = 0, pair_variants: int | None = None
) -> None:
    """Replace a generated block of docs/diagnosis.md and write its rows as JSON.

    Seed base 0 (the suite the rules were developed on): the ``concealed-suite`` block and
    docs/diagnosis_suite.json; any other base (held-out seeds): the ``concealed-heldout`` block and
    docs/diagnosis_suite_heldout.json.
    """
    begin, end, name = (
        (BEGIN, END, "diagnosis_suite.json")
        if seed_base == 0
        else (HELD_BEGIN, HELD_END, "diagnosis_suite_heldout.json")
    )
    cmd = (
        f"python -m tests.reference.concealed_suite --variants {variants}"
        + (f" --pair-variants {pair_variants}" if pair_variants is not None else "")
        + (f" --seed-base {seed_base}" if seed_base else "")
        + " --write-docs"
    )
    write_generated_block(begin, end, cmd, text, rows, name)


if __name__ == "__main__":
    main()
