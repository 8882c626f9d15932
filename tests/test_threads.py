"""The parallel loops with more than one thread. ``make test`` runs each pytest worker with one
numba thread (two workers of two threads on two cores ran the suite 2.1x slower: OpenMP's
waiting threads spin), so the threaded paths (the alternate-chunk scatter, the parallel
neighbour-list fill and the per-particle loops) are checked here, in a process of their own."""
from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path


def test_two_threads_step_as_one_does():
    """The inlet-fed Meireles-Matos case (dx 0.025 m, 0.05 s, the presets' scheme): 2 threads
    and 1 take the same steps and end with the same particles, positions within 1e-9 m and
    densities within 1e-6 kg/m^3 (a different summation order is round-off; a race writing one
    particle from two threads is not; measured: 2e-15 m, 9e-13 kg/m^3, 184 steps)."""
    env = dict(os.environ, NUMBA_NUM_THREADS="2")
    done = subprocess.run([sys.executable, str(Path(__file__).with_name("threads_check.py"))], env=env,
                          capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr[-3000:]
    got = json.loads(done.stdout.strip().splitlines()[-1])
    assert got["same_particles"] and got["steps"][0] == got["steps"][1] > 100, got
    d = got["max_abs_diff"]
    assert max(d["x"], d["y"]) < 1e-9 and d["rho"] < 1e-6 and max(d["u"], d["v"]) < 1e-6, got
