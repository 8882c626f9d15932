"""The dam-break benchmark: CPU-microseconds per particle-step with 1 and 2 threads.

CPU time / (particles x steps) and the wall time of the steps, the JIT-compiling first
step excluded. The thread counts
run the same case in the same process, interleaved ``repeat`` times; the best run of each
count is reported (the machines are shared and noisy, and noise only ever adds time), and
the speed-up is the ratio of the best wall times measured in this one process.
"""
from __future__ import annotations

import datetime
import logging
import platform

import numba

from .cases import build_preset
from .simulation import Simulation

log = logging.getLogger(__name__)


def _cpu_model() -> str:
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def run_benchmark(dx: float = 0.01, t_end: float = 0.25, threads=(1, 2), repeat: int = 2) -> dict:
    Simulation(build_preset("dam-break", dx=0.05, t_end=0.002), figures=False).run()  # compile
    best: dict[int, dict] = {}
    for k in range(repeat):
        for n in threads:
            numba.set_num_threads(n)
            sim = Simulation(build_preset("dam-break", dx=dx, t_end=t_end), figures=False,
                             progress_seconds=30.0)
            s = sim.run()
            row = {"threads": n, "particles": s["particles"], "steps": s["steps"],
                   "wall_s": round(s["step_wall_s"], 2), "cpu_s": round(s["cpu_s"], 2),
                   "cpu_us_per_particle_step": round(s["cpu_us_per_particle_step"], 4),
                   "wall_us_per_particle_step": round(s["wall_us_per_particle_step"], 4),
                   "cpu_ms_per_particle_per_simulated_s": round(s["cpu_ms_per_particle_per_simulated_s"], 3)}
            log.info("repeat %d, %d thread(s): %.4f CPU-us per particle-step, %.1f s wall",
                     k + 1, n, row["cpu_us_per_particle_step"], row["wall_s"])
            if n not in best or row["wall_s"] < best[n]["wall_s"]:
                best[n] = row
    rows = [best[n] for n in threads]
    for r in rows:
        r["speedup_wall"] = round(rows[0]["wall_s"] / r["wall_s"], 3)
    return {"case": f"dam-break dx={dx} m t_end={t_end} s", "date": datetime.date.today().isoformat(),
            "machine": f"{_cpu_model()}, {numba.config.NUMBA_NUM_THREADS} cores",
            "numba": numba.__version__, "threading_layer": numba.threading_layer(),
            "repeats": repeat, "runs": rows}
