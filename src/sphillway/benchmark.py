"""The dam-break benchmark: CPU-microseconds per particle-step with 1 and 2 threads.

CPU time / (particles x steps), the JIT-compiling first step excluded; each thread count
runs the same case in the same process after a warm-up, so the ratios compare like with
like on a noisy machine.
"""
from __future__ import annotations

import datetime
import logging
import platform

import numba

from .cases import build_preset
from .simulation import Simulation

log = logging.getLogger(__name__)


def run_benchmark(dx: float = 0.01, t_end: float = 0.25, threads=(1, 2)) -> dict:
    Simulation(build_preset("dam-break", dx=0.05, t_end=0.002), figures=False).run()  # compile
    rows = []
    for n in threads:
        numba.set_num_threads(n)
        sim = Simulation(build_preset("dam-break", dx=dx, t_end=t_end), figures=False,
                         progress_seconds=30.0)
        s = sim.run()
        rows.append({"threads": n, "particles": s["particles"], "steps": s["steps"],
                     "wall_s": round(s["wall_s"], 2), "cpu_s": round(s["cpu_s"], 2),
                     "cpu_us_per_particle_step": round(s["cpu_us_per_particle_step"], 4),
                     "wall_us_per_particle_step": round(1e6 * s["wall_s"] / (s["particles"] * s["steps"]), 4),
                     "cpu_ms_per_particle_per_simulated_s": round(s["cpu_ms_per_particle_per_simulated_s"], 3)})
        log.info("%d thread(s): %.3f CPU-us per particle-step", n, s["cpu_us_per_particle_step"])
    base = rows[0]
    for r in rows:
        r["speedup_wall"] = round(base["wall_s"] / r["wall_s"], 3)
    return {"case": f"dam-break dx={dx} t_end={t_end}", "date": datetime.date.today().isoformat(),
            "machine": f"{platform.processor() or platform.machine()}, {numba.config.NUMBA_NUM_THREADS} cores",
            "numba": numba.__version__, "threading_layer": numba.threading_layer(), "runs": rows}
