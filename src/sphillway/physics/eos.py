"""Tait equation of state (Monaghan 1994; Batchelor 1974), Gu et al. 2017 eq. 4.

P = B ((rho / rho0)^gamma - 1),  B = c0^2 rho0 / gamma,  gamma = 7.

c0 is a numerical sound speed: at least 10 x the largest expected flow speed, so that
density varies by less than about 1 % (Monaghan 1994).
"""
from __future__ import annotations

from dataclasses import dataclass

from numba import njit

GAMMA = 7.0


@njit(cache=True, fastmath=True, inline="always")
def tait_pressure(rho, rho0, b):
    """P = B ((rho/rho0)^7 - 1) in Pa."""
    r = rho / rho0
    r2 = r * r
    return b * (r2 * r2 * r2 * r - 1.0)


@njit(cache=True, fastmath=True)
def tait_density(p, rho0, b):
    """Inverse of :func:`tait_pressure`: rho = rho0 (1 + P/B)^(1/7)."""
    return rho0 * (1.0 + p / b) ** (1.0 / GAMMA)


@dataclass(frozen=True)
class TaitEOS:
    """Tait EOS with reference density rho0 (kg/m^3) and sound speed c0 (m/s)."""

    c0: float
    rho0: float = 1000.0

    @property
    def b(self) -> float:
        """B = c0^2 rho0 / gamma (Pa)."""
        return self.c0 ** 2 * self.rho0 / GAMMA

    @classmethod
    def for_speed(cls, max_speed: float, factor: float = 10.0, rho0: float = 1000.0) -> "TaitEOS":
        """c0 = factor x the largest expected flow speed (the 10x rule, Gu et al. 2017 §2)."""
        return cls(c0=factor * max_speed, rho0=rho0)

    def pressure(self, rho):
        return self.b * ((rho / self.rho0) ** GAMMA - 1.0)

    def density(self, p):
        return self.rho0 * (1.0 + p / self.b) ** (1.0 / GAMMA)
