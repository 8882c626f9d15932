"""Density diffusion (delta-SPH): Molteni & Colagrossi 2009 (Comput. Phys. Commun.
180:861-872), with the hydrostatic part subtracted (Fourtakas, Dominguez, Vacondio &
Rogers 2019, Comput. Fluids 190:346-361), as DualSPHysics uses it.

    d rho_a / dt += delta h c0 sum_b psi_ab . grad_a W_ab V_b,
    psi_ab = 2 rho_ba^T r_ba / (|r_ab|^2 + eta^2),  r_ba = r_b - r_a,

so with grad_a W_ab = f r_ab: psi_ab . grad_a W_ab = -2 f rho_ba^T r^2 / (r^2 + eta^2) (f < 0:
a particle denser than its neighbours loses density). rho_ba^T = rho_b - rho_a (Molteni &
Colagrossi), or with ``hydrostatic`` (the default) rho_b - rho_a - rho_ba^H,
rho_ba^H = rho0 [(1 + rho0 g (y_a - y_b) / B)^(1/gamma) - 1] the difference a still column
has between the two heights (Fourtakas et al.): the plain term diffuses that too and pulls
the pressure off hydrostatic near walls and the free surface.

Between fluid (and inlet buffer) particles both ways. A wall particle takes the term from its
fluid neighbours and gives none back: its (DBC) density relaxes towards the fluid's, the
fluid's own density is untouched by walls. Two-way, the walls' density (the extrapolation,
or their DBC floor where that is higher, :mod:`sphillway.boundaries.mdbc`) diffused into the
lowest fluid row and held it 8.5 % above rho0 g (H - y) (still tank, dx 0.02 m, mDBC + delta).
Without the walls' share, DBC walls held their density by continuity alone, and the clamp
rho >= rho0 (:mod:`sphillway.boundaries.dynamic`) rectified their noise into a ratchet: in a
hydraulic jump at dx 0.01 m (Fr1 = 3, y1 = 0.08 m, t = 1.1 s) the bed's wall particles stood
at 1050-1070 kg/m^3 under 0.1-0.3 m of water (hydrostatic: 1001-1003); with it 1003-1013.
The term acts at every step, like a continuous Shepard
filter: DualSPHysics runs no Shepard filter with it; here the two are separate keys
(``shepard_every = 0`` to drop the filter, as the validation does for "DBC + delta").
"""
from __future__ import annotations

from dataclasses import dataclass

from numba import njit

from .eos import GAMMA


@dataclass(frozen=True)
class DensityDiffusion:
    """delta (Molteni & Colagrossi's coefficient, 0.1) and whether the hydrostatic part is
    subtracted (Fourtakas et al. 2019)."""

    delta: float = 0.1
    hydrostatic: bool = True


# (1 + x)^(1/7) - 1 by its series to x^4: x = rho0 g dy / B <= 7 g 2h / c0^2, under 1e-2 for any
# c0 >= 10 sqrt(g H) with h < H / 20, so the x^5 term left out is below 2e-9 of the first; a
# pow() in each pair evaluation nearly doubled the cost of a step
K1, K2, K3, K4 = 1.0 / GAMMA, -3.0 / 49.0, 13.0 / 343.0, -65.0 / 2401.0
assert GAMMA == 7.0  # the coefficients above are those of the exponent 1/7


@njit(cache=True, fastmath=True, inline="always")
def diffusion_weight(f, r2, eta2):
    """-2 f r^2 / (r^2 + eta^2): the part of psi_ab . grad_a W_ab that a and b share."""
    return -2.0 * f * r2 / (r2 + eta2)


@njit(cache=True, fastmath=True, inline="always")
def diffusion_difference(rho_a, rho_b, dy, rho0, b, gravity, hydrostatic):
    """rho_ba^T (kg/m^3), dy = y_a - y_b; for b: rho_a, rho_b swapped and -dy. Only their
    difference counts: the CPU pass gives rho - rho0 (exact in its float32 variant, where
    rho ~ 1000 kg/m^3 would keep 6e-5 kg/m^3 of the ~0.1 kg/m^3 between neighbours)."""
    drho = rho_b - rho_a
    if hydrostatic:
        x = rho0 * gravity * dy / b
        drho -= rho0 * x * (K1 + x * (K2 + x * (K3 + x * K4)))
    return drho


@njit(cache=True, fastmath=True, inline="always")
def diffusion_pair(f, r2, eta2, rho_a, rho_b, dy, rho0, b, gravity, hydrostatic):
    """psi_ab . grad_a W_ab (kg/m^3 per m^2 of b's volume, without delta h c0), dy = y_a - y_b:
    the weight times the difference. A loop that adds to both particles of a pair takes the
    weight once and a difference for each side."""
    return diffusion_weight(f, r2, eta2) * diffusion_difference(rho_a, rho_b, dy, rho0, b, gravity, hydrostatic)
