"""The validation campaign at the paper's resolution (issue 13): the runs, in lanes that each
run one one-thread run at a time (two lanes = the two cores of a small machine; lane C holds
the checks of the paper's scheme without artificial viscosity).

    .venv/bin/python scripts/validation_campaign.py list
    nohup .venv/bin/python scripts/validation_campaign.py run --lane A > runs/validation/A.log 2>&1 &
    nohup .venv/bin/python scripts/validation_campaign.py run --lane B > runs/validation/B.log 2>&1 &
    nohup .venv/bin/python scripts/validation_campaign.py run --lane C > runs/validation/C.log 2>&1 &

Each run goes to ``runs/validation/NAME``. A lane starts what has no folder, resumes what was
stopped (its checkpoint), and skips what has finished, so stopping a lane (or the machine)
loses at most the time since the last checkpoint; start it again to go on. Every run is a
plain ``sphillway run`` with documented defaults: nothing here is tuned to the paper's
numbers.
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "runs" / "validation"
SPHILLWAY = str(Path(sys.executable).with_name("sphillway"))
CHECKPOINT_S = "300"

# Table 1 of Gu et al. (2017): the three critical depths; the inlet feeds the spillway
TABLE1_HC = (0.07935, 0.0716, 0.0635)


def _mm(hc: float, dx: float) -> tuple[str, list[str]]:
    return f"mm_hc{hc:g}_dx{dx:g}", ["meireles-matos", "--inflow", "inlet", "--hc", str(hc), "--dx", str(dx),
                                     "--t-end", "12"]


def _dahua(steps: int, dx: float, alpha: float | None = None) -> tuple[str, list[str]]:
    """The paper's 20 s, no steady stop (the crest gauge settles long before the chute flow
    does); ``alpha``: another artificial viscosity than the preset's 0.05 (0: the paper's
    laminar + SPS scheme, DESIGN §1 and §6)."""
    name = f"dahua{steps}_dx{dx:g}" + ("" if alpha is None else f"_alpha{alpha:g}")
    return name, ([f"dahua-{steps}", "--inflow", "inlet", "--dx", str(dx), "--t-end", "20"]
                  + ([] if alpha is None else ["--alpha", str(alpha)]))


def _dam_break(dx: float, alpha: float | None = None) -> tuple[str, list[str]]:
    """The dam break; ``alpha``: another artificial viscosity than the preset's (a scheme
    option tried on the late-time front, not a value fitted to it)."""
    name = f"dam_break_dx{dx:g}" + ("" if alpha is None else f"_alpha{alpha:g}")
    return name, ["dam-break", "--dx", str(dx), "--t-end", "0.62"] + ([] if alpha is None else ["--alpha", str(alpha)])


def _case_file(name: str, file: str, dx: float | None = None) -> tuple[str, list[str]]:
    """A run of one of examples/validation's case files (scheme keys the command line lacks);
    ``dx``: another spacing than the file's."""
    return name, [str(ROOT / "examples" / "validation" / file)] + ([] if dx is None else ["--dx", str(dx)])


def _dahua_delta(steps: int, dx: float) -> tuple[str, list[str]]:
    """The paper's scheme (alpha 0) with delta-SPH instead of the Shepard filter
    (examples/validation/dahuaNN_alpha0_delta.toml) at spacing ``dx``."""
    return _case_file(f"dahua{steps}_dx{dx:g}_alpha0_delta", f"dahua{steps}_alpha0_delta.toml", dx)


#: the runs of each lane, in order (cheap ones first, so that every item has a first number soon;
#: the third Dahua geometry at dx = 0.01 m goes before the long dx = 0.004 m run, so that the
#: convergence series of item 4 is complete first)
LANES = {
    "A": [_mm(0.07935, 0.01), _mm(0.0635, 0.01), _mm(0.0716, 0.01), _dam_break(0.01), _dam_break(0.01, alpha=0.0), _mm(0.0716, 0.005),
          _mm(0.07935, 0.005), _mm(0.0635, 0.005), _mm(0.0716, 0.0067), _mm(0.07935, 0.0067),
          _mm(0.0635, 0.0067), _dahua(62, 0.01), _mm(0.0716, 0.004)],
    "B": [_dahua(45, 0.02), _dahua(31, 0.02), _dahua(62, 0.02), _dahua(45, 0.015), _dahua(31, 0.015),
          _dahua(62, 0.015), _dam_break(0.005), _dahua(45, 0.01), _dahua(31, 0.01)],
    # the paper's scheme (no artificial viscosity; with delta-SPH, which keeps the approach
    # stable) on the chutes that dissipate least, then its own convergence series and ranking
    "C": [_dahua(45, 0.015, alpha=0.0), _dahua_delta(45, 0.015), _dahua_delta(62, 0.015),
          _dahua_delta(45, 0.02), _dahua_delta(45, 0.01), _dahua_delta(31, 0.015), _dahua_delta(31, 0.02),
          _dahua_delta(62, 0.02), _dahua(62, 0.015, alpha=0.0),
          # the inlet's power-law profile, which does not feed a near-bed jet ("Fast eddies")
          _case_file("dahua45_dx0.01_alpha0_delta_power", "dahua45_alpha0_delta_power.toml", 0.01)],
}


def state(folder: Path) -> str:
    """'new', 'finished', 'unstable' or 'stopped' (a checkpoint to resume from)."""
    summary = folder / "summary.json"
    if not folder.exists():
        return "new"
    if summary.exists():
        status = json.loads(summary.read_text()).get("status")
        if status in ("finished", "unstable"):
            return status
    return "stopped" if (folder / "checkpoint.h5").exists() else "new"


def run_lane(lane: str) -> None:
    env = dict(os.environ, NUMBA_NUM_THREADS="1")
    for name, args in LANES[lane]:
        folder = OUT / name
        s = state(folder)
        if s in ("finished", "unstable"):
            print(f"{name}: {s}, skipped", flush=True)
            continue
        if s == "stopped":
            cmd = [SPHILLWAY, "resume", str(folder), "--threads", "1"]
        else:
            cmd = [SPHILLWAY, "run", *args, "--threads", "1", "--checkpoint-every", CHECKPOINT_S,
                   "--out", str(folder), "--overwrite"]
        print(f"{name}: {' '.join(cmd)}", flush=True)
        rc = subprocess.call(cmd, env=env, cwd=ROOT)
        print(f"{name}: exit {rc}", flush=True)
        if rc == 130:  # interrupted: the lane stops with it
            return


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="command", required=True)
    sub.add_parser("list", help="every run and where it stands")
    run = sub.add_parser("run", help="run one lane's queue")
    run.add_argument("--lane", choices=sorted(LANES), required=True)
    args = ap.parse_args()
    OUT.mkdir(parents=True, exist_ok=True)
    if args.command == "list":
        for lane, runs in LANES.items():
            for name, cmd in runs:
                print(f"{lane} {name:24s} {state(OUT / name):9s} sphillway run {' '.join(cmd)}")
        return 0
    run_lane(args.lane)
    return 0


if __name__ == "__main__":
    sys.exit(main())
