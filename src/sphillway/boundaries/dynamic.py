"""Dynamic boundary particles (Dalrymple & Knio 2001; Crespo et al. 2007).

Wall particles carry density by the continuity equation and pressure by the EOS, so a
fluid particle approaching a wall compresses the wall particles and is pushed back by
their pressure. They do not obey momentum: they are fixed or follow a prescribed motion.
Their density is clamped to >= rho0 (as SPHysics does) so that a wall never pulls fluid.
"""
from numba import njit


@njit(cache=True, inline="always")
def wall_density(rho_new, rho0):
    """rho = max(rho_new, rho0): the SPHysics clamp on wall particles."""
    return rho_new if rho_new > rho0 else rho0
