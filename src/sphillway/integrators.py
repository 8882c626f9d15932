"""Time integration. The integrator knows only ``model.rates(t)``.

Predictor-corrector (Monaghan 1989; SPHysics), two force evaluations a step:

    phi^{n+1/2} = phi^n + dt/2 F(phi^n)                      (predictor)
    phi^{n+1/2} = phi^n + dt/2 F(phi^{n+1/2})                (corrector)
    phi^{n+1}   = 2 phi^{n+1/2} - phi^n = phi^n + dt F(phi^{n+1/2})

for phi = (r, u, rho); positions move with the XSPH-corrected velocity. Wall particles
update only their density (clamped to >= rho0) and, if they have a prescribed motion, their
position with that motion's velocity at the stage time. Inlet buffer particles discard
their rates: they keep the velocity and density the inlet gave them and move with it.
"""
from __future__ import annotations

import numpy as np
from numba import njit, prange

from .boundaries.dynamic import wall_density
from .state import BUFFER, FLUID


@njit(parallel=True, fastmath=True, cache=True)
def advance(x0, y0, u0, v0, rho0, pu, pv, ax, ay, drho, xu, xv, kind, group,
            wall_u, wall_v, end_u, end_v, c, rho_ref, x, y, u, v, rho):
    """phi = phi0 + c * rate, positions with velocity (pu, pv) + XSPH correction.

    Moving walls are displaced by c * (wall_u, wall_v) (their velocity at the stage's
    midpoint) and take the velocity (end_u, end_v) of the stage's end time."""
    for i in prange(x0.shape[0]):
        if kind[i] == FLUID:
            nx = x0[i] + c * (pu[i] + xu[i])
            ny = y0[i] + c * (pv[i] + xv[i])
            u[i] = u0[i] + c * ax[i]
            v[i] = v0[i] + c * ay[i]
            x[i] = nx
            y[i] = ny
            rho[i] = rho0[i] + c * drho[i]
        elif kind[i] == BUFFER:
            x[i] = x0[i] + c * u0[i]
            y[i] = y0[i] + c * v0[i]
            u[i] = u0[i]
            v[i] = v0[i]
            rho[i] = rho0[i]
        else:
            rho[i] = wall_density(rho0[i] + c * drho[i], rho_ref)
            g = group[i]
            if g >= 0:
                u[i] = end_u[g]
                v[i] = end_v[g]
                x[i] = x0[i] + c * wall_u[g]
                y[i] = y0[i] + c * wall_v[g]


@njit(parallel=True, cache=True)
def save_state(x, y, u, v, rho, x0, y0, u0, v0, rho0):
    """Copy the state at the start of the step (phi^n)."""
    for i in prange(x.shape[0]):
        x0[i] = x[i]
        y0[i] = y[i]
        u0[i] = u[i]
        v0[i] = v[i]
        rho0[i] = rho[i]


class PredictorCorrector:
    """Monaghan (1989) predictor-corrector; see the module docstring."""

    name = "predictor-corrector"
    evaluations_per_step = 2

    def __init__(self):
        self._saved = None

    def step(self, model, t: float, dt: float):
        """Advance ``model`` from t to t + dt; returns the rates of the corrector evaluation
        (the caller's next dt comes from them)."""
        p = model.particles
        n = p.n
        if self._saved is None or self._saved[0].shape[0] != n:
            self._saved = [np.empty(n) for _ in range(5)]
        x0, y0, u0, v0, r0 = self._saved
        save_state(p.x, p.y, p.u, p.v, p.rho, x0, y0, u0, v0, r0)
        r = model.rates(t)
        wu, wv = model.wall_velocities(t + 0.5 * dt)
        advance(x0, y0, u0, v0, r0, u0, v0, r.ax, r.ay, r.drho, r.xu, r.xv, p.kind, p.group,
                wu, wv, wu, wv, 0.5 * dt, model.eos.rho0, p.x, p.y, p.u, p.v, p.rho)
        r = model.rates(t + 0.5 * dt)
        wu1, wv1 = model.wall_velocities(t + dt)
        advance(x0, y0, u0, v0, r0, p.u, p.v, r.ax, r.ay, r.drho, r.xu, r.xv, p.kind, p.group,
                wu, wv, wu1, wv1, dt, model.eos.rho0, p.x, p.y, p.u, p.v, p.rho)
        return r

    def last_good(self, model):
        """The state at the start of the step in progress (positions, velocities, density)."""
        p = model.particles.copy()
        if self._saved is not None and self._saved[0].shape[0] == p.n:
            p.x, p.y, p.u, p.v, p.rho = (a.copy() for a in self._saved)
        return p


INTEGRATORS = {PredictorCorrector.name: PredictorCorrector}
