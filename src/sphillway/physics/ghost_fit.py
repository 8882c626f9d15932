"""The fluid's density and velocity at a ghost point, first-order consistent: the fit of the
modified dynamic boundary (English, Dominguez, Vacondio, Crespo, Stansby, Lind, Chiapponi &
Gomez-Gesteira 2022, Comput. Part. Mech. 9:1-15, eqs. 12-15: the corrected SPH
interpolation of Liu & Liu 2006), shared by the walls' ghosts
(:mod:`sphillway.boundaries.mdbc`, both backends) and the inlet's buffer
(:mod:`sphillway.boundaries.inlet`, the mirror through the inlet line).

At a point g the density is taken as rho(x) = rho_g + grad rho_g . (x - x_g); the first-order
conditions are the kernel sum and the kernel-gradient sums of that field over the fluid
particles j within the support, V_j = m_j / rho_j, e = x_j - x_g, p = e / h,
G = h grad_j W(x_j - x_g) = h F(|e|) e (F the kernel's gradient factor):

    [ sum V W      sum V W p_x      sum V W p_y    ] [ rho_g         ]   [ sum m W   ]
    [ sum V G_x    sum V G_x p_x    sum V G_x p_y  ] [ h d rho / dx  ] = [ sum m G_x ]
    [ sum V G_y    sum V G_y p_x    sum V G_y p_y  ] [ h d rho / dy  ]   [ sum m G_y ]

(offsets in units of h and gradients times h: every entry is dimensionless; with the support
full of fluid the matrix tends to diag(1, -1, -1), determinant 1). Where |det| is below
:data:`FIT_MIN_DET` (1e-3, DualSPHysics' limit for mDBC's first-order fit: the fluid covers
too little of the support to fix a gradient, at a free surface or a thin layer) the fit is
the zeroth-order one, the Shepard average sum m_j W / sum V_j W, and no gradient. The
velocity at the ghost is zeroth order, sum V_j W u_j / sum V_j W (as in DualSPHysics' mDBC).
A linear density field is reproduced exactly by the first-order fit (tests/test_mdbc.py).
"""
from __future__ import annotations

from numba import njit

FIT_MIN_DET = 1e-3  # |det| of the (dimensionless) first-order matrix below which the fit is zeroth order
FIT_SUMS = 14  # the matrix's nine entries (row by row), the density's three sums, the velocity's two


@njit(cache=True, fastmath=True, inline="always")
def fit_add(s, ex, ey, w, f, m_j, rho_j, u_j, v_j, h):
    """Add fluid particle j at (ex, ey) = x_j - x_g, kernel value ``w`` and gradient factor
    ``f`` (grad_j W = f (ex, ey)), to the sums ``s`` (an array of :data:`FIT_SUMS`): s[0..8]
    the matrix of the module docstring row by row, s[9..11] its right-hand side (s[9] =
    sum m_j W is also the Shepard numerator), s[12], s[13] sum V W u_j and sum V W v_j."""
    vol = m_j / rho_j
    px = ex / h
    py = ey / h
    gx = h * f * ex
    gy = h * f * ey
    vw = vol * w
    vgx = vol * gx
    vgy = vol * gy
    s[0] += vw
    s[1] += vw * px
    s[2] += vw * py
    s[3] += vgx
    s[4] += vgx * px
    s[5] += vgx * py
    s[6] += vgy
    s[7] += vgy * px
    s[8] += vgy * py
    s[9] += m_j * w
    s[10] += m_j * gx
    s[11] += m_j * gy
    s[12] += vw * u_j
    s[13] += vw * v_j


@njit(cache=True, fastmath=True, inline="always")
def fit_solve(s, h):
    """(rho_g, d rho/dx, d rho/dy, u_g, v_g) from the sums ``s`` of :func:`fit_add`: the
    first-order density where the matrix is regular enough, else the zeroth-order one with no
    gradient; the zeroth-order velocity. Callers check s[0] > 0 (some fluid in the support)."""
    a00, a01, a02 = s[0], s[1], s[2]
    a10, a11, a12 = s[3], s[4], s[5]
    a20, a21, a22 = s[6], s[7], s[8]
    u_g = s[12] / a00
    v_g = s[13] / a00
    minor0 = a11 * a22 - a12 * a21
    minor1 = a10 * a22 - a12 * a20
    minor2 = a10 * a21 - a11 * a20
    det = a00 * minor0 - a01 * minor1 + a02 * minor2
    if abs(det) < FIT_MIN_DET:
        return s[9] / a00, 0.0, 0.0, u_g, v_g
    r0, r1, r2 = s[9], s[10], s[11]
    # Cramer's rule: each unknown's column replaced by the right-hand side
    rho_g = (r0 * minor0 - a01 * (r1 * a22 - a12 * r2) + a02 * (r1 * a21 - a11 * r2)) / det
    hgx = (a00 * (r1 * a22 - a12 * r2) - r0 * minor1 + a02 * (a10 * r2 - r1 * a20)) / det
    hgy = (a00 * (a11 * r2 - r1 * a21) - a01 * (a10 * r2 - r1 * a20) + r0 * minor2) / det
    return rho_g, hgx / h, hgy / h, u_g, v_g
