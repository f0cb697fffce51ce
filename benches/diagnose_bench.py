"""Wall time of `diagnose()` per shared example case (target: <= 30 s per case on 2 cores at load <= 2).

    .venv/bin/python benches/diagnose_bench.py [ex01 ex02 ...] [--profile OUT.prof]

Prints wall and CPU seconds per case (CPU: all threads of the process, less sensitive to what else
loads the machine) with the pipeline's stage timings, the answer, the number of simulations sent
to the Rust core and the load average before and after. Not a test: timings depend on the
machine's load (say which machine and load when quoting them).
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
EXAMPLES = Path(os.environ.get("ESCOOTER_SHARED", ROOT.parent / "shared")) / "recordings" / "examples"


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("cases", nargs="*", default=["ex01", "ex02", "ex03", "ex04", "ex05", "ex06"])
    ap.add_argument("--profile", help="write a cProfile of the first case here")
    a = ap.parse_args()
    from escooter_rs import _core
    from escooter_rs.diagnosis import diagnose

    calls = {"batches": 0, "jobs": 0}
    original = _core.acquire_batch

    def counted(models, roads, jobs, **kw):
        calls["batches"] += 1
        calls["jobs"] += len(jobs)
        return original(models, roads, jobs, **kw)

    _core.acquire_batch = counted  # type: ignore[assignment]
    print(f"# {os.cpu_count()} CPUs, load average {os.getloadavg()[0]:.2f} at start, build {_core.build_profile}")
    for i, name in enumerate(a.cases):
        path = EXAMPLES / name if not Path(name).is_dir() else Path(name)
        calls.update(batches=0, jobs=0)
        load0 = os.getloadavg()[0]
        t = time.perf_counter()
        cpu = time.process_time()
        if a.profile and i == 0:
            import cProfile

            prof = cProfile.Profile()
            d = prof.runcall(diagnose, path)
            prof.dump_stats(a.profile)
        else:
            d = diagnose(path)
        wall = time.perf_counter() - t
        cpu = time.process_time() - cpu
        stages = ", ".join(f"{k} {v:.1f}" for k, v in d.timings_s.items() if k != "total")
        j = d.to_json()
        val = j["fit"]["validation"]
        nr = " -> ".join(f"{j['fit'][k]['rms_nrmse']:.3f}" for k in ("baseline", "recalibrated", "final"))
        print(
            f"{path.name}: {wall:.1f} s wall, {cpu:.1f} s CPU (all threads)  ({stages})  effects={d.effects}  "
            f"{calls['jobs']} simulations in {calls['batches']} batches  load {load0:.2f} -> "
            f"{os.getloadavg()[0]:.2f}\n    RMS NRMSE baseline -> recalibrated -> final {nr}; held-out "
            f"{val['held_out_runs']} {val['recalibrated_nrmse']:.3f} -> {val['final_nrmse']:.3f}; accepted params "
            f"{[c['params'] for c in j['candidates'] if c['accepted']]}",
            flush=True,
        )


if __name__ == "__main__":
    sys.exit(main())
