"""Fluid regions filled on a square lattice at spacing dx, with hydrostatic density."""
from __future__ import annotations

import numpy as np

from ..physics.eos import TaitEOS


def fill_rectangle(x0: float, y0: float, width: float, height: float, dx: float):
    """Particle centres of the cells of a dx-lattice covering [x0, x0+width] x [y0, y0+height].

    The first centre is dx/2 inside each edge, so a fluid particle sits dx/2 from a wall line.
    """
    nx = int(round(width / dx))
    ny = int(round(height / dx))
    xs = x0 + (np.arange(nx) + 0.5) * dx
    ys = y0 + (np.arange(ny) + 0.5) * dx
    xx, yy = np.meshgrid(xs, ys)
    return xx.ravel(), yy.ravel()


def hydrostatic_density(y: np.ndarray, surface: float, eos: TaitEOS, gravity: float = 9.81):
    """rho = rho0 (1 + rho0 g (H - y) / B)^(1/7): the Tait density of p = rho0 g (H - y)."""
    p = eos.rho0 * gravity * np.maximum(surface - y, 0.0)
    return eos.density(p)
