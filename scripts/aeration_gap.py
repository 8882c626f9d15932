"""How much of the Dahua chutes' gap to the experiment the air accounts for (issue 27: "where a
gap stays, its measured cause"). A single-phase run keeps the clear-water friction factor; the
model's chutes are self-aerated from about 1.8 m down (Chanson's inception length), and air
lowers the friction (Chanson 1994's drag reduction). Each run's end-of-chute dissipation is
carried over to the aerated chute (:func:`sphillway.analysis.aeration.aerated_dissipation`)
and set beside the experiment and the paper's SPH (Gu et al. 2017 §5.4).

    .venv/bin/python scripts/aeration_gap.py --dissipation 62=83.5 45=84.9 31=83.4
    .venv/bin/python scripts/aeration_gap.py --run runs/validation/presets_dahua62_dx0.01_uniform

``--dissipation STEPS=PCT``: a measured end-of-chute dissipation (%) of the STEPS-step chute
(what a run's report says); ``--run``: a run folder of a Dahua preset, read from its
analysis.json. The paper's own SPH values go through the same carry-over for comparison.
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from sphillway.analysis.aeration import aerated_dissipation
from sphillway.analysis.design import StepGeometry
from sphillway.cases.dahua import DROP, STEPS
from sphillway.core.reference import GU_DAHUA_DISSIPATION_PCT

Q = 0.181  # m^2/s, the Dahua model's unit discharge (Gu et al. 2017 §5)
INCEPTION_PAST = True  # every Dahua chute (6.7 m) is longer than Chanson's inception length (1.8-1.9 m)


def geometry(steps: int) -> StepGeometry:
    tread, riser = STEPS[steps]
    return StepGeometry(q=Q, riser=riser, tread=tread, drop=DROP, chute_length=steps * (riser ** 2 + tread ** 2) ** 0.5)


def carried_over(steps: int, pct: float) -> dict:
    """{key: value} of :func:`aerated_dissipation` for ``pct`` % on the ``steps``-step chute."""
    return {r.key: r.value for r in aerated_dissipation(geometry(steps), pct / 100.0, INCEPTION_PAST)}


def from_run(folder: Path) -> tuple[int, float]:
    a = json.loads((folder / "analysis.json").read_text())
    steps = int(a["case"].split("-")[-1])
    return steps, 100.0 * a["energy"]["efficiency_chute_end"]


def table(measured: list[tuple[int, float, str]]) -> str:
    head = ("| chute | single-phase dissipation | f implied | aerated f_e (Chanson C / Hager C) | aerated dissipation "
            "(Chanson C / Hager C) | experiment | aerated minus experiment (points) |\n|---|---|---|---|---|---|---|")
    rows = []
    for steps, pct, label in measured:
        r, exp = carried_over(steps, pct), GU_DAHUA_DISSIPATION_PCT[steps]["exp"]
        a, b = 100 * r["aerated_dissipation_chanson"], 100 * r["aerated_dissipation_hager"]
        rows.append(f"| {steps} steps, {label} | {pct:.1f} % | {r['implied_friction_factor']:.3f} | "
                    f"{r['aerated_friction_factor_chanson']:.3f} / {r['aerated_friction_factor_hager']:.3f} | "
                    f"{a:.1f} / {b:.1f} % | {exp} % | {a - exp:+.1f} / {b - exp:+.1f} |")
    return "\n".join([head] + rows)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--dissipation", nargs="*", default=[], metavar="STEPS=PCT")
    ap.add_argument("--run", nargs="*", default=[], type=Path)
    args = ap.parse_args(argv)
    measured = []
    for item in args.dissipation:
        steps, pct = item.split("=")
        measured.append((int(steps), float(pct), "measured"))
    measured += [(*from_run(folder), folder.name) for folder in args.run]
    measured += [(steps, ref["sph"], "the paper's SPH") for steps, ref in GU_DAHUA_DISSIPATION_PCT.items()]
    print(table(measured))
    return 0


if __name__ == "__main__":
    sys.exit(main())
