"""The time integrators against each other, measured interleaved in one run: CPU time per
particle-step and per particle per simulated second, steps, and what the run computed (the
dam-break front against Koshizuka & Oka, the fluid's density range).

    .venv/bin/python benchmarks/integrators.py [--dx 0.02] [--t-end 0.62] [--rounds 2] [--threads 1]

Each round runs every (integrator, CFL) pair once, in the same order; the best CPU time of
the rounds is kept (the machines are shared: compare the ratios of one run).
"""
from __future__ import annotations

import argparse
import json

import numba
import numpy as np

from sphillway.cases import build_preset
from sphillway.cases.dam_break import ALPHA
from sphillway.core.reference import front_deviation
from sphillway.solver.scheme import Scheme
from sphillway.simulation import Simulation
from stable_cfl import timed_run  # (this folder)

PAIRS = (("predictor-corrector", 0.2), ("pec", 0.2), ("pec", 0.3), ("predictor-corrector", 0.3))


def one(integrator: str, cfl: float, dx: float, t_end: float) -> dict:
    scheme = Scheme.standard(ALPHA).with_(integrator=integrator, cfl=cfl)
    sim = Simulation(build_preset("dam-break", dx=dx, t_end=t_end, scheme=scheme), progress_seconds=1e9,
                     snapshots=False)
    status, cpu = timed_run(sim)
    t = np.array([r["t"] for r in sim.series_rows])
    _, dev = front_deviation(t, np.array([r["front_x"] for r in sim.series_rows]), 1.0)
    p = sim.particles
    fluid = p.kind == 0
    n = p.n
    return {"integrator": integrator, "cfl": cfl, "status": status, "steps": sim.step, "particles": n,
            "cpu_s": round(cpu, 2), "cpu_us_per_particle_step": 1e6 * cpu / (n * sim.step),
            "cpu_ms_per_particle_per_simulated_s": 1e3 * cpu / (n * sim.t),
            "front_deviation_pct": [round(100 * d, 2) for d in dev],
            "fluid_density_range": [round(float(p.rho[fluid].min()), 1), round(float(p.rho[fluid].max()), 1)]}


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--dx", type=float, default=0.02)
    ap.add_argument("--t-end", type=float, default=0.62)
    ap.add_argument("--rounds", type=int, default=2)
    ap.add_argument("--threads", type=int, default=1)
    args = ap.parse_args()
    numba.set_num_threads(args.threads)
    Simulation(build_preset("dam-break", dx=0.05, t_end=0.01), progress_seconds=1e9).run()  # compile
    for integrator in ("pec",):
        one(integrator, 0.2, 0.05, 0.01)
    best = {}
    for _ in range(args.rounds):
        for pair in PAIRS:
            row = one(*pair, args.dx, args.t_end)
            print(json.dumps(row), flush=True)
            if pair not in best or row["cpu_s"] < best[pair]["cpu_s"]:
                best[pair] = row
    base = best[PAIRS[0]]["cpu_ms_per_particle_per_simulated_s"]
    for pair, row in best.items():
        print(f"{pair[0]:20s} CFL {pair[1]}: {row['steps']} steps, {row['cpu_us_per_particle_step']:.3f} CPU-us per "
              f"particle-step, {row['cpu_ms_per_particle_per_simulated_s']:.2f} CPU-ms per particle per simulated s "
              f"({base / row['cpu_ms_per_particle_per_simulated_s']:.2f}x less than the predictor-corrector at 0.2)")


if __name__ == "__main__":
    main()
