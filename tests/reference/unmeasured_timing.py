"""Timings of the spectral (unmeasured-road) diagnosis's pieces on a shared example (not a test: report them with the
load).

    .venv/bin/python -m tests.reference.unmeasured_timing [CASE_DIR]

Prints the cost of one descriptor evaluation (a new model: two core frequency-response calls and
the modes per run; new speeds only: no core call), of the recalibration from one start and of the
frame_flex candidate from its starts, with the load average (the machine is shared).
"""

from __future__ import annotations

import os
import sys
import time

from .paths import SHARED


def main() -> None:
    from escooter_rs.diagnosis import load_case
    from escooter_rs.diagnosis.effects import LIBRARY
    from escooter_rs.diagnosis.params import baseline_params
    from escooter_rs.diagnosis.spectral.descriptors import prepare
    from escooter_rs.diagnosis.spectral.fit import Problem, fit_from_starts

    case = load_case(sys.argv[1] if len(sys.argv) > 1 else SHARED / "recordings" / "examples" / "ex07")
    t = time.perf_counter()
    spectra = {r.id: prepare(r) for r in case.runs}
    t_prep = time.perf_counter() - t
    bp = baseline_params(case.model)
    p0 = {q.name: q.x0 for q in bp}
    sp = {r: s.nominal_speed_mps for r, s in spectra.items()}
    P = Problem(case.model, [], bp, spectra)
    P.evaluate(p0, sp, list(spectra))
    n = 30
    t = time.perf_counter()
    for i in range(n):
        P.evaluate(
            dict(p0, tire_front_k=1 + 0.001 * i), sp, list(spectra)
        )  # a new model each time: core calls included
    t_eval = (time.perf_counter() - t) / n
    t = time.perf_counter()
    for i in range(n):
        P.evaluate(p0, {r: v * (1 + 0.0001 * i) for r, v in sp.items()}, list(spectra))  # speeds only: cached responses
    t_speed = (time.perf_counter() - t) / n
    t = time.perf_counter()
    rec = fit_from_starts(P, [p0], sp, list(spectra))
    t_rec = time.perf_counter() - t
    flex = next(e for e in LIBRARY if e.name == "frame_flex")
    Pf = Problem(case.model, [flex], bp, spectra)
    t = time.perf_counter()
    f = fit_from_starts(
        Pf, [dict(rec.params, **s) for s in flex.starts], rec.speeds, list(spectra)[:-1] or list(spectra)
    )
    t_flex = time.perf_counter() - t
    print(f"{case.name}, {len(case.runs)} runs; load average {os.getloadavg()[0]:.1f} on 2 cores")
    print(f"prepare (FFT, band, noise, 3 runs): {t_prep * 1e3:.0f} ms (first call imports scipy)")
    print(
        f"evaluation, new model (2 core calls + modes per run): {t_eval * 1e3:.1f} ms; same model, new speeds: "
        f"{t_speed * 1e3:.1f} ms"
    )
    print(f"recalibration from one start (all runs): {t_rec:.2f} s, {P.n_eval} run evaluations, {P.n_core} core calls")
    print(
        f"frame_flex candidate ({len(Pf.params)} parameters, fit runs): {t_flex:.2f} s, {Pf.n_eval} run evaluations; "
        f"flex {f.params['flex_hz']:.2f} Hz"
    )


if __name__ == "__main__":
    main()
