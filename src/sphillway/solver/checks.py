"""Instability checks run after every step: NaN, particles through walls, a fluid state no
weakly compressible water has (density far from rho0, faster than sound), dt collapse.

Each failure raises :class:`InstabilityError` carrying the simulated time, the particle
(original number ``pid``), its position and what went wrong; the simulation then writes the
last good state before stopping.
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from ..core.state import FLUID

BAD_WHAT = {1: "non-finite state (NaN/inf)", 2: "fluid particle escaped through a wall",
            3: "fluid density outside 0.5-1.5 rho0", 4: "fluid faster than the sound speed c0"}

#: the fluid densities (in rho0) a weakly compressible run can hold. By Tait's equation
#: (gamma 7) 1.5 rho0 is p = 16 B = 2.3 rho0 c0^2, the acoustic pressure rho0 c0 du of an
#: impact at 2.3 times the sound speed, and 0.5 rho0 is p = -B, a tension of 1.4 MPa at
#: c0 = 10 sqrt(2 g 1 m) where water's own clusters sit at -0.3 B (docs/validation). Outside
#: them, and faster than c0, the state is already broken: measured on Zhou et al.'s dam break
#: at dx 0.01 m with the presets' scheme, a particle at rho -34 kg/m^3 and 56 m/s (c0 34 m/s)
#: ran on for steps until the time step collapsed, and the "last good" state held fluid at
#: -775 and 4688 kg/m^3 and 1352 m/s.
DENSITY_BOUNDS = (0.5, 1.5)

#: a fluid particle under the floor profile farther than this many dx from it has escaped:
#: the wall's two layers lie dx/2 and dx behind the wall line, so this is half a spacing
#: behind the back layer, where no wall particle pushes it back. (At 1 dx a particle still
#: sits among the wall particles: measured on the inlet-fed Meireles-Matos case at dx 0.01,
#: a slow particle in tension reached 1.0 dx at the weir's upstream corner and stayed there.)
ESCAPE_DEPTH = 1.5


class InstabilityError(RuntimeError):
    def __init__(self, what: str, t: float, pid: int = -1, x: float = math.nan, y: float = math.nan,
                 rank: int | None = None):
        """``rank``: the MPI rank that found it (runs on several ranks)."""
        self.what, self.t, self.pid, self.x, self.y, self.rank = what, t, pid, x, y, rank
        where = f" particle {pid} at (x={x:.4g} m, y={y:.4g} m)" if pid >= 0 else ""
        on = f" (MPI rank {rank})" if rank is not None else ""
        super().__init__(f"{what} at t = {t:.6g} s{where}{on}")

    def __reduce__(self):  # pickled between MPI ranks
        return InstabilityError, (self.what, self.t, self.pid, self.x, self.y, self.rank)

    def on_rank(self, rank: int) -> "InstabilityError":
        return InstabilityError(self.what, self.t, self.pid, self.x, self.y, rank)

    def as_dict(self) -> dict:
        return {"what": self.what, "t": self.t, "pid": self.pid, "x": self.x, "y": self.y} | (
            {"rank": self.rank} if self.rank is not None else {})


@njit(cache=True, inline="always")
def distance_to_polyline(px, py, sx, sy):
    best = 1e300
    for k in range(sx.shape[0] - 1):
        ex = sx[k + 1] - sx[k]
        ey = sy[k + 1] - sy[k]
        ll = ex * ex + ey * ey
        s = 0.0 if ll == 0.0 else min(1.0, max(0.0, ((px - sx[k]) * ex + (py - sy[k]) * ey) / ll))
        dx = px - sx[k] - s * ex
        dy = py - sy[k] - s * ey
        best = min(best, dx * dx + dy * dy)
    return math.sqrt(best)


def floor_table(xs: np.ndarray, ys: np.ndarray, bin_width: float):
    """(x0, 1/bin, lowest floor height in each bin) of the profile (xs, ys): a particle above
    its bin's lowest height cannot be under the floor, so only the few below it need the
    exact test. Without a profile: one bin at -inf (nothing is under it)."""
    if xs.size < 2:
        return 0.0, 0.0, np.full(1, -np.inf)
    nb = int(np.ceil((xs[-1] - xs[0]) / bin_width)) + 1
    fine = np.linspace(xs[0], xs[0] + nb * bin_width, nb * 16 + 1)
    lowest = np.interp(fine, xs, ys)
    table = np.minimum(lowest[:-1].reshape(nb, 16).min(axis=1), lowest[16::16])
    return float(xs[0]), 1.0 / bin_width, table


def floor_lookup(boundaries, dx: float) -> tuple:
    """What :func:`check_state` and the backends need of the floor profile of ``boundaries``
    (:class:`~sphillway.boundaries.bounds.Boundaries`): (xs, ys, table of :func:`floor_table`
    at dx/4 bins); without a floor, one point and a table nothing is below (no empty arrays
    for compiled code)."""
    xs, ys = boundaries.floor_profile()
    table = floor_table(xs, ys, 0.25 * dx)
    if xs.size == 0:
        xs, ys = np.zeros(1), np.zeros(1)
    return xs, ys, table


@njit(cache=True, inline="always")
def floor_height(px, xs, ys):
    """Linear interpolation of the floor profile (xs strictly increasing) at px, clamped to
    the end heights: the same as np.interp, as a scalar function for both backends."""
    n = xs.shape[0]
    if px <= xs[0]:
        return ys[0]
    if px >= xs[n - 1]:
        return ys[n - 1]
    lo = 0
    hi = n - 1
    while hi - lo > 1:  # xs[lo] <= px < xs[hi]
        mid = (lo + hi) // 2
        if xs[mid] <= px:
            lo = mid
        else:
            hi = mid
    return ys[lo] + (ys[hi] - ys[lo]) / (xs[hi] - xs[lo]) * (px - xs[lo])


def state_limits(eos) -> tuple[float, float, float]:
    """(lowest, highest fluid density, the square of the highest speed) a good state holds:
    :data:`DENSITY_BOUNDS` times rho0, and c0."""
    return DENSITY_BOUNDS[0] * eos.rho0, DENSITY_BOUNDS[1] * eos.rho0, eos.c0 * eos.c0


@njit(cache=True, inline="always")
def bad_code(x, y, u, v, rho, is_fluid, xmin, xmax, ymin, ymax, floor_x, floor_y, x0, inv_bin,
             lowest, depth, rho_lo, rho_hi, speed2_max):
    """0 for a good particle, 1 = not finite, 2 = fluid outside the domain box, or under the
    floor profile and more than ``depth`` from it (inside the solid, through a wall), 3 =
    fluid density outside [rho_lo, rho_hi], 4 = fluid with u^2 + v^2 > ``speed2_max``
    (:func:`state_limits`)."""
    if not math.isfinite(x + y + u + v + rho):
        return 1
    if not is_fluid:
        return 0
    if not (xmin <= x <= xmax and ymin <= y <= ymax):
        return 2
    b = min(max(int((x - x0) * inv_bin), 0), lowest.shape[0] - 1)
    if y < lowest[b] and y < floor_height(x, floor_x, floor_y):
        if distance_to_polyline(x, y, floor_x, floor_y) > depth:
            return 2
    if not rho_lo <= rho <= rho_hi:
        return 3
    if u * u + v * v > speed2_max:
        return 4
    return 0


@njit(parallel=True, cache=True)
def first_bad(x, y, u, v, rho, kind, xmin, xmax, ymin, ymax, floor_x, floor_y, x0, inv_bin, lowest,
              depth, rho_lo, rho_hi, speed2_max):
    """Return (index, code) of the first bad particle (:func:`bad_code`), or (-1, 0)."""
    n = x.shape[0]
    bad = n
    for i in prange(n):
        if bad_code(x[i], y[i], u[i], v[i], rho[i], kind[i] == FLUID, xmin, xmax, ymin, ymax,
                    floor_x, floor_y, x0, inv_bin, lowest, depth, rho_lo, rho_hi, speed2_max) != 0:
            bad = min(bad, i)
    if bad == n:
        return -1, 0
    return bad, bad_code(x[bad], y[bad], u[bad], v[bad], rho[bad], kind[bad] == FLUID, xmin, xmax,
                         ymin, ymax, floor_x, floor_y, x0, inv_bin, lowest, depth, rho_lo, rho_hi, speed2_max)


def check_state(p, domain, floor, dx: float, t: float, limits: tuple[float, float, float]) -> None:
    """Raise :class:`InstabilityError` if any particle is not finite, has left the domain
    box, lies under the floor profile ``floor`` (:func:`floor_lookup`) more than
    ``ESCAPE_DEPTH`` dx from it, or is fluid outside ``limits`` (:func:`state_limits`)."""
    fx, fy, (x0, inv_bin, lowest) = floor
    i, code = first_bad(p.x, p.y, p.u, p.v, p.rho, p.kind, domain.xmin, domain.xmax,
                        domain.ymin, domain.ymax, fx, fy, x0, inv_bin, lowest, ESCAPE_DEPTH * dx, *limits)
    if i < 0:
        return
    raise InstabilityError(BAD_WHAT[code], t, int(p.pid[i]), float(p.x[i]), float(p.y[i]))
