"""Shepard density filter (Colagrossi & Landrini 2003; SPHysics), Gu et al. 2017 §2.

Every ``every`` steps the fluid densities are re-initialised with a zeroth-order
(Shepard) kernel average, self term included:

    rho_a = sum_b m_b W_ab / sum_b (m_b / rho_b) W_ab

It removes the high-frequency density noise that the continuity equation accumulates.
Wall particles are neither filtered nor summed: their density is clamped to >= rho0 and
does not carry the wall pressure (DESIGN §6), so including them would pull the first fluid
layer's density towards rho0. The Shepard normalisation makes the truncated sum a
consistent average of the fluid densities. Inlet buffer particles are summed as fluid (they
are fluid entering) but not filtered: the inlet sets their density.
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from numba import njit

from ..core.compiled import cached_variant
from .kernels import Kernel, kernel_value
from .neighbours import minimum_image
from ..core.state import FLUID, WALL


@dataclass(frozen=True)
class ShepardFilter:
    every: int = 30

    def due(self, step: int) -> bool:
        """Filtered before the step's first force evaluation on steps every, 2 every, ..."""
        return step > 0 and step % self.every == 0


@njit(cache=True, fastmath=True, inline="always")
def shepard_terms(w, m_b, rho_b):
    """Particle b's share of a's Shepard sums: (m_b W_ab, V_b W_ab); a's own with W(0).
    Shared by the CPU filter below and the CUDA backend's."""
    return m_b * w, m_b / rho_b * w


@lru_cache(maxsize=None)
def make_shepard(kernel: Kernel, period: float = 0.0):
    """Compile the Shepard filter pass for ``kernel`` (serial over the half list: it runs
    once every ``every`` steps, so its cost is small); ``period`` > 0: periodic in y."""
    code = kernel.code

    def shepard(x, y, rho, m, kind, nbl, nbc, h, num, den):
        n = x.shape[0]
        inv_h = 1.0 / h
        w0 = kernel_value(code, 0.0, h)
        for i in range(n):
            num[i], den[i] = shepard_terms(w0, m[i], rho[i])
        for i in range(n):
            if kind[i] == WALL:
                continue
            for k in range(nbc[i]):
                j = nbl[i, k]
                if kind[j] == WALL:  # inlet buffer particles count as fluid
                    continue
                dx = x[i] - x[j]
                dy = minimum_image(y[i] - y[j], period)
                w = kernel_value(code, np.sqrt(dx * dx + dy * dy) * inv_h, h)
                a_num, a_den = shepard_terms(w, m[j], rho[j])
                b_num, b_den = shepard_terms(w, m[i], rho[i])
                num[i] += a_num
                den[i] += a_den
                num[j] += b_num
                den[j] += b_den
        for i in range(n):
            if kind[i] == FLUID:
                rho[i] = num[i] / den[i]

    return cached_variant(shepard, f"kernel{code}-period{period!r}", fastmath=True)
