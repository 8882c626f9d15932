"""Modified dynamic boundary particles, mDBC (English, Dominguez, Vacondio, Crespo, Stansby,
Lind, Chiapponi & Gomez-Gesteira 2022, Comput. Part. Mech. 9:1-15), the scheme key
``boundary = "mdbc"``.

With DBC (:mod:`.dynamic`, the paper's walls) a wall particle's density comes from the
continuity equation and is clamped at rho0, so the first fluid layers next to a wall feel a
pressure that is not the fluid's. With mDBC the same wall particles (same velocity: fixed or their motion's) take, at the start
of every step (after the Shepard filter), the density the fluid has at their ghost point
x_g = x_b + (ghost_dx, ghost_dy), the particle mirrored through the wall surface into the
fluid (:func:`sphillway.geometry.walls.ghost_offsets`):

    rho_b = max(rho_b^DBC, rho_g + grad rho_g . (x_b - x_g)),

rho_g and its gradient the first-order MLS fit (:mod:`sphillway.physics.mls`) over the fluid
and inlet buffer particles within 2h of the ghost, the Shepard average where the fit is
singular (the ghost near a free surface), rho_b^DBC alone where no fluid is within 2h. Within
the step the wall densities advance by their continuity rate through the predictor and the
corrector, clamped to >= rho0, as dynamic boundary particles do
(:func:`sphillway.solver.integrators.particle_update`; DualSPHysics too applies mDBC in the
predictor only). Under a still column the walls carry rho0 g (H - y_b), the hydrostatic
pressure continued through the wall.

rho_b^DBC (``Particles.dbc_rho``) is the density the particle would have as a plain dynamic
boundary particle: advanced by its continuity rate every step (:func:`advance_dbc_density`),
clamped to >= rho0, never reset. Fluid that presses on a wall raises it, as it raises a DBC
wall's, so the wall pushes back however little pressure the fluid itself carries; under a
still column it stays near rho0, below the extrapolation, and the wall carries the fluid's
pressure. Measured need, the inlet-fed Meireles-Matos case at dx 0.01 m: with the
extrapolation alone, before each force evaluation, five variants (with or without delta-SPH
and the Shepard filter) stopped at t = 1.5-4.3 s with fluid inside the steps' or the floor's
wall layers, and once a step with delta-SPH at 3.1 s (with the Shepard filter alone it ran
the 7 s tried): the first water falling from the crest onto step 1 at about rho0 met tread
particles at rho0 (no pressure on either side, no force) and passed in; in the nooks slow
water sank in the same way. With the DBC floor, mDBC + delta-SPH runs the case's 12 s.

The ghost's neighbours are found in the step's cell list (cells of side >= 2h; the ghost's
cell and the eight around it, a ghost outside the grid clamped into its edge cells: no
particle lies within 2h of a ghost more than a cell beyond the grid).
"""
from __future__ import annotations

import math
from functools import lru_cache

import numpy as np
from numba import njit, prange

from ..physics.neighbours import minimum_image
from ..physics.mls import MLS_SUMS, mls_add, mls_fit
from ..core.state import WALL
from .dynamic import wall_density

BOUNDARIES = ("dbc", "mdbc")


@njit(cache=True, fastmath=True, inline="always")
def extrapolated_density(rho_g, grad_x, grad_y, ghost_dx, ghost_dy, floor):
    """rho_b = max(floor, rho_g + grad rho_g . (x_b - x_g)), x_b - x_g = -(ghost offset)."""
    rho = rho_g - grad_x * ghost_dx - grad_y * ghost_dy
    return rho if rho > floor else floor


@njit(parallel=True, cache=True)
def advance_dbc_density(kind, dbc_rho, drho, dt, rho0):
    """The walls' DBC densities over a step, dbc_rho += dt drho (the corrector's continuity
    rate, as the predictor-corrector advances any density), clamped as a DBC wall's
    (:func:`~sphillway.boundaries.dynamic.wall_density`)."""
    for i in prange(kind.shape[0]):
        if kind[i] == WALL:
            dbc_rho[i] = wall_density(dbc_rho[i] + dt * drho[i], rho0)


@lru_cache(maxsize=None)
def make_mdbc(kernel, period: float = 0.0):
    """Compile the wall-density pass for ``kernel``; ``period`` > 0: periodic in y (the cell
    rows wrap, separations by minimum image)."""
    w_of = kernel.value

    @njit(parallel=True, fastmath=True)
    def wall_densities(x, y, m, rho, kind, ghost_dx, ghost_dy, dbc_rho, cell_start, ncx, ncy, xmin, ymin, cell,
                       row_h, h):
        """Set rho of every wall particle from the fluid at its ghost point, at least its
        DBC density ``dbc_rho`` (in place)."""
        inv_h = 1.0 / h
        reach2 = 4.0 * h * h
        for b in prange(x.shape[0]):
            if kind[b] != WALL:
                continue
            gx = x[b] + ghost_dx[b]
            gy = y[b] + ghost_dy[b]
            cx = min(max(int(math.floor((gx - xmin) / cell)), 0), ncx - 1)
            c0 = max(cx - 1, 0)
            c1 = min(cx + 1, ncx - 1)
            cy = int(math.floor((gy - ymin) / row_h))
            sums = np.zeros(MLS_SUMS)
            for ry in range(cy - 1, cy + 2):
                if period > 0.0:
                    ry = ry % ncy
                elif ry < 0 or ry >= ncy:
                    continue
                for j in range(cell_start[ry * ncx + c0], cell_start[ry * ncx + c1 + 1]):
                    if kind[j] == WALL:
                        continue
                    ex = x[j] - gx
                    ey = minimum_image(y[j] - gy, period)
                    d2 = ex * ex + ey * ey
                    if d2 < reach2:
                        mls_add(sums, ex, ey, w_of(math.sqrt(d2) * inv_h, h), m[j], rho[j], inv_h)
            if sums[0] > 0.0:
                rho_g, grad_x, grad_y = mls_fit(sums, h)
                rho[b] = extrapolated_density(rho_g, grad_x, grad_y, ghost_dx[b], ghost_dy[b], dbc_rho[b])
            else:
                rho[b] = dbc_rho[b]

    return wall_densities
