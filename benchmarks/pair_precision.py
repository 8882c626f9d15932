"""float32 pair arithmetic against float64 (issue 26 item 5; the scheme key ``pair_precision``):
speed and accuracy on the three checks the issue names, each run a process of its own on 1
thread, the two precisions taking turns; one JSON line a run:

* the still tank (dx 0.02 m, 3 s): the largest deviation of the layer pressures, averaged over
  t = 1-3 s, from rho0 g (H - y) below the top three layers (tests/test_validation.py's measure);
* the dam break (dx 0.01 m, to 0.62 s): the front against Koshizuka & Oka's, normalised;
* make run's case (inlet-fed Meireles-Matos, dx 0.01 m, 12 s): q and the critical depth at the
  crest against the target, the dissipation at the chute's end.

    .venv/bin/python benchmarks/pair_precision.py [--cases tank dam-break meireles-matos] [--repeat 1]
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
import json, sys
import numpy as np
from sphillway.cases import build_preset
from sphillway.core.schedules import TimeInterval
from sphillway.core.state import FLUID
from sphillway.simulation import Simulation
case_name, precision, out = sys.argv[1:4]
kwargs = {"tank": dict(name="hydrostatic-tank", dx=0.02, t_end=3.0),
          "dam-break": dict(name="dam-break", dx=0.01),
          "meireles-matos": dict(name="meireles-matos", dx=0.01, t_end=12.0, inflow="inlet")}[case_name]
case = build_preset(kwargs.pop("name"), **kwargs)
case.scheme = case.scheme.with_(pair_precision=precision)
sim = Simulation(case, out_dir=out, progress_seconds=1e9, snapshots=case_name != "tank")
layers = []
if case_name == "tank":
    def sample(s):
        if s.t >= 1.0:
            p = s.model.particles
            f = p.kind == FLUID
            layers.append((p.x[f].copy(), p.y[f].copy(), case.eos.pressure(p.rho[f])))
    sim.add_callback(TimeInterval(0.05), sample)
s = sim.run()
row = {"case": case_name, "precision": precision, "steps": s["steps"], "cpu_s": round(s["cpu_s"], 2),
       "cpu_us_per_particle_step": round(s["cpu_us_per_particle_step"], 4),
       "cpu_ms_per_particle_per_simulated_s": round(s["cpu_ms_per_particle_per_simulated_s"], 3)}
if case_name == "tank":
    dx, depth, width = case.dx, case.parameters["water_depth_m"], case.parameters["tank_width_m"]
    n = int(round(depth / dx)) - 3
    ps, ys, cs = np.zeros(n), np.zeros(n), np.zeros(n)
    for x, y, pres in layers:
        k = np.floor(y / dx).astype(int)
        sel = (x > 2 * dx) & (x < width - 2 * dx) & (k >= 0) & (k < n)
        np.add.at(ps, k[sel], pres[sel]); np.add.at(ys, k[sel], y[sel]); np.add.at(cs, k[sel], 1)
    expected = case.eos.rho0 * case.scheme.gravity * (depth - ys / cs)
    row["tank_max_layer_deviation_pct"] = round(100 * float(np.max(np.abs(ps / cs / expected - 1))), 3)
    p = sim.model.particles
    f = p.kind == FLUID
    row["tank_volume_change_pct"] = round(100 * (float(np.sum(p.m[f] / p.rho[f])) / (depth * width) - 1), 4)
else:
    from sphillway.analysis.run import analyse
    a = analyse(out)
    if case_name == "dam-break":
        row["front_normalised_error_pct"] = round(100 * a["front"]["normalised_average_error"], 3)
        row["front_Z"] = [round(z, 4) for z in a["front"]["Z_sph"]]
    else:
        row["q_mass_error_pct"] = round(a["discharge"]["q_mass_error_pct"], 3)
        row["crest_critical_depth_error_pct"] = round(a["crest"]["d_critical_error_pct"], 3)
        row["dissipation_chute_end_pct"] = round(100 * a["energy"]["efficiency_chute_end"], 2)
print(json.dumps(row))
'''


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--cases", nargs="+", default=["tank", "dam-break", "meireles-matos"])
    ap.add_argument("--repeat", type=int, default=1)
    args = ap.parse_args()
    env = dict(os.environ, PYTHONPATH=str(ROOT / "src"), NUMBA_NUM_THREADS="1")
    with tempfile.TemporaryDirectory() as tmp:
        for r in range(args.repeat):
            for case in args.cases:
                for precision in ("float64", "float32"):
                    out = subprocess.run([sys.executable, "-c", RUN, case, precision, f"{tmp}/{case}_{precision}_{r}"],
                                         env=env, check=True, capture_output=True, text=True).stdout
                    print(out.strip().splitlines()[-1], flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
