"""Hydrostatic tank: still water in a closed-bottom tank; the pressure must settle to
p = rho0 g (H - y) (textbook)."""
from __future__ import annotations

import math

import numpy as np

from ..solver.scheme import Scheme
from ..core.state import FLUID
from .case import Case
from .params import common, check_params
from .tank import Tank, tank_case

TANK_WIDTH = 1.0
WATER_DEPTH = 0.5
TANK_WALL_HEIGHT = 0.7
ALPHA = 0.1  # artificial viscosity of the preset's artificial-viscosity scheme (Scheme.preset; its own: none)
PARAMETERS = common(dx=0.02, t_end=2.0)
TANK = Tank(TANK_WIDTH, TANK_WALL_HEIGHT, TANK_WIDTH, WATER_DEPTH)


def tank_series(p, case, t: float) -> dict:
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
    Scheme: :meth:`Scheme.preset` (delta-SPH damps the start-up acoustic waves; the
    artificial-viscosity base damps them with ALPHA)."""
    check_params(PARAMETERS, {"dx": dx, "t_end": t_end, "c0": c0}, "hydrostatic-tank")
    scheme = scheme or Scheme.preset(ALPHA)
    return tank_case(
        TANK, dx=dx, t_end=t_end, scheme=scheme, c0=c0,
        max_speed=math.sqrt(scheme.gravity * WATER_DEPTH),
        smallest=WATER_DEPTH, what="water depth",
        name="hydrostatic-tank",
        description="still water 0.5 m deep in a 1 m wide tank; p must match rho g (H - y)",
        snapshot_interval=0.25, series_interval=0.01, series=tank_series,
        parameters={"tank_width_m": TANK_WIDTH, "water_depth_m": WATER_DEPTH},
    )
