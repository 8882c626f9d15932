"""Shared construction of a rectangular open tank with a block of still water in it."""
from __future__ import annotations

import numpy as np

from ..geometry import fill_rectangle, hydrostatic_density, wall_layers
from ..physics.eos import TaitEOS
from ..state import FLUID, WALL, Particles


def tank_with_water(width: float, wall_height: float, water_width: float, water_height: float,
                    dx: float, eos: TaitEOS, gravity: float) -> Particles:
    """An open tank [0, width] x [0, wall_height] (wall surfaces) holding water in
    [0, water_width] x [0, water_height] at hydrostatic density. Mass m = rho dx^2."""
    wx, wy = wall_layers([(0.0, wall_height), (0.0, 0.0), (width, 0.0), (width, wall_height)], dx)
    fx, fy = fill_rectangle(0.0, 0.0, water_width, water_height, dx)
    frho = hydrostatic_density(fy, water_height, eos, gravity)
    x = np.concatenate([fx, wx])
    y = np.concatenate([fy, wy])
    rho = np.concatenate([frho, np.full(wx.size, eos.rho0)])
    kind = np.concatenate([np.full(fx.size, FLUID), np.full(wx.size, WALL)])
    return Particles.create(x, y, rho, rho * dx * dx, kind)


def tank_particle_estimate(width: float, wall_height: float, water_width: float,
                           water_height: float, dx: float) -> float:
    """Particle count of :func:`tank_with_water` before building it (for the memory check)."""
    return water_width * water_height / dx ** 2 + 2.0 * (width + 2 * wall_height) / dx
