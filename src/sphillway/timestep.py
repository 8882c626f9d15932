"""Variable time step (Monaghan & Kos 1999; SPHysics), DESIGN §1:

dt = CFL min( min_a sqrt(h / |f_a|),  min_a h / (c0 + max_b |h u_ab.r_ab / (r_ab^2 + eta^2)|) )

f_a is the acceleration of fluid particle a (gravity included); the second term is the
acoustic / viscous limit.
"""
from __future__ import annotations

import math

from numba import njit, prange

from .state import FLUID


@njit(cache=True, fastmath=True, inline="always")
def particle_dt(ax, ay, signal, is_fluid, h, c0):
    """The limit particle a sets on dt / CFL: min(sqrt(h / |f_a|) (fluid only),
    h / (c0 + max_b |h u_ab.r_ab / (r_ab^2 + eta^2)|)). Shared by the CPU and CUDA backends."""
    fa = math.sqrt(ax * ax + ay * ay) if is_fluid else 0.0
    df = math.sqrt(h / fa) if fa > 0.0 else 1e30
    return min(h / (c0 + signal), df)


@njit(parallel=True, cache=True, fastmath=True)
def stable_dt(ax, ay, signal, kind, h, c0, cfl):
    """Return dt (s), a parallel min over the particles."""
    best = 1e30
    for i in prange(ax.shape[0]):
        best = min(best, particle_dt(ax[i], ay[i], signal[i], kind[i] == FLUID, h, c0))
    return cfl * best


@njit(cache=True)
def limiting_particle(ax, ay, signal, kind, h, c0, cfl):
    """Return (dt, index of the particle that limits it); serial, for reports."""
    best = 1e30
    where = -1
    for i in range(ax.shape[0]):
        lim = particle_dt(ax[i], ay[i], signal[i], kind[i] == FLUID, h, c0)
        if lim < best:
            best = lim
            where = i
    return cfl * best, where
