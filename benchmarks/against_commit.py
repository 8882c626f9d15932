"""Today's tree against an earlier commit, interleaved in one run: each case a process of its
own at 1 and 2 threads, the earlier commit's sources (a git worktree) and today's taking
turns, the best of ``--repeat`` kept (noise only adds time). Prints one JSON line a run and
the ratios at the end:

    .venv/bin/python benchmarks/against_commit.py db643d8 --repeat 2

The cases: make run's (Meireles-Matos fed by its inlet, dx 0.01 m, to t = 0.5 s) and the
dam break (dx 0.01 m, to t = 0.1 s); both commits run each case's own defaults, or, with
``--scheme EXPR``, the scheme the Python expression EXPR builds in both (``Scheme`` is in
scope; it must exist in both trees):

    .venv/bin/python benchmarks/against_commit.py 60bebb0 --threads 1 --scheme "Scheme.standard(0.05).with_(boundary='mdbc')"
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
RUN = r'''
import json, sys, time, numba, sphillway
from sphillway.cases import build_preset
from sphillway.simulation import Simulation
from sphillway.solver.scheme import Scheme
case, dx, t_end = sys.argv[1], float(sys.argv[2]), float(sys.argv[3])
kw = {"inflow": "inlet"} if case == "meireles-matos" else {}
if len(sys.argv) > 4:
    kw["scheme"] = eval(sys.argv[4], {"Scheme": Scheme})
Simulation(build_preset(case, dx=dx, t_end=0.002, **kw), progress_seconds=1e9, snapshots=False).run()  # compile
sim = Simulation(build_preset(case, dx=dx, t_end=t_end, **kw), progress_seconds=1e9, snapshots=False)
s = sim.run()
print(json.dumps({"case": case, "threads": numba.get_num_threads(), "steps": s["steps"], "particles_end": sim.particles.n,
                  "wall_s": round(s["step_wall_s"], 2), "cpu_s": round(s["cpu_s"], 2),
                  "cpu_us_per_particle_step": round(s["cpu_us_per_particle_step"], 4),
                  "cpu_ms_per_particle_per_simulated_s": round(s["cpu_ms_per_particle_per_simulated_s"], 3)}))
'''
CASES = (("meireles-matos", 0.01, 0.5), ("dam-break", 0.01, 0.1))


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("commit")
    ap.add_argument("--repeat", type=int, default=2)
    ap.add_argument("--threads", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--scheme", help="a Python expression for the scheme both trees run (default: the cases' own)")
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        old = Path(tmp) / "old"
        subprocess.run(["git", "-C", str(ROOT), "worktree", "add", "--detach", str(old), args.commit],
                       check=True, capture_output=True)
        try:
            best = {}
            for _ in range(args.repeat):
                for case, dx, t_end in CASES:
                    for n in args.threads:
                        for version, src in ((args.commit, old / "src"), ("now", ROOT / "src")):
                            env = dict(os.environ, PYTHONPATH=str(src), NUMBA_NUM_THREADS=str(n))
                            out = subprocess.run([sys.executable, "-c", RUN, case, str(dx), str(t_end),
                                                  *([args.scheme] if args.scheme else [])], env=env,
                                                 check=True, capture_output=True, text=True).stdout
                            row = dict(json.loads(out.strip().splitlines()[-1]), version=version)
                            print(json.dumps(row), flush=True)
                            key = (case, n, version)
                            if key not in best or row["wall_s"] < best[key]["wall_s"]:
                                best[key] = row
            for case, _, _ in CASES:
                for n in args.threads:
                    a, b = best[case, n, args.commit], best[case, n, "now"]
                    print(json.dumps({"case": case, "threads": n, "best_wall_s": [a["wall_s"], b["wall_s"]],
                                      "less_cpu_per_particle_per_simulated_s": round(
                                          a["cpu_ms_per_particle_per_simulated_s"]
                                          / b["cpu_ms_per_particle_per_simulated_s"], 3),
                                      "less_wall": round(a["wall_s"] / b["wall_s"], 3)}))
        finally:
            subprocess.run(["git", "-C", str(ROOT), "worktree", "remove", "--force", str(old)], capture_output=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
