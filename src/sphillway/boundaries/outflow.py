"""Open outflow: fluid that enters a declared outlet region is removed from the
computation; its count, mass (kg per m of depth) and time are recorded.

Fluid that leaves anywhere else has gone through a wall: that is a leak, reported by
:mod:`sphillway.checks` as an instability (SPHysics stops at 100 exits in one step and
silently loses mass; sphillway never does).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..state import FLUID, Particles


@dataclass(frozen=True)
class Outlet:
    """Fluid whose centre lies in [xmin, xmax] x [ymin, ymax] (m) leaves the domain."""

    xmin: float
    xmax: float = math.inf
    ymin: float = -math.inf
    ymax: float = math.inf

    def remove(self, p: Particles) -> tuple[int, float]:
        """Drop the fluid particles inside the outlet; return (count, mass removed)."""
        inside = ((p.kind == FLUID) & (p.x >= self.xmin) & (p.x <= self.xmax)
                  & (p.y >= self.ymin) & (p.y <= self.ymax))
        count = int(np.count_nonzero(inside))
        if count == 0:
            return 0, 0.0
        mass = math.fsum(p.m[inside])
        p.select(~inside)
        return count, mass
