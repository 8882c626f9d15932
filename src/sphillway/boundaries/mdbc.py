"""Modified dynamic boundary particles, mDBC (English, Dominguez, Vacondio, Crespo, Stansby,
Lind, Chiapponi & Gomez-Gesteira 2022, Comput. Part. Mech. 9:1-15), the scheme key
``boundary = "mdbc"``.

With DBC (:mod:`.dynamic`, the paper's walls) a wall particle's density comes from the
continuity equation and is clamped at rho0, so the first fluid layers next to a wall feel a
pressure that is not the fluid's. With mDBC the same wall particles (same layers, same
velocity: fixed or their motion's) take, before every force evaluation, the density the fluid
has at their ghost point x_g = x_b + (ghost_dx, ghost_dy), the particle mirrored through the
wall surface into the fluid (:func:`sphillway.geometry.walls.ghost_offsets`):

    rho_b = rho_g + grad rho_g . (x_b - x_g),

rho_g and its gradient the first-order MLS fit (:mod:`sphillway.physics.mls`) over the fluid
and inlet buffer particles within 2h of the ghost, the Shepard average where the fit is
singular (the ghost near a free surface), rho0 where no fluid is within 2h. The result is
clamped to >= rho0 as with DBC, so a wall never pulls the fluid (a ghost in a thin sheet or
spray would otherwise extrapolate a tension onto the wall). The wall's own continuity rate is
not used (:func:`sphillway.integrators.particle_update`). Under a still column the wall
particles then carry rho0 g (H - y_b), the hydrostatic pressure continued through the wall.

The velocity the fluid sees on the wall particle (in its continuity and viscous terms): the
wall's own tangential velocity, as with DBC (the same wall friction), and the normal
component of the fluid's velocity at the ghost (its Shepard average u_g) mirrored about the
wall's, u_b.n = 2 u_w.n - u_g.n, n the unit ghost direction: fluid moving into the wall
meets wall particles moving towards it, its density rises and the pressure pushes it back
(the no-penetration treatment of DualSPHysics' mDBC, here without its free slip). Without it
the measured failure: on the inlet-fed Meireles-Matos case at dx 0.01 m (mDBC + delta) the
slow, 2-3 dx deep water beyond the last step sank into the floor's layers (fluid at 1.5 dx
below the surface at t = 4.1 s): a thin layer's ghosts get the Shepard value, no gradient,
and no wall particle's density rises as the fluid settles onto it, as a DBC wall's does.

The ghost's neighbours are found in the step's cell list (cells of side >= 2h; the ghost's
cell and the eight around it, a ghost outside the grid clamped into its edge cells: no
particle lies within 2h of a ghost more than a cell beyond the grid).
"""
from __future__ import annotations

import math
from functools import lru_cache

import numpy as np
from numba import njit, prange

from ..neighbours import minimum_image
from ..physics.mls import MLS_SUMS, mls_add, mls_fit
from ..state import WALL

BOUNDARIES = ("dbc", "mdbc")


@njit(cache=True, fastmath=True, inline="always")
def extrapolated_density(rho_g, grad_x, grad_y, ghost_dx, ghost_dy, rho0):
    """rho_b = max(rho0, rho_g + grad rho_g . (x_b - x_g)), x_b - x_g = -(ghost offset)."""
    rho = rho_g - grad_x * ghost_dx - grad_y * ghost_dy
    return rho if rho > rho0 else rho0


@njit(cache=True, fastmath=True, inline="always")
def no_penetration_velocity(u_w, v_w, u_g, v_g, ghost_dx, ghost_dy):
    """(u_b, v_b): the wall's velocity (u_w, v_w) with its normal component replaced by
    2 u_w.n - u_g.n, n = ghost offset / |ghost offset| (the wall's own for a ghost at the
    particle)."""
    d = math.sqrt(ghost_dx * ghost_dx + ghost_dy * ghost_dy)
    if d == 0.0:
        return u_w, v_w
    nx = ghost_dx / d
    ny = ghost_dy / d
    mirrored = (u_w - u_g) * nx + (v_w - v_g) * ny  # 2 u_w.n - u_g.n - u_w.n
    return u_w + mirrored * nx, v_w + mirrored * ny


@lru_cache(maxsize=None)
def make_mdbc(kernel, period: float = 0.0):
    """Compile the wall pass (density and velocity) for ``kernel``; ``period`` > 0: periodic
    in y (the cell rows wrap, separations by minimum image)."""
    w_of = kernel.value

    @njit(parallel=True, fastmath=True)
    def wall_state(x, y, u, v, m, rho, kind, group, ghost_dx, ghost_dy, wall_u, wall_v, cell_start, ncx, ncy, xmin,
                   ymin, cell, row_h, h, rho0):
        """Set rho, u, v of every wall particle from the fluid at its ghost point (in place);
        ``wall_u, wall_v``: the velocity of each motion group now (group -1: fixed)."""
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
            su = 0.0
            sv = 0.0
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
                        w = w_of(math.sqrt(d2) * inv_h, h)
                        mls_add(sums, ex, ey, w, m[j], rho[j], inv_h)
                        vw = m[j] / rho[j] * w
                        su += vw * u[j]
                        sv += vw * v[j]
            g = group[b]
            u_w = wall_u[g] if g >= 0 else 0.0
            v_w = wall_v[g] if g >= 0 else 0.0
            if sums[0] > 0.0:
                rho_g, grad_x, grad_y = mls_fit(sums, h)
                rho[b] = extrapolated_density(rho_g, grad_x, grad_y, ghost_dx[b], ghost_dy[b], rho0)
                u[b], v[b] = no_penetration_velocity(u_w, v_w, su / sums[0], sv / sums[0], ghost_dx[b], ghost_dy[b])
            else:
                rho[b] = rho0
                u[b] = u_w
                v[b] = v_w

    return wall_state
