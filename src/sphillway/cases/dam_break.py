"""Dam break: a 1 m wide x 2 m high water column in a 4 m wide tank.

The Koshizuka & Oka (1996) experiment scaled up (their column is L x 2L with L = 0.146 m);
the case DualSPHysics and PySPH ship. Measured: the surge front x from the left wall and the
water height at the left wall, compared with the experiment in non-dimensional form
Z = x/L against T = t sqrt(2g/L).
"""
from __future__ import annotations

import math

import numpy as np

from ..scheme import Scheme
from ..state import FLUID
from .case import Case
from .params import common, check_params
from .tank import Tank, tank_case

COLUMN_WIDTH = 1.0
COLUMN_HEIGHT = 2.0
TANK_WIDTH = 4.0
TANK_WALL_HEIGHT = 3.0
ALPHA = 0.02  # artificial viscosity of the preset's scheme
PARAMETERS = common(dx=0.02, t_end=0.62)
TANK = Tank(TANK_WIDTH, TANK_WALL_HEIGHT, COLUMN_WIDTH, COLUMN_HEIGHT)


def contiguous_extent(values: np.ndarray, start: float, dx: float) -> float:
    """Largest value reached from ``start`` by particles with no gap wider than 2 dx.

    Spray and isolated droplets ahead of the front are not counted. Returns the far edge
    (last particle + dx/2).
    """
    if values.size == 0:
        return start
    bins = np.floor((values - start) / dx).astype(np.int64)
    bins = bins[bins >= 0]
    if bins.size == 0:
        return start
    occupied = np.zeros(bins.max() + 3, bool)
    occupied[bins] = True
    gaps = np.flatnonzero(~occupied[:-1] & ~occupied[1:])
    last = gaps[0] - 1 if gaps.size else bins.max()
    return start + (last + 1) * dx


def dam_break_series(p, case, t: float) -> dict:
    """front_x: surge front from the column's left wall (m); wall_height: water height at
    the left wall (m), both by :func:`contiguous_extent`."""
    dx = case.dx
    fluid = p.kind == FLUID
    x, y = p.x[fluid], p.y[fluid]
    low = y < 0.5 * COLUMN_WIDTH  # the front is the lower surge, not splashes above it
    front = contiguous_extent(x[low], 0.0, dx)
    wall = contiguous_extent(y[x < 2.0 * dx], 0.0, dx)
    return {"front_x": front, "wall_height": wall}


def build(dx: float = 0.02, t_end: float = 0.62, scheme: Scheme | None = None,
          c0: float | None = None) -> Case:
    """dx (m), t_end (s); c0 (m/s) defaults to 10 x sqrt(2 g H), the free-fall speed from
    the column height. Scheme: :meth:`Scheme.standard` with artificial viscosity ALPHA."""
    check_params(PARAMETERS, {"dx": dx, "t_end": t_end, "c0": c0}, "dam-break")
    scheme = scheme or Scheme.standard(alpha=ALPHA)
    return tank_case(
        TANK, dx=dx, t_end=t_end, scheme=scheme, c0=c0,
        max_speed=math.sqrt(2.0 * scheme.gravity * COLUMN_HEIGHT),
        smallest=COLUMN_WIDTH, what="water column width",
        name="dam-break",
        description="1 m x 2 m water column collapsing in a 4 m wide tank (Koshizuka & Oka 1996, scaled)",
        snapshot_interval=0.05, series_interval=0.005,
        series=dam_break_series,
        parameters={"column_width_m": COLUMN_WIDTH, "column_height_m": COLUMN_HEIGHT,
                    "tank_width_m": TANK_WIDTH, "tank_wall_height_m": TANK_WALL_HEIGHT},
    )
