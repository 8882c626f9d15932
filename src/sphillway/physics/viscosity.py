"""Viscous terms: laminar viscosity (Lo & Shao 2002; Gu et al. 2017 eq. 8) and
Monaghan's artificial viscosity (Monaghan 1992) as an option."""
from __future__ import annotations

from dataclasses import dataclass

from numba import njit


@dataclass(frozen=True)
class LaminarViscosity:
    """Laminar viscosity of Lo & Shao (2002), Gu et al. 2017 eq. 8.

    (du_a/dt)_nu = sum_b m_b 4 nu0 (r_ab . grad_a W_ab) / ((rho_a + rho_b)(r_ab^2 + eta^2)) u_ab

    nu0: kinematic viscosity (m^2/s), 1e-6 for water; eta^2 = 0.01 h^2.
    """

    nu0: float = 1.0e-6


@njit(cache=True, fastmath=True, inline="always")
def laminar_pair(f, r2, inv_r2eta, inv_rho_sum, nu0):
    """L_ab = 4 nu0 (r_ab . grad W) / ((rho_a + rho_b)(r^2 + eta^2)), r . grad W = f r^2,
    ``inv_rho_sum`` = 1 / (rho_a + rho_b) (the pair's three terms share one division);
    a gets m_b L u_ab, b gets m_a L u_ba."""
    return 4.0 * nu0 * f * r2 * inv_r2eta * inv_rho_sum


@dataclass(frozen=True)
class ArtificialViscosity:
    """Monaghan (1992) artificial viscosity.

    (du_a/dt)_Pi = - sum_b m_b Pi_ab grad_a W_ab,
    Pi_ab = -alpha c0 mu_ab / rho_ab_mean  if u_ab . r_ab < 0, else 0,
    mu_ab = h u_ab . r_ab / (r_ab^2 + eta^2).

    alpha: dimensionless; DualSPHysics uses 0.01 by default, 0.01-0.1 is common.
    """

    alpha: float = 0.01


@njit(cache=True, fastmath=True, inline="always")
def artificial_pair(udotr, inv_r2eta, inv_rho_sum, alpha, c0, h):
    """Pi_ab (m^5/(kg s^2)), added to K_ab of the pressure term; zero for separating pairs.
    ``inv_rho_sum`` = 1 / (rho_a + rho_b) = 1 / (2 rho_ab_mean)."""
    mu = h * min(udotr, 0.0) * inv_r2eta
    return -2.0 * alpha * c0 * mu * inv_rho_sum
