"""Continuity equation, Gu et al. 2017 eq. 1 (Monaghan 1992).

d rho_a / dt = sum_b m_b u_ab . grad_a W_ab
"""
from numba import njit


@njit(cache=True, fastmath=True, inline="always")
def continuity_pair(f, udotr):
    """u_ab . grad_a W_ab = f (u_ab . r_ab), with grad_a W_ab = f r_ab.

    The same for a and b (u_ba . r_ba = u_ab . r_ab): rho_a gains m_b times it, rho_b m_a.
    """
    return f * udotr
