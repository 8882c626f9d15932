"""Run by tests/test_threads.py in a process of its own with NUMBA_NUM_THREADS=2 (the suite's
workers run one thread each): the inlet-fed Meireles-Matos case (dx 0.025 m, the presets'
scheme, shifting included) stepped with 2 numba threads and with 1 from the same start;
prints the largest differences of the final states as JSON."""
from __future__ import annotations

import json

import numba
import numpy as np

from sphillway.cases import build_preset
from sphillway.simulation import Simulation


def final_state(threads: int) -> dict:
    numba.set_num_threads(threads)
    sim = Simulation(build_preset("meireles-matos", dx=0.025, t_end=0.05, inflow="inlet"), snapshots=False,
                     progress_seconds=1e9)
    sim.run()
    p = sim.particles
    order = np.argsort(p.pid)
    return {"steps": sim.step, **{k: getattr(p, k)[order] for k in ("pid", "x", "y", "u", "v", "rho")}}


if __name__ == "__main__":
    assert numba.config.NUMBA_NUM_THREADS >= 2, "run with NUMBA_NUM_THREADS=2"
    two, one = final_state(2), final_state(1)
    same = two["steps"] == one["steps"] and np.array_equal(two["pid"], one["pid"])
    diff = {k: float(np.abs(two[k] - one[k]).max()) for k in ("x", "y", "u", "v", "rho")} if same else {}
    print(json.dumps({"steps": [two["steps"], one["steps"]], "same_particles": bool(same), "max_abs_diff": diff}))
