"""The critical section over the crest: where the flow passes from sub- to supercritical,
and its depth against h_c = (q^2 / g)^(1/3) (Gu et al. 2017 §4: "h_c is the critical flow
depth on the critical section over the weir crest where the Froude number equals one").

A check the inflow cannot fake: the paddle or the inlet impose q, but the depth at which the
flow turns critical over the crest is the weir's hydraulics. From the particle snapshots
over the steady window, at stations every dx from the weir face to the first step edge:

* depth d(x) = column top of the fluid in the strip |x - x_j| < dx/2
  (:func:`~sphillway.gauges.sampling.column_top`) minus the bed elevation z_b(x) of the
  wall profile;
* depth-mean velocity U(x) = mean u of the particles in the column;
* Froude number Fr = U / sqrt(g d), from the time means of U and d.

The critical section is the first station going downstream where Fr reaches 1 (linear
interpolation between stations); its depth d_crit is compared with h_c of the target q and
of the measured q. Also the depth at the crest's end, the brink, whose ratio to h_c is
0.715 for a free overfall from a horizontal bed (Rouse 1936, Chanson 2004 §3.3; here the
first step lies under the brink, so it is a reference, not a criterion).
"""
from __future__ import annotations

import math

import numpy as np

from ..gauges.sampling import column_top

G = 9.81
BRINK_RATIO_ROUSE = 0.715


def bed_elevation(profile, x: np.ndarray) -> np.ndarray:
    """The highest wall-profile elevation over each x (the surface water flows on)."""
    pts = np.asarray(profile, float)
    out = np.full(x.shape, -np.inf)
    for (xa, ya), (xb, yb) in zip(pts[:-1], pts[1:]):
        lo, hi = min(xa, xb), max(xa, xb)
        inside = (x >= lo) & (x <= hi)
        if not inside.any():
            continue
        y = np.full(x.shape, max(ya, yb)) if hi - lo < 1e-12 else ya + (yb - ya) * (x - xa) / (xb - xa)
        out = np.where(inside, np.maximum(out, y), out)
    return out


def crest_section(snapshots: list, profile, x_start: float, x_end: float, t0: float, t1: float, dx: float,
                  q_target: float, q_measured: float | None = None) -> dict:
    """The critical section between ``x_start`` (weir face) and ``x_end`` (first step edge)
    from the snapshots (t, arrays) with t0 <= t <= t1 (see the module docstring)."""
    x = np.arange(x_start + 0.5 * dx, x_end - 0.25 * dx, dx)
    zb = bed_elevation(profile, x)
    depths, speeds = [], []
    for t, a in snapshots:
        if not t0 - 1e-9 <= t <= t1 + 1e-9:
            continue
        fluid = a["kind"] == 0
        xs, ys, us = a["x"][fluid], a["y"][fluid], a["u"][fluid]
        order = np.argsort(xs)
        xs, ys, us = xs[order], ys[order], us[order]
        lo = np.searchsorted(xs, x - 0.5 * dx)
        hi = np.searchsorted(xs, x + 0.5 * dx)
        d, u = np.full(x.size, np.nan), np.full(x.size, np.nan)
        for j, (i0, i1) in enumerate(zip(lo, hi)):
            col = ys[i0:i1] >= zb[j]
            if not col.any():
                continue
            top = column_top(ys[i0:i1][col], dx)
            below = col & (ys[i0:i1] <= top)
            d[j], u[j] = top - zb[j], float(np.mean(us[i0:i1][below]))
        depths.append(d)
        speeds.append(u)
    h_c = (q_target ** 2 / G) ** (1.0 / 3.0)
    out = {"x_m": x, "bed_m": zb, "snapshots": len(depths), "h_c_target_m": h_c,
           "h_c_measured_m": (q_measured ** 2 / G) ** (1.0 / 3.0) if q_measured else None,
           "criterion": "first station downstream of the weir face where Fr = U / sqrt(g d) reaches 1 "
                        "(time means over the steady window, snapshots)"}
    if not depths:
        return out | {"critical_found": False}
    with np.errstate(invalid="ignore"):
        d, u = np.nanmean(depths, axis=0), np.nanmean(speeds, axis=0)
        fr = u / np.sqrt(G * d)
    out |= {"depth_m": d, "velocity_m_per_s": u, "froude": fr, "q_local_m2_per_s": u * d}
    above = np.nonzero(fr >= 1.0)[0]
    if above.size == 0 or above[0] == 0:
        return out | {"critical_found": False}
    j = above[0]
    w = (1.0 - fr[j - 1]) / (fr[j] - fr[j - 1])
    d_crit = float(d[j - 1] + w * (d[j] - d[j - 1]))
    brink = float(d[-1])
    q_here = float((u * d)[j - 1] + w * ((u * d)[j] - (u * d)[j - 1]))
    return out | {"critical_found": True, "x_critical_m": float(x[j - 1] + w * dx), "d_critical_m": d_crit,
                  "q_local_at_critical_m2_per_s": q_here,  # U d there: below q where the column is loose
                  "d_critical_over_h_c": d_crit / h_c, "d_critical_error_pct": 100.0 * (d_crit / h_c - 1.0),
                  "brink_depth_m": brink, "brink_over_h_c": brink / h_c,
                  "brink_reference_rouse": BRINK_RATIO_ROUSE}
