"""The largest stable Courant number of each integrator on every preset: each (case,
integrator, CFL) run once at a coarse dx for a few simulated seconds, one JSON row each
(appended to ``--out``, so an interrupted campaign resumes where it stopped):

    .venv/bin/python benchmarks/stable_cfl.py [--out benchmarks/stable_cfl.jsonl] [--threads 1]

A row says whether the run finished, the fast-flow episodes the flow watch saw (fluid above
0.3 c0: not the flow the case expects), the fastest fluid speed in units of c0, the fluid's
density range at the end, the steps, the mean dt and the CPU time per particle per simulated
second. A CFL counts as stable for a case when the run finishes with no fast-flow episode
and the density range stays within that of the predictor-corrector at CFL 0.2.
"""
from __future__ import annotations

import argparse
import json
import math
import time
from dataclasses import replace
from pathlib import Path

import numba
import numpy as np

from sphillway.cases import build_preset
from sphillway.cases.casefile import load_case_file
from sphillway.solver.checks import InstabilityError
from sphillway.simulation import Simulation

ROOT = Path(__file__).resolve().parents[1]

#: (label, how to build it at its coarse resolution, simulated seconds)
CASES = (
    ("dam-break", lambda: build_preset("dam-break", dx=0.02), 1.0),  # the impact on the far wall at 0.6-1 s
    ("hydrostatic-tank", lambda: build_preset("hydrostatic-tank", dx=0.02), 2.0),
    ("poiseuille", lambda: build_preset("poiseuille"), 1.5),
    ("channel", lambda: build_preset("channel", dx=0.02), 4.0),
    ("meireles-matos inlet", lambda: build_preset("meireles-matos", dx=0.02, inflow="inlet"), 5.0),
    ("meireles-matos paddle", lambda: build_preset("meireles-matos", dx=0.02), 3.0),
    ("dahua-45", lambda: build_preset("dahua-45", dx=0.03), 3.0),
    ("dam30 (spillway)", lambda: load_case_file(ROOT / "examples/dam30/dam30.toml", dx=0.4), 20.0),
)
RUNS = (("predictor-corrector", 0.2), ("predictor-corrector", 0.3), ("pec", 0.2), ("pec", 0.25), ("pec", 0.3),
        ("ab3", 0.3), ("ab3", 0.4))


def timed_run(sim: Simulation) -> tuple[str, float]:
    """Run ``sim`` to its end: (its status, or what made it unstable; the CPU seconds)."""
    c0 = time.process_time()
    try:
        status = sim.run()["status"]
    except InstabilityError as e:
        status = f"unstable: {e}"
    return status, time.process_time() - c0


def one(label: str, make, t_end: float, integrator: str, cfl: float) -> dict:
    case = make()
    case = replace(case, scheme=case.scheme.with_(integrator=integrator, cfl=cfl), t_end=t_end)
    sim = Simulation(case, progress_seconds=1e9, snapshots=False)
    status, cpu = timed_run(sim)
    p = sim.particles
    fluid = p.kind == 0
    watch = sim.flow_watch.summary()
    return {"case": label, "integrator": integrator, "cfl": cfl, "status": status, "t": round(sim.t, 4),
            "steps": sim.step, "mean_dt_s": sim.t / max(sim.step, 1), "particles": int(p.n),
            "fast_flow_episodes": len(watch["episodes"]), "checks_above_mach_warn": watch["checks_above"],
            "fastest_mach": round(float(np.hypot(p.u[fluid], p.v[fluid]).max(initial=0.0)) / case.eos.c0, 3),
            "fluid_density_range": [round(float(p.rho[fluid].min(initial=math.inf)), 1),
                                    round(float(p.rho[fluid].max(initial=-math.inf)), 1)],
            "cpu_ms_per_particle_per_simulated_s": round(1e3 * cpu / (p.n * max(sim.t, 1e-12)), 3)}


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", default=str(ROOT / "benchmarks/stable_cfl.jsonl"), help="rows are appended; benchmarks/stable_cfl_2026-12-18.jsonl holds BENCHMARKS.md's")
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--cases", nargs="*", help="the labels to run (default all), in this order")
    ap.add_argument("--runs", nargs="*", help="integrator:CFL pairs to run (default: all of RUNS)")
    args = ap.parse_args()
    numba.set_num_threads(args.threads)
    out = Path(args.out)
    done = set()
    if out.exists():
        done = {(r["case"], r["integrator"], r["cfl"]) for r in map(json.loads, out.read_text().splitlines())}
    chosen = {c[0]: c for c in CASES}
    for label, make, t_end in [chosen[k] for k in args.cases] if args.cases else CASES:
        runs = [(r.split(":")[0], float(r.split(":")[1])) for r in args.runs] if args.runs else RUNS
        for integrator, cfl in runs:
            if (label, integrator, cfl) in done:
                continue
            row = one(label, make, t_end, integrator, cfl)
            print(json.dumps(row), flush=True)
            if row["status"] == "interrupted":  # stopped by a signal: no result, run again next time
                return
            with out.open("a") as f:
                f.write(json.dumps(row) + "\n")


if __name__ == "__main__":
    main()
