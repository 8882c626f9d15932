"""sphillway against PySPH in one run: the same dam break (column 1 m x 2 m, dx 0.01 m, h =
1.3 dx, to t = 0.1 s), one thread each, the two taking turns ``--repeat`` times, every run a
process of its own; prints one JSON line a run and the best of each at the end:

    .venv/bin/python benchmarks/against_pysph.py --pysph /tmp/pysph-venv/bin/python --repeat 2

PySPH 1.0b2 is not a dependency: install it into a virtual environment of its own, built and run
with one Cython (``python3 -m venv V && V/bin/pip install "numpy>=2.0,<2.2" "cython==3.0.11" mako
matplotlib "setuptools<70" wheel beaker cyarray compyle pytools && V/bin/pip install
--no-build-isolation --no-deps pysph``; built by pip's Cython 3.3 and run under 3.3 or 0.29 its
generated code segfaulted at every dx here). Built so, it runs the dam break to t = 0.1 s at dx
0.03 m (3,938 particles) only: at dx 0.015 and 0.01 m it segfaults in the generated
``compute_accelerations`` within the run (with box sort, its default, at the first step at dx
0.01; with ``--nnps ll`` after a few tens of steps), at dx 0.02 m it had not finished in 600 s
(2026-12-24). So the same-run figure is ``--dx 0.03`` (``--nnps`` chooses its neighbour
search; default ``ll``, a cell list as ours). Its run is its own example, ``pysph.examples.dam_break_2d`` (WCSPH, Wendland quintic
kernel, h = 1.3 dx, PECIntegrator: one force evaluation a step, adaptive dt), serial (no
``--openmp``); its
time is the solver's own "Run took" (wall time of its steps on a core of its own; the code generation and
compilation before it are left out, as sphillway's compile run is; ``process_cpu_s``, the whole
process's CPU time with its start-up, bounds it from above), its steps the final output's iteration count, and
its particles fluid + boundary as it prints them. sphillway's figures are its summary's.
CPU-µs per particle-step = CPU time / (particles x steps); CPU-ms per particle per simulated
second = CPU time / particles / t.
"""
import argparse
import glob
import json
import os
import re
import resource
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
OURS = r'''
import json, sys, numba
from sphillway.cases import build_preset
from sphillway.simulation import Simulation
dx, t_end = float(sys.argv[1]), float(sys.argv[2])
Simulation(build_preset("dam-break", dx=dx, t_end=0.002), progress_seconds=1e9, snapshots=False).run()  # compile
sim = Simulation(build_preset("dam-break", dx=dx, t_end=t_end), progress_seconds=1e9, snapshots=False)
s = sim.run()
print(json.dumps({"code": "sphillway", "steps": s["steps"], "particles": sim.particles.n, "cpu_s": round(s["cpu_s"], 2),
                  "cpu_us_per_particle_step": round(s["cpu_us_per_particle_step"], 4),
                  "cpu_ms_per_particle_per_simulated_s": round(s["cpu_ms_per_particle_per_simulated_s"], 3)}))
'''
PYSPH_STEPS = r'''
import json, sys
from pysph.solver.utils import load
data = load(sys.argv[1])
print(json.dumps({"steps": int(data["solver_data"]["count"]), "t": float(data["solver_data"]["t"])}))
'''


def pysph_run(python: str, dx: float, t_end: float, nnps: str = "ll") -> dict:
    """PySPH's dam_break_2d example, serial; its solver time, steps and particles."""
    with tempfile.TemporaryDirectory() as out:
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        done = subprocess.run([python, "-m", "pysph.examples.dam_break_2d", "--dx", str(dx), "--tf", str(t_end),
                               "--pfreq", "100000000", "--nnps", nnps, "-d", out], capture_output=True, text=True,
                              env=dict(os.environ, OMP_NUM_THREADS="1"), check=True)
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        process_cpu = (after.ru_utime + after.ru_stime) - (before.ru_utime + before.ru_stime)
        text = done.stdout + done.stderr
        particles = int(re.search(r"Total:\s*(\d+)", text).group(1))
        log = Path(glob.glob(f"{out}/*.log")[0]).read_text()
        seconds = float(re.findall(r"Run took:\s*([0-9.]+)", log)[-1])
        last = sorted(glob.glob(f"{out}/*_[0-9]*.hdf5") + glob.glob(f"{out}/*_[0-9]*.npz"),
                      key=lambda f: int(re.search(r"_(\d+)\.\w+$", f).group(1)))[-1]
        info = json.loads(subprocess.run([python, "-c", PYSPH_STEPS, last], capture_output=True, text=True,
                                         check=True).stdout)
    steps = info["steps"]
    return {"code": "pysph", "steps": steps, "particles": particles, "cpu_s": round(seconds, 2), "t": info["t"],
            "process_cpu_s": round(process_cpu, 2),
            "cpu_us_per_particle_step": round(1e6 * seconds / (particles * steps), 4),
            "cpu_ms_per_particle_per_simulated_s": round(1e3 * seconds / particles / t_end, 3)}


def ours_run(dx: float, t_end: float) -> dict:
    env = dict(os.environ, PYTHONPATH=str(ROOT / "src"), NUMBA_NUM_THREADS="1")
    out = subprocess.run([sys.executable, "-c", OURS, str(dx), str(t_end)], env=env, check=True,
                         capture_output=True, text=True).stdout
    return json.loads(out.strip().splitlines()[-1])


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--pysph", required=True, help="the python of a virtual environment with PySPH")
    ap.add_argument("--repeat", type=int, default=2)
    ap.add_argument("--dx", type=float, default=0.01)
    ap.add_argument("--t-end", type=float, default=0.1)
    ap.add_argument("--nnps", default="ll", help="PySPH's neighbour search (its default, box, segfaults at dx 0.01 here)")
    args = ap.parse_args()
    best = {}
    for _ in range(args.repeat):
        for run in (lambda: pysph_run(args.pysph, args.dx, args.t_end, args.nnps), lambda: ours_run(args.dx, args.t_end)):
            row = run()
            print(json.dumps(row), flush=True)
            code = row["code"]
            if code not in best or row["cpu_s"] < best[code]["cpu_s"]:
                best[code] = row
    a, b = best["pysph"], best["sphillway"]
    print(json.dumps({"best_cpu_s": {"pysph": a["cpu_s"], "sphillway": b["cpu_s"]},
                      "pysph_over_sphillway_per_particle_per_simulated_s": round(
                          a["cpu_ms_per_particle_per_simulated_s"] / b["cpu_ms_per_particle_per_simulated_s"], 3),
                      "pysph_over_sphillway_per_particle_step": round(
                          a["cpu_us_per_particle_step"] / b["cpu_us_per_particle_step"], 3)}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
