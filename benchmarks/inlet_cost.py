"""What the inlet saves: particles of the Meireles-Matos case with the paddle and with the
inlet at a given dx, and, for finished run folders, the CPU time per simulated second.

    .venv/bin/python benchmarks/inlet_cost.py --dx 0.004 [--runs DIR ...]

Particles are counted at the start (the inlet case gains the chute's water during the run:
pass run folders to see the counts at their end).
"""
from __future__ import annotations

import argparse
import json
from pathlib import Path

from sphillway.cases import build_preset


def counts(dx: float) -> dict:
    out = {}
    for inflow in ("paddle", "inlet"):
        p = build_preset("meireles-matos", dx=dx, inflow=inflow).particles
        out[inflow] = p.n
        print(f"meireles-matos dx = {dx} m, inflow = {inflow:6s}: {p!r}")
    print(f"inlet / paddle particles at the start: {out['inlet'] / out['paddle']:.3f} (1/{out['paddle'] / out['inlet']:.1f})")
    return out


def run_costs(dirs) -> None:
    for d in dirs:
        s = json.loads((Path(d) / "summary.json").read_text())
        inflow = (s.get("parameters") or {}).get("inflow", "paddle")
        cpu_per_s = s["cpu_s"] / max(s["simulated_time_s"], 1e-12)
        print(f"{d}: {inflow}, dx {s['dx_m']} m, {s['particles']} particles at the end, "
              f"{s['simulated_time_s']:.3g} s simulated in {s['wall_s']:.0f} s wall on {s['threads']} thread(s); "
              f"CPU {1e3 * cpu_per_s:.4g} ms per simulated second, "
              f"{s['cpu_us_per_particle_step']:.3g} CPU-us per particle-step")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--dx", type=float, default=0.004)
    ap.add_argument("--runs", nargs="*", default=[])
    args = ap.parse_args()
    counts(args.dx)
    run_costs(args.runs)


if __name__ == "__main__":
    main()
