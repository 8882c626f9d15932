"""make run's case (Meireles-Matos, inlet, dx 0.01 m) for 2 simulated seconds, before issue 26
(predictor-corrector, list rebuilt every step) against now, 2 threads, one run each:

    .venv/bin/python benchmarks/make_run_case.py
"""
import dataclasses
import json
import time

import numba

import sphillway.backends.cpu as cpu
from sphillway.cases import build_preset
from sphillway.simulation import Simulation
NOW = cpu.LIST_MARGIN
for version, integ, margin in (("now", "pec", NOW), ("before", "predictor-corrector", 0.0)):
    cpu.LIST_MARGIN = margin
    case = build_preset("meireles-matos", dx=0.01, inflow="inlet", t_end=2.0)
    case = dataclasses.replace(case, scheme=case.scheme.with_(integrator=integ))
    sim = Simulation(case, progress_seconds=1e9, snapshots=False)
    w = time.perf_counter(); c = time.process_time(); s = sim.run()
    w = time.perf_counter() - w; c = time.process_time() - c
    print(json.dumps({"version": version, "status": s["status"], "steps": sim.step, "particles_end": sim.particles.n,
                      "wall_s": round(w, 1), "cpu_s": round(c, 1), "threads": numba.get_num_threads()}), flush=True)
