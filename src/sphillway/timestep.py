"""Variable time step (Monaghan & Kos 1999; SPHysics), DESIGN §1:

dt = CFL min( min_a sqrt(h / |f_a|),  min_a h / (c0 + max_b |h u_ab.r_ab / (r_ab^2 + eta^2)|) )

f_a is the acceleration of fluid particle a (gravity included); the second term is the
acoustic / viscous limit.
"""
from __future__ import annotations

import math

from numba import njit

from .state import FLUID


@njit(cache=True)
def stable_dt(ax, ay, visc, kind, h, c0, cfl):
    """Return (dt, index of the limiting particle)."""
    best = 1e30
    where = -1
    for i in range(ax.shape[0]):
        cv = h / (c0 + visc[i])
        if cv < best:
            best = cv
            where = i
        if kind[i] == FLUID:
            fa = math.sqrt(ax[i] * ax[i] + ay[i] * ay[i])
            if fa > 0.0:
                df = math.sqrt(h / fa)
                if df < best:
                    best = df
                    where = i
    return cfl * best, where
