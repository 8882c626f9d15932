"""Results of an inlet-fed open channel (:mod:`sphillway.cases.channel`): the discharge at
two sections against the imposed q, and how flat the free surface is over the reach.

Flatness: the free-surface elevation at each station is averaged over the steady window,
the bed (-slope x) is subtracted, and the range (max - min) of that depth over the reach
``reach_m`` (4h downstream of the inlet line to 5 h_c upstream of the brink) is reported in
m and in particle spacings; the depth is compared with h_c.

The inlet's floor (issue 27 item 2, :func:`near_bed_speed`): the mean speed of the fluid in
the buffer's lowest row's band just past the inlet line against that row's own; a kick where
the buffer meets the bed shows as a ratio far from 1, a bed that holds the flow back as one
below it.
"""
from __future__ import annotations

import math

import numpy as np

from .discharge import discharge_summary
from .steady import window_mean


def stations(par: dict, dx: float) -> np.ndarray:
    """The free-surface gauge's stations (every 2 dx from 2 dx to the brink)."""
    return np.arange(2 * dx, par["length_m"], 2 * dx)


def surface_profile(gauge: dict, par: dict, dx: float, t0: float, t1: float) -> dict:
    """Mean depth above the bed at each station over [t0, t1] and its range over the reach."""
    x = np.asarray(gauge.get("geometry", {}).get("x", stations(par, dx)), float)
    elevation = window_mean(gauge["t"], gauge["elevation"], t0, t1)
    depth = elevation + par["slope"] * x
    a, b = par["reach_m"]
    sel = (x >= a) & (x <= b) & np.isfinite(depth)
    rng = float(depth[sel].max() - depth[sel].min()) if sel.any() else math.nan
    mean = float(depth[sel].mean()) if sel.any() else math.nan
    return {"x_m": x.tolist(), "depth_m": [d if math.isfinite(d) else None for d in depth.tolist()], "reach_m": [a, b], "mean_depth_m": mean,
            "depth_range_m": rng, "depth_range_dx": rng / dx,
            "mean_depth_over_hc": mean / par["critical_depth_m"]}


def channel_summary(gauges: dict, par: dict, outflow: dict | None, rho0: float, dx: float | None = None) -> dict:
    """Steady q at both sections (window found on the mid-channel mass crossing) and the
    surface flatness over that window."""
    dx = par.get("dx_m", dx)
    q_target = par["q_target_m2_per_s"]
    up = discharge_summary(gauges["discharge"], q_target, outflow, rho0)
    out = {"q_target_m2_per_s": q_target, "discharge": up}
    win = up.get("steady_window")
    if win is None:
        return out
    down = discharge_summary(gauges["discharge_downstream"], q_target, None, rho0)
    out["discharge_downstream"] = down
    if dx is not None and "free_surface" in gauges:
        out["surface"] = surface_profile(gauges["free_surface"], par, dx, win["t0_s"], win["t1_s"])
    return out


def near_bed_speed(snapshots, x_line: float, dx: float, reach_dx: float = 4.0) -> dict:
    """The near-bed flow just past the inlet line against the buffer's lowest row, from the
    particle snapshots ``[(t, arrays), ...]`` (the steady window's): per snapshot, the mean u
    of the BUFFER particles in the lowest row (y below the lowest buffer particle + dx / 2)
    and of the FLUID particles in the same band with x_line < x < x_line + ``reach_dx`` dx;
    their ratio's mean, smallest and largest over the snapshots (issue 27 item 2's
    acceptance: within 10 % of 1)."""
    from ..core.state import BUFFER, FLUID
    ratios, rows, past = [], [], []
    for _, a in snapshots:
        buffer = a["kind"] == BUFFER
        if not buffer.any():
            continue
        top = a["y"][buffer].min() + 0.5 * dx
        row = buffer & (a["y"] < top)
        near = (a["kind"] == FLUID) & (a["y"] < top) & (a["x"] > x_line) & (a["x"] < x_line + reach_dx * dx)
        if not near.any():
            continue
        u_row, u_past = float(a["u"][row].mean()), float(a["u"][near].mean())
        rows.append(u_row)
        past.append(u_past)
        ratios.append(u_past / u_row)
    if not ratios:
        return {"snapshots": 0}
    return {"snapshots": len(ratios), "buffer_row_u_m_per_s": float(np.mean(rows)),
            "near_bed_u_m_per_s": float(np.mean(past)), "ratio_mean": float(np.mean(ratios)),
            "ratio_min": float(np.min(ratios)), "ratio_max": float(np.max(ratios))}
