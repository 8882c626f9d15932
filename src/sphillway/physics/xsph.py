"""XSPH velocity correction (Monaghan 1989), Gu et al. 2017 eq. 9.

dr_a/dt = u_a + eps sum_b (m_b / rho_ab) u_ba W_ab,  rho_ab = (rho_a + rho_b)/2

eps in [0, 1]; SPHysics uses 0.5. Summed over fluid neighbours only, so that walls do not
drag the particles next to them.
"""
from __future__ import annotations

from dataclasses import dataclass

from numba import njit


@dataclass(frozen=True)
class XSPH:
    eps: float = 0.5


@njit(cache=True, fastmath=True, inline="always")
def xsph_pair(w, inv_rho_sum):
    """X_ab = W_ab / rho_ab = 2 W_ab / (rho_a + rho_b) (``inv_rho_sum`` = 1 / (rho_a + rho_b));
    a gets eps m_b X u_ba, b gets eps m_a X u_ab."""
    return 2.0 * w * inv_rho_sum
