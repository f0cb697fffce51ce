"""Write the measured-road example cases shipped with the package (python/escooter_rs/examples/cases/m01 ...).

    .venv/bin/python -m tests.reference.make_example_cases [--out python/escooter_rs/examples/cases]

Each is a case of the independent truth simulator (tests/reference/truth_sim.py ``make_case``, its
own physics, never the package's) with fixed seeds, small: 3 runs of 2 s at 500 Hz over one block
each (A/B/C of seed 000 Table 1), the road at 2 mm. One case per effect family of the library, one
with parameter errors only, two with two effects at once, and two with physics outside the library
(their answers carry the accepted ``found`` place and dependence, FORMAT.md). Their answers go into the merged
``answers.json`` beside them (other entries, e.g. the unmeasured-road cases, are kept), and
``truth.json`` in each case says what was concealed (the diagnosis never reads it).
tests/validation/test_diagnose_examples.py diagnoses every case listed there.

The seeds are outside every concealed-suite seed (suite seeds are below 100 000). They were drawn
once; the cases are examples to read, not an evaluation: the suite (docs/diagnosis.md section 8)
is that.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from .truth_sim import make_case

ROOT = Path(__file__).resolve().parents[2]
#: name -> (concealed class, seed, strength, what the case shows, for the README and case.json)
CASES = {
    "m01": (
        "tire_liftoff",
        900_501,
        1.0,
        "a wheel leaves the ground after the block: the bilateral baseline pulls it back",
    ),
    "m02": ("tire_nonlinear_stiffness", 900_102, 1.0, "the tyres harden with deflection"),
    "m03": ("tire_enveloping", 900_103, 1.0, "the tyres' contact patch smooths the blocks"),
    "m04": ("rider_biodynamics", 900_104, 1.0, "the standing rider is a 2-DOF body, not rigid"),
    "m05": (
        "hand_arm_foreaft",
        900_105,
        1.0,
        "the hands couple the handlebar to the rider, vertically and fore and aft",
    ),
    "m06": ("frame_flex", 900_106, 1.0, "the stem is compliant: the handlebar rings at tens of Hz"),
    "m07": ("sensor_lowpass", 900_107, 1.0, "the accelerometers low-pass every channel"),
    "m08": ("none", 900_108, 1.0, "parameter errors only: recalibration explains it"),
    "m09": ("frame_flex+sensor_lowpass", 900_109, 1.0, "two effects at once: a compliant stem and low-pass sensors"),
    "m10": ("rear_runout2", 900_110, 1.0, "outside the library: the rear wheel is out of round, twice per revolution"),
    "m11": (
        "bar_sensor_tilt",
        900_111,
        1.0,
        "outside the library: the handlebar sensor is tilted and reads part of the fore-aft acceleration",
    ),
    "m12": (
        "frame_flex+rider_biodynamics",
        900_112,
        1.0,
        "two effects at once: a compliant stem and a 2-DOF standing rider",
    ),
}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=str(ROOT / "python" / "escooter_rs" / "examples" / "cases"))
    ap.add_argument("--only", help="comma-separated case names")
    a = ap.parse_args()
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    answers_path = out / "answers.json"
    answers = json.loads(answers_path.read_text()) if answers_path.exists() else {}
    for name, (effect, seed, strength, _) in CASES.items():
        if a.only and name not in a.only.split(","):
            continue
        desc = (
            "Reference e-scooter (no suspension), one standing rider, 3 passes over lumped obstacles at 500 Hz; "
            "made by the project's independent truth simulator (tests/reference/make_example_cases.py)."
        )
        answers[name] = make_case(out / name, effect, seed=seed, strength=strength, compact=True, description=desc)
        print(name, effect, answers[name], flush=True)
    answers_path.write_text(json.dumps(dict(sorted(answers.items())), indent=1) + "\n")


if __name__ == "__main__":
    main()
