"""Variable time step (Monaghan & Kos 1999; SPHysics), DESIGN §1:

dt = CFL min( min_a sqrt(h / |f_a|),  min_a h / (c0 + max_b |h u_ab.r_ab / (r_ab^2 + eta^2)|) )

f_a is the acceleration of fluid particle a (gravity included); the second term is the
acoustic limit, whose signal term carries the artificial viscosity's. Below both, the
viscous (diffusion) limit, :func:`viscous_dt`,

dt <= C h^2 / nu,   C = 0.125 min(1, beta),   nu = nu0 + alpha h c0 / 8

Morris, Fox & Zhu (1997, J. Comput. Phys. 136:214)'s 0.125 h^2 / nu, read as the limit of
an integrator stable on the negative real axis to z = lambda dt = -1 (pec, beta = 1; the
predictor-corrector's interval reaches -2, kept at 0.125), scaled for one whose interval is
shorter: ab3's reaches -0.545, so C = 0.068. nu adds the artificial viscosity's equivalent
kinematic viscosity in 2D, alpha h c0 / 8 (Monaghan 2005, Rep. Prog. Phys. 68:1703). Measured
(Poiseuille, nu = 1e-3 m^2/s, benchmarks/stable_cfl.py): ab3 held dt = 0.088 h^2 / nu and broke
at 0.11, pec and the predictor-corrector held 0.118. The SPS eddy viscosity nu_t =
(C_s dx)^2 |S| is left out: it binds only for |S| > C h c0 / (CFL (C_s dx)^2), at dx = 0.01 m
and c0 = 35 m/s over 5e4 1/s (600 m/s across a centimetre), never in a run that holds.
"""
from __future__ import annotations

import math

from numba import njit, prange

from ..core.state import FLUID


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


def viscous_dt(scheme, h: float, c0: float, real_axis_bound: float) -> float:
    """The viscous limit C h^2 / nu (s) of the module docstring for ``scheme`` and an
    integrator stable on the negative real axis to z = -``real_axis_bound`` (its class's
    ``real_axis_bound``, :mod:`sphillway.solver.integrators`); inf without a physical or artificial
    viscosity."""
    nu = (scheme.laminar.nu0 if scheme.laminar is not None else 0.0) + (
        scheme.artificial.alpha * h * c0 / 8.0 if scheme.artificial is not None else 0.0)
    if nu <= 0.0:
        return math.inf
    return 0.125 * min(1.0, real_axis_bound) * h * h / nu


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


@njit(cache=True)
def step_towards(t, dt, target):
    """The step from t towards a ``target`` time more than 1e-9 dt ahead: a gap under dt taken
    whole (landing on it), one under 2 dt split in two (so no step is much shorter than
    dt / 2), else dt. Returns (dt, the step's end time, whether it lands). The host's
    :meth:`sphillway.simulation.Simulation._next_dt` and the CUDA clock
    (:func:`sphillway.backends.cuda_kernels.clock_kernels`) both take their steps by it."""
    gap = target - t
    if gap <= dt:
        return gap, target, True
    if gap < 2.0 * dt:
        dt = 0.5 * gap
    return dt, t + dt, False
