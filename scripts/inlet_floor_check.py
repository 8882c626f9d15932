"""Issue 27 item 2's measure of a channel run (``sphillway run channel --dx 0.005 --t-end 60
--out DIR``): the fast-flow episodes of its flow watch and the near-bed speed just past the
inlet line against the buffer's lowest row over the run's second half
(:func:`sphillway.analysis.channel.near_bed_speed`), and the shape of the profile: the mean u
of the buffer's lowest row over its middle row (what the inlet imposes) and of the fluid's
lowest row over its middle row 0.1 m past the line (what the flow makes of it;
docs/validation/inlet.md, section 5).

    .venv/bin/python scripts/inlet_floor_check.py runs/validation/channel_dx0.005
"""
from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np

from sphillway.analysis.channel import near_bed_speed
from sphillway.core.state import BUFFER, FLUID
from sphillway.io.hdf5 import iter_snapshots


def lowest_over_middle(y, u, dx: float) -> float:
    """Mean u of the particles in the lowest dx-thick band over that of the band at mid-depth."""
    bottom, top = y.min(), y.max()
    low = y < bottom + dx
    mid = np.abs(y - 0.5 * (bottom + top)) < 0.5 * dx
    return float(u[low].mean() / u[mid].mean()) if low.any() and mid.any() else float("nan")


def profile_shape(snapshots, x_line: float, dx: float) -> dict:
    """Per snapshot, the buffer's lowest / middle row, and the fluid's within 2 dx of 0.1 m
    past the line; their means over the snapshots."""
    buffer_ratios, fluid_ratios = [], []
    for _, a in snapshots:
        x, y, u, kind = a["x"], a["y"], a["u"], a["kind"]
        b = kind == BUFFER
        if b.any():
            buffer_ratios.append(lowest_over_middle(y[b], u[b], dx))
        f = (kind == FLUID) & (np.abs(x - (x_line + 0.1)) < 2 * dx)
        if f.sum() > 4:
            fluid_ratios.append(lowest_over_middle(y[f], u[f], dx))
    return {"buffer_lowest_over_middle": float(np.nanmean(buffer_ratios)) if buffer_ratios else None,
            "fluid_0.1m_past_lowest_over_middle": float(np.nanmean(fluid_ratios)) if fluid_ratios else None}


def main(folder: str) -> dict:
    run = Path(folder)
    summary = json.loads((run / "summary.json").read_text())
    par = summary["parameters"]
    t_end = summary["simulated_time_s"]
    snaps = list(iter_snapshots(run / "snapshots.h5", ("x", "y", "u", "kind"), t0=0.5 * t_end))
    x_line, dx = par["inlet"]["x_line_m"], summary["dx_m"]
    out = {"status": summary["status"], "simulated_time_s": t_end,
           "fast_flow_episodes": len(summary.get("fast_flow", {}).get("episodes", [])),
           "near_bed": near_bed_speed(snaps, x_line, dx), "profile": profile_shape(snaps, x_line, dx)}
    return out


if __name__ == "__main__":
    print(json.dumps(main(sys.argv[1]), indent=1))
