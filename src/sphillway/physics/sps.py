"""Sub-particle-scale (SPS) turbulence closure (Gotoh et al. 2001; Dalrymple & Rogers 2006).

Eddy viscosity and stress per particle, from the SPH strain rate S_ij:

    nu_t = (C_s dl)^2 |S|,   |S| = sqrt(2 S_ij S_ij)
    tau_ij / rho = nu_t (2 S_ij - 2/3 S_kk delta_ij) - 2/3 C_I dl^2 delta_ij |S|^2

and the force of the stress on particle a (Dalrymple & Rogers 2006 eq. 12):

    (du_a/dt)_SPS = sum_b m_b (tau_a/rho_a^2 + tau_b/rho_b^2) . grad_a W_ab

The velocity gradient is the SPH estimate
grad u_a = sum_b (m_b / rho_b) (u_b - u_a) (x) grad_a W_ab, taken from the previous force
evaluation (the stress is lagged by one evaluation, as in SPHysics).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from numba import njit


@dataclass(frozen=True)
class SPSTurbulence:
    """Smagorinsky constant C_s and isotropic (Yoshizawa) constant C_I; dl = particle spacing."""

    cs: float = 0.12
    ci: float = 0.0066


@njit(cache=True, fastmath=True, inline="always")
def sps_stress_over_rho2(dudx, dudy, dvdx, dvdy, rho, cs, ci, dl):
    """Return tau_xx/rho^2, tau_xy/rho^2, tau_yy/rho^2 from the velocity gradient (2D)."""
    sxx = dudx
    syy = dvdy
    sxy = 0.5 * (dudy + dvdx)
    s2 = 2.0 * (sxx * sxx + syy * syy + 2.0 * sxy * sxy)  # |S|^2
    s_abs = math.sqrt(s2)
    nu_t = (cs * dl) ** 2 * s_abs
    div = sxx + syy
    iso = 2.0 / 3.0 * ci * dl * dl * s2
    inv_rho = 1.0 / rho
    txx = (nu_t * (2.0 * sxx - 2.0 / 3.0 * div) - iso) * inv_rho
    tyy = (nu_t * (2.0 * syy - 2.0 / 3.0 * div) - iso) * inv_rho
    txy = nu_t * 2.0 * sxy * inv_rho
    return txx, txy, tyy
