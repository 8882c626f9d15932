"""Pressure gradient of the momentum equation, Gu et al. 2017 eq. 7 (Monaghan 1992).

(du_a/dt)_P = - sum_b m_b (P_a/rho_a^2 + P_b/rho_b^2) grad_a W_ab

The form is anti-symmetric in a and b, so pair forces cancel and momentum is conserved.

Between a fluid and a wall particle K_ab is kept >= 0: a wall pushes, it never pulls. The
wall's own density is already clamped to >= rho0 for this reason (Dalrymple & Knio 2001;
SPHysics), but a fluid particle in tension (P_a < 0, the WCSPH tensile noise) was still drawn
into the wall by its own P_a / rho_a^2: measured at dx 0.01, a slow particle at -1.8 kPa
ended among the wall layers at the weir's upstream corner (inlet-fed Meireles-Matos,
t = 11.5 s), and one at -0.8 kPa sank through the flat floor of the inlet-fed channel
(t = 10.3 s).
"""
from numba import njit


@njit(cache=True, fastmath=True, inline="always")
def pressure_pair(p_rho2_a, p_rho2_b, wall_pair):
    """K_ab = P_a/rho_a^2 + P_b/rho_b^2 (>= 0 when ``wall_pair``: one of the two is a wall);
    a gets -m_b K f r_ab, b gets +m_a K f r_ab."""
    k = p_rho2_a + p_rho2_b
    return max(k, 0.0) if wall_pair else k
