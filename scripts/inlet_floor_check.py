"""Issue 27 item 2's measure of a channel run (``sphillway run channel --dx 0.005 --t-end 60
--out DIR``): the fast-flow episodes of its flow watch and the near-bed speed just past the
inlet line against the buffer's lowest row over the run's second half
(:func:`sphillway.analysis.channel.near_bed_speed`).

    .venv/bin/python scripts/inlet_floor_check.py runs/validation/channel_dx0.005
"""
from __future__ import annotations

import json
import sys
from pathlib import Path

from sphillway.analysis.channel import near_bed_speed
from sphillway.io.hdf5 import iter_snapshots


def main(folder: str) -> dict:
    run = Path(folder)
    summary = json.loads((run / "summary.json").read_text())
    par = summary["parameters"]
    t_end = summary["simulated_time_s"]
    snaps = iter_snapshots(run / "snapshots.h5", ("x", "y", "u", "kind"), t0=0.5 * t_end)
    out = {"status": summary["status"], "simulated_time_s": t_end,
           "fast_flow_episodes": len(summary.get("fast_flow", {}).get("episodes", [])),
           "near_bed": near_bed_speed(snaps, par["inlet"]["x_line_m"], summary["dx_m"])}
    return out


if __name__ == "__main__":
    print(json.dumps(main(sys.argv[1]), indent=1))
