"""The particle field at points, as Gu et al. (2017) §5.3 sample it: "the weight average of
neighbouring SPH particles within the kernel support range" — the one kernel average of the
gauges, the analysis and the inlet's probe.

Normalised (Shepard) kernel average of the fluid particles b around a point r:

    A(r) = sum_b A_b V_b W(|r - r_b|, h) / sum_b V_b W(|r - r_b|, h),   V_b = m_b / rho_b

with the run's own kernel W (the scheme's ``kernel``: Wendland in the paper, h = 1.3 dx;
:mod:`sphillway.physics.kernels`), so that the average weighs the particles as the SPH sums of the
run do. The denominator S(r) is the filled
fraction of the kernel support (1 inside the water, about 1/2 at a free surface or against
a wall). Points with S < ``MIN_FILL`` have too little water around them to say anything:
they are reported as NaN (the point is in air, or inside a wall).
"""
from __future__ import annotations

import math
from functools import lru_cache

import numpy as np
from numba import prange

from ..core.compiled import cached_variant
from .kernels import KERNELS, SUPPORT, kernel_value
from ..core.state import FLUID

MIN_FILL = 0.3


@lru_cache(maxsize=None)
def _make_kernel_average(kernel: str):
    """The compiled average for the kernel named ``kernel`` (cached across processes: the
    kernel is called through its code, :func:`~sphillway.physics.kernels.kernel_value`)."""
    code = KERNELS[kernel].code

    def average(qx, qy, x, y, vol, values, h, min_fill):
        nq = qx.shape[0]
        nv = values.shape[0]
        out = np.full((nv, nq), np.nan)
        fill = np.zeros(nq)
        r_max2 = (SUPPORT * h) ** 2
        for k in prange(nq):
            acc = np.zeros(nv)
            s = 0.0
            for b in range(x.shape[0]):
                rx = qx[k] - x[b]
                ry = qy[k] - y[b]
                r2 = rx * rx + ry * ry
                if r2 >= r_max2:
                    continue
                w = vol[b] * kernel_value(code, math.sqrt(r2) / h, h)
                s += w
                for c in range(nv):
                    acc[c] += w * values[c, b]
            fill[k] = s
            if s >= min_fill:
                for c in range(nv):
                    out[c, k] = acc[c] / s
        return out, fill
    return cached_variant(average, f"kernel{code}", parallel=True)


def kernel_average(points_x, points_y, p, fields: list[np.ndarray], h: float, kernel: str = "wendland",
                   min_fill: float = MIN_FILL) -> tuple[np.ndarray, np.ndarray]:
    """Normalised kernel averages of ``fields`` (arrays over all particles) at the points,
    weighted with ``kernel`` (a name of :data:`sphillway.physics.kernels.KERNELS`: the run's).

    Returns (averages with one row per field, filled fraction S per point). Only fluid
    particles within the points' bounding box widened by 2h are visited.
    """
    qx = np.ascontiguousarray(points_x, float)
    qy = np.ascontiguousarray(points_y, float)
    if qx.size == 0:  # no points (e.g. a section the water never reached): nothing to average
        return np.zeros((len(fields), 0)), np.zeros(0)
    reach = SUPPORT * h
    near = ((p.kind == FLUID) & (p.x > qx.min() - reach) & (p.x < qx.max() + reach)
            & (p.y > qy.min() - reach) & (p.y < qy.max() + reach))
    vol = p.m[near] / p.rho[near]
    values = np.ascontiguousarray(np.vstack([f[near] for f in fields])) if fields else np.zeros((0, vol.size))
    return _make_kernel_average(kernel)(qx, qy, p.x[near], p.y[near], vol, values, h, min_fill)
