"""Inlet against paddle on the same spillway: the acceptance numbers of the inlet (issue 11)
from two finished run folders, and their free-surface profiles in one figure.

    .venv/bin/python scripts/inflow_equivalence.py runs/mm_paddle runs/mm_inlet --out docs/validation/x.png

Prints, for each run and their difference: steady q (mass crossing and depth-integrated
velocity at mid-crest) against the target, the head over the crest (reservoir gauge), the
clear-water depths at the step edges, and the dissipation efficiency at the end of the chute.
"""
from __future__ import annotations

import argparse
import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from sphillway.analysis.run import RunOutput, analyse  # noqa: E402
from sphillway.analysis.steady import window_mean  # noqa: E402


def numbers(run_dir: Path) -> dict:
    run = RunOutput(run_dir)
    a = analyse(run_dir, write=False, run=run)
    d, e = a["discharge"], a["energy"]
    w = d["steady_window"]
    fs = run.gauges["free_surface"]
    surface = window_mean(fs["t"], fs["elevation"], w["t0_s"], w["t1_s"])
    return {"run": run, "inflow": run.parameters.get("inflow", "paddle"), "q_target": d["q_target_m2_per_s"],
            "q_mass": d["q_mass_m2_per_s"], "q_velocity": d["q_velocity_m2_per_s"], "window": (w["t0_s"], w["t1_s"]),
            "head": e["reservoir_level_m"] - run.parameters["crest_m"], "clear_depth": np.asarray(e["clear_depth_m"], float),
            "efficiency_end": e["efficiency_chute_end"], "x_surface": np.asarray(fs["geometry"]["x"]),
            "surface": surface, "dx": run.summary["dx_m"], "particles": run.summary["particles"],
            "cpu_s": run.summary["cpu_s"], "t": run.summary["simulated_time_s"]}


def report(a: dict, b: dict) -> None:
    for r in (a, b):
        print(f"{r['run'].dir}: inflow {r['inflow']}, {r['particles']} particles at the end, window "
              f"{r['window'][0]:.2f}-{r['window'][1]:.2f} s, CPU {r['cpu_s'] / r['t']:.4g} s per simulated s")
        print(f"  q mass {r['q_mass']:.5f} ({100 * (r['q_mass'] / r['q_target'] - 1):+.2f} %), q velocity "
              f"{r['q_velocity']:.5f} ({100 * (r['q_velocity'] / r['q_target'] - 1):+.2f} %) m^2/s; head over the "
              f"crest {r['head']:.4f} m; dissipation at the end of the chute {100 * r['efficiency_end']:.1f} %")
    dq = 100 * (b["q_mass"] / a["q_mass"] - 1)
    dh = (b["head"] - a["head"]) / a["dx"]
    rel = (b["clear_depth"] - a["clear_depth"]) / a["clear_depth"]
    ok = np.isfinite(rel)
    print(f"inlet vs paddle: q {dq:+.2f} %, head {dh:+.2f} dx, clear-water depths at the step edges "
          f"{', '.join(f'{100 * v:+.0f}' for v in rel[ok])} % (largest {100 * np.max(np.abs(rel[ok])):.0f} %), "
          f"dissipation {100 * (b['efficiency_end'] - a['efficiency_end']):+.1f} points")


def figure(a: dict, b: dict, path: Path) -> Path:
    profile = np.asarray(a["run"].parameters["profile_m"], float)
    fig, ax = plt.subplots(figsize=(9, 3.6), constrained_layout=True)
    ax.fill_between(profile[:, 0], profile[:, 1], profile[:, 1].min() - 0.05, color="0.8", step=None)
    ax.plot(profile[:, 0], profile[:, 1], color="0.4", lw=1)
    for r, style in ((a, "-"), (b, "--")):
        ax.plot(r["x_surface"], r["surface"], style, lw=1.4,
                label=f"{r['inflow']}: mean free surface, t = {r['window'][0]:.1f}-{r['window'][1]:.1f} s")
    x_in = b["run"].parameters.get("x_inlet_m")
    if x_in is not None and math.isfinite(x_in):
        ax.axvline(x_in, color="tab:blue", lw=0.8, ls=":", label=f"inlet line x = {x_in:g} m")
    ax.set_xlim(min(r["x_surface"].min() for r in (a, b)) - 0.1, profile[:, 0].max())
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title(f"Meireles-Matos, dx = {a['dx']} m: paddle against inlet")
    ax.set_aspect("equal")
    ax.legend(fontsize=7, loc="upper right")
    fig.savefig(path, dpi=130)
    plt.close(fig)
    return path


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("paddle", type=Path)
    ap.add_argument("inlet", type=Path)
    ap.add_argument("--out", type=Path, default=Path("inflow_equivalence.png"))
    args = ap.parse_args()
    a, b = numbers(args.paddle), numbers(args.inlet)
    report(a, b)
    print("figure:", figure(a, b, args.out))


if __name__ == "__main__":
    main()
