"""Shared construction of a rectangular open tank with a block of still water in it."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..geometry import fill_rectangle, hydrostatic_density, wall_ghosts, wall_layers
from ..physics.eos import TaitEOS
from ..solver.scheme import Scheme
from ..core.inputs import CaseError, number
from ..core.state import FLUID, WALL, Particles
from .case import Box, Case, check_memory, check_resolution, check_t_end


@dataclass(frozen=True)
class Tank:
    """An open tank [0, width] x [0, wall_height] (wall surfaces, m) holding water in
    [0, water_width] x [0, water_height]."""

    width: float
    wall_height: float
    water_width: float
    water_height: float

    def particle_estimate(self, dx: float) -> float:
        """Particle count of :meth:`particles`, before building them (memory check)."""
        return self.water_width * self.water_height / dx ** 2 + 2.0 * (self.width + 2 * self.wall_height) / dx

    def wall_sensor(self, point, dx: float, key: str) -> tuple[tuple[float, float], tuple[float, float]]:
        """(the point on the nearest wall surface, the wall's inward normal) for a sensor given
        at ``point`` (m): the left wall x = 0, the floor y = 0 or the right wall x = width, the
        side walls up to their height; within dx / 2 of the surface (it is moved onto it), else a
        CaseError naming ``key``."""
        x, y = float(point[0]), float(point[1])
        walls = []
        if -0.5 * dx <= y <= self.wall_height + 0.5 * dx:
            walls += [(abs(x), (0.0, min(max(y, 0.0), self.wall_height)), (1.0, 0.0)),
                      (abs(x - self.width), (self.width, min(max(y, 0.0), self.wall_height)), (-1.0, 0.0))]
        if -0.5 * dx <= x <= self.width + 0.5 * dx:
            walls.append((abs(y), (min(max(x, 0.0), self.width), 0.0), (0.0, 1.0)))
        near = [w for w in walls if w[0] <= 0.5 * dx]
        if not near:
            raise CaseError(f"{key} = [{number(x)}, {number(y)}]: not on a wall of the tank: a sensor lies on the "
                            f"left wall (x = 0, 0 <= y <= {number(self.wall_height)} m), the floor (y = 0, 0 <= x <= "
                            f"{number(self.width)} m) or the right wall (x = {number(self.width)} m), within dx/2 = "
                            f"{number(0.5 * dx)} m")
        _, at, normal = min(near, key=lambda w: w[0])
        return at, normal

    def particles(self, dx: float, eos: TaitEOS, gravity: float, layers: int | None = None) -> Particles:
        """Walls as a staggered double layer (or ``layers`` at spacing dx, for mDBC); water at
        hydrostatic density, m = rho dx^2."""
        surface = [(0.0, self.wall_height), (0.0, 0.0), (self.width, 0.0), (self.width, self.wall_height)]
        wx, wy = wall_layers(surface, dx, layers=layers)
        fx, fy = fill_rectangle(0.0, 0.0, self.water_width, self.water_height, dx)
        frho = hydrostatic_density(fy, self.water_height, eos, gravity)
        x = np.concatenate([fx, wx])
        y = np.concatenate([fy, wy])
        rho = np.concatenate([frho, np.full(wx.size, eos.rho0)])
        kind = np.concatenate([np.full(fx.size, FLUID), np.full(wx.size, WALL)])
        return Particles.create(x, y, rho, rho * dx * dx, kind, ghost=wall_ghosts(x, y, kind == WALL, [surface]))


def tank_case(tank: Tank, *, dx: float, t_end: float, scheme: Scheme, c0: float | None,
              max_speed: float, smallest: float, what: str, **fields) -> Case:
    """Validate dx, t_end and memory (before building anything), then build the case.

    c0 defaults to 10 x ``max_speed`` (m/s); ``smallest`` (m) is the length that needs
    ten particles across, named ``what`` in the error message."""
    check_resolution(dx, smallest, what)
    check_t_end(t_end)
    check_memory(tank.particle_estimate(dx), dx)
    eos = TaitEOS(c0=c0) if c0 else TaitEOS.for_speed(max_speed)
    return Case(particles=tank.particles(dx, eos, scheme.gravity, scheme.wall_layers), dx=dx, eos=eos, scheme=scheme,
                domain=Box(-dx, tank.width + dx, -dx), t_end=t_end, **fields)
