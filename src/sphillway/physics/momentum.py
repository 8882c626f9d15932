"""Pressure gradient of the momentum equation, Gu et al. 2017 eq. 7 (Monaghan 1992).

(du_a/dt)_P = - sum_b m_b (P_a/rho_a^2 + P_b/rho_b^2) grad_a W_ab

The form is anti-symmetric in a and b, so pair forces cancel and momentum is conserved.
"""
from numba import njit


@njit(cache=True, fastmath=True, inline="always")
def pressure_pair(p_rho2_a, p_rho2_b):
    """K_ab = P_a/rho_a^2 + P_b/rho_b^2; a gets -m_b K f r_ab, b gets +m_a K f r_ab."""
    return p_rho2_a + p_rho2_b
