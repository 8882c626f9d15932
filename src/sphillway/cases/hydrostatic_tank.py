"""Hydrostatic tank: still water in a closed-bottom tank; the pressure must settle to
p = rho0 g (H - y) (textbook)."""
from __future__ import annotations

import math

import numpy as np

from ..physics.eos import TaitEOS
from ..scheme import Scheme
from ..state import FLUID
from .case import Box, Case, check_memory, check_resolution, check_t_end
from .tank import tank_particle_estimate, tank_with_water

TANK_WIDTH = 1.0
WATER_DEPTH = 0.5
TANK_WALL_HEIGHT = 0.7


def tank_series(p, case) -> dict:
    """bottom_pressure: mean pressure of the fluid particles in the lowest layer (Pa),
    away from the side walls; kinetic_energy: fluid kinetic energy (J per m of depth)."""
    fluid = p.kind == FLUID
    x, y = p.x[fluid], p.y[fluid]
    band = (y < 1.5 * case.dx) & (x > 3 * case.dx) & (x < TANK_WIDTH - 3 * case.dx)
    pres = case.eos.pressure(p.rho[fluid][band])
    ke = 0.5 * float(np.sum(p.m[fluid] * (p.u[fluid] ** 2 + p.v[fluid] ** 2)))
    return {"bottom_pressure": float(pres.mean()) if pres.size else float("nan"), "kinetic_energy": ke}


def build(dx: float = 0.02, t_end: float = 2.0, scheme: Scheme | None = None,
          c0: float | None = None) -> Case:
    """dx (m), t_end (s); c0 (m/s) defaults to 10 sqrt(g H) (SPHysics rule for still water).
    Scheme: :meth:`Scheme.validated` with artificial viscosity 0.1 to damp the start-up
    acoustic waves."""
    check_resolution(dx, WATER_DEPTH, "water depth")
    check_t_end(t_end)
    check_memory(tank_particle_estimate(TANK_WIDTH, TANK_WALL_HEIGHT, TANK_WIDTH, WATER_DEPTH, dx), dx)
    scheme = scheme or Scheme.validated(alpha=0.1)
    g = scheme.gravity
    eos = TaitEOS(c0=c0) if c0 else TaitEOS.for_speed(math.sqrt(g * WATER_DEPTH))
    p = tank_with_water(TANK_WIDTH, TANK_WALL_HEIGHT, TANK_WIDTH, WATER_DEPTH, dx, eos, g)
    return Case(
        name="hydrostatic-tank",
        description="still water 0.5 m deep in a 1 m wide tank; p must match rho g (H - y)",
        particles=p, dx=dx, eos=eos, scheme=scheme,
        domain=Box(-dx, TANK_WIDTH + dx, -dx),
        t_end=t_end, snapshot_interval=0.25, series_interval=0.01,
        series=tank_series,
        parameters={"tank_width_m": TANK_WIDTH, "water_depth_m": WATER_DEPTH},
    )
