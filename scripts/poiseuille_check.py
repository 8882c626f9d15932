"""Plane Poiseuille flow from rest against its closed form (Morris, Fox & Zhu 1997) at three
resolutions: the table of errors and the figure in docs/validation/poiseuille.md.

    NUMBA_NUM_THREADS=1 .venv/bin/python scripts/poiseuille_check.py [--figure docs/validation/poiseuille.png]
"""
from __future__ import annotations

import argparse

import numpy as np

from sphillway.analysis.convergence import observed_order
from sphillway.cases import build_preset, poiseuille as P
from sphillway.core.reference import poiseuille_start_up
from sphillway.simulation import Simulation

T_END = 1.5


def run(n: int) -> dict:
    dx = P.WIDTH / n
    sim = Simulation(build_preset("poiseuille", dx=dx, t_end=T_END), snapshots=False, progress_seconds=1e9)
    summary = sim.run()
    p = sim.particles
    fluid = p.kind == 0
    x, speed = p.x[fluid], -p.v[fluid]
    drawn = poiseuille_start_up(x, T_END, P.WIDTH, P.G, P.NU)
    behind = poiseuille_start_up(x + 0.5 * dx, T_END, P.WIDTH + dx, P.G, P.NU)
    err = lambda e: float(np.sqrt(np.mean((speed - e) ** 2)) / P.U_MAX)
    return {"n": n, "dx": dx, "x": x, "speed": speed, "error_drawn": err(drawn), "error_front_layer": err(behind),
            "steps": summary["steps"], "cpu_s": summary["cpu_s"], "particles": summary["particles"]}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--figure", help="write the profiles against the closed form to this PNG")
    args = ap.parse_args()
    runs = [run(n) for n in (10, 20, 40)]
    print("| particles across W | dx (m) | particles | steps | CPU s | error, no-slip on the drawn walls | "
          "error, no-slip on the front wall layer |")
    print("|---|---|---|---|---|---|---|")
    for r in runs:
        print(f"| {r['n']} | {r['dx']:g} | {r['particles']} | {r['steps']} | {r['cpu_s']:.1f} | "
              f"{100 * r['error_drawn']:.1f} % | {100 * r['error_front_layer']:.1f} % |")
    study = observed_order([r["dx"] for r in runs], [r["error_drawn"] for r in runs])
    print(f"observed order of the error against the drawn walls: {study['p']:.2f} ({study['converged']})")
    if args.figure:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, ax = plt.subplots(figsize=(6.4, 4.2))
        xs = np.linspace(0.0, P.WIDTH, 201)
        ax.plot(1e3 * xs, poiseuille_start_up(xs, T_END, P.WIDTH, P.G, P.NU), "k-", label="closed form, walls as drawn")
        for r, mark in zip(runs, "o^s"):
            order = np.argsort(r["x"])
            ax.plot(1e3 * r["x"][order][::max(1, r["n"] // 20)], r["speed"][order][::max(1, r["n"] // 20)], mark,
                    ms=3, label=f"SPH, W/{r['n']} (error {100 * r['error_drawn']:.1f} %)")
        ax.set_xlabel("x across the channel (mm)")
        ax.set_ylabel(f"velocity along the plates at t = {T_END:g} s (m/s)")
        ax.set_title("Plane Poiseuille flow from rest (Morris et al. 1997)")
        ax.legend(fontsize=8)
        fig.tight_layout()
        fig.savefig(args.figure, dpi=120)
        print(f"figure: {args.figure}")


if __name__ == "__main__":
    main()
