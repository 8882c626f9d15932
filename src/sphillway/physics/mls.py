"""First-order moving-least-squares (MLS) extrapolation of the density from the fluid around
a point, shared by the inlet's buffer (:mod:`sphillway.boundaries.inlet`) and the modified
dynamic boundary (:mod:`sphillway.boundaries.mdbc`).

At a point g the density is fitted as rho(x) = rho_g + grad rho . (x - x_g) by least squares
over the fluid particles j within the kernel support, weighted by V_j W(x_j - x_g):

    [ sum V W      sum V W p_x      sum V W p_y     ] [ rho_g         ]   [ sum V W rho_j     ]
    [ sum V W p_x  sum V W p_x^2    sum V W p_x p_y ] [ h d rho / dx  ] = [ sum V W rho_j p_x ]
    [ sum V W p_y  sum V W p_x p_y  sum V W p_y^2   ] [ h d rho / dy  ]   [ sum V W rho_j p_y ]

with p = (x_j - x_g) / h (offsets in units of h, so the matrix divided by its first entry is
a shape measure independent of h). Where that normalised determinant is below
:data:`MLS_MIN_DET` (the fluid covers too little of the support to fix a gradient: a free
surface, a thin layer) the fit falls back to the Shepard average sum m_j W / sum V_j W and no
gradient. A linear density field is reproduced exactly (the test of both users).
"""
from __future__ import annotations

from numba import njit

MLS_MIN_DET = 1e-3  # normalised moment determinant below which the fit is Shepard's
MLS_SUMS = 9  # the moment sums: the matrix's six entries, then the right-hand side's three


@njit(cache=True, fastmath=True, inline="always")
def mls_add(s, ex, ey, w, m_j, rho_j, inv_h):
    """Add fluid particle j, at (ex, ey) = x_j - x_g with kernel value w, to the sums ``s``
    (an array of :data:`MLS_SUMS`): s[0..5] the matrix's entries (00, 01, 02, 11, 12, 22),
    s[6..8] the right-hand side (its first, sum V W rho_j = sum m_j W, is also the Shepard
    numerator)."""
    vw = m_j / rho_j * w
    px = ex * inv_h
    py = ey * inv_h
    s[0] += vw
    s[1] += vw * px
    s[2] += vw * py
    s[3] += vw * px * px
    s[4] += vw * px * py
    s[5] += vw * py * py
    s[6] += m_j * w
    s[7] += m_j * w * px
    s[8] += m_j * w * py


@njit(cache=True, fastmath=True, inline="always")
def mls_fit(s, h):
    """(rho_g, d rho/dx, d rho/dy) from the sums ``s`` of :func:`mls_add`. Callers check
    s[0] > 0 (some fluid within the support) first."""
    a00 = s[0]
    c01 = s[1] / a00
    c02 = s[2] / a00
    c11 = s[3] / a00
    c12 = s[4] / a00
    c22 = s[5] / a00
    s0 = s[6] / a00
    det = c11 * c22 - c12 * c12 - c01 * (c01 * c22 - c12 * c02) + c02 * (c01 * c12 - c11 * c02)
    if abs(det) < MLS_MIN_DET:
        return s0, 0.0, 0.0
    s1 = s[7] / a00
    s2 = s[8] / a00
    # Cramer's rule on [[1, c01, c02], [c01, c11, c12], [c02, c12, c22]] (rho_g, h gx, h gy) = s
    d0 = s0 * (c11 * c22 - c12 * c12) - c01 * (s1 * c22 - c12 * s2) + c02 * (s1 * c12 - c11 * s2)
    d1 = (s1 * c22 - c12 * s2) - s0 * (c01 * c22 - c12 * c02) + c02 * (c01 * s2 - s1 * c02)
    d2 = (c11 * s2 - s1 * c12) - c01 * (c01 * s2 - s1 * c02) + s0 * (c01 * c12 - c11 * c02)
    return d0 / det, d1 / (det * h), d2 / (det * h)
