"""Open outflow: fluid that enters a declared outlet region is removed from the
computation; its count, mass (kg per m of depth) and time are recorded.

Fluid that leaves anywhere else has gone through a wall: that is a leak, reported by
:mod:`sphillway.solver.checks` as an instability (SPHysics stops at 100 exits in one step and
silently loses mass; sphillway never does).

Wall particles inside the outlet region rest at rho0 (:func:`rest_walls`): the fluid that
compresses them as it approaches (DBC's continuity rate) is deleted before it moves away, so
the rate that would bring their density back never comes. Measured on the inlet-fed
Meireles-Matos case at dx 0.01 m, the floor's first wall particle past the outlet line
ratcheted to 1.12 rho0 at t = 2 s and 1.37 rho0 at 12 s, with one or two fluid particles in
its support all along.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from ..core.state import FLUID, WALL, Particles


@njit(cache=True, inline="always")
def in_outlet(x, y, xmin, xmax, ymin, ymax):
    """Whether a fluid particle at (x, y) has entered the outlet region. Shared by the CPU
    removal below and the CUDA corrector."""
    return xmin <= x <= xmax and ymin <= y <= ymax


@njit(cache=True)
def outlet_mask(x, y, kind, xmin, xmax, ymin, ymax):
    """The fluid particles inside the outlet region."""
    out = np.zeros(x.shape[0], np.bool_)
    for i in range(x.shape[0]):
        out[i] = kind[i] == FLUID and in_outlet(x[i], y[i], xmin, xmax, ymin, ymax)
    return out


@njit(cache=True)
def rest_walls(x, y, kind, rho, dbc_rho, xmin, xmax, ymin, ymax, rho0):
    """Wall particles inside the outlet region back to rho0 (their DBC density too)."""
    for i in range(x.shape[0]):
        if kind[i] == WALL and in_outlet(x[i], y[i], xmin, xmax, ymin, ymax):
            rho[i] = rho0
            dbc_rho[i] = rho0


@dataclass(frozen=True)
class Outlet:
    """Fluid whose centre lies in [xmin, xmax] x [ymin, ymax] (m) leaves the domain."""

    xmin: float
    xmax: float = math.inf
    ymin: float = -math.inf
    ymax: float = math.inf

    def remove(self, p: Particles, rho0: float) -> tuple[int, float]:
        """Drop the fluid particles inside the outlet, and rest its walls at ``rho0``
        (:func:`rest_walls`); return (count, mass removed)."""
        rest_walls(p.x, p.y, p.kind, p.rho, p.dbc_rho, self.xmin, self.xmax, self.ymin, self.ymax, rho0)
        inside = outlet_mask(p.x, p.y, p.kind, self.xmin, self.xmax, self.ymin, self.ymax)
        count = int(np.count_nonzero(inside))
        if count == 0:
            return 0, 0.0
        mass = math.fsum(p.m[inside])
        p.select(~inside)
        return count, mass
