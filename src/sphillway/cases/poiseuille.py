"""Plane Poiseuille flow started from rest: a verification case for the viscous term and the
no-slip walls (Morris, Fox & Zhu 1997, J. Comput. Phys. 136:214-226, their test 2).

Water between two vertical plates ``WIDTH`` apart (wall surfaces at x = 0 and x = W, each a
staggered double layer of dynamic boundary particles dx/2 and dx behind it), periodic in y
over ``PERIOD``, driven down by gravity G. Laminar viscosity only (no artificial viscosity,
no SPS: the closed form knows one viscosity), G and NU chosen for a slow laminar flow:

    u_max = G W^2 / (8 NU) = 0.05 m/s,  Re = u_max W / NU = 2.5,  W^2 / (pi^2 NU) = 0.25 s

c0 defaults to 20 u_max, raised where needed (fine dx) so that the acoustic time step also
keeps the explicit viscous limit dt <= 0.125 h^2 / NU (checked: the time step of DESIGN §1
has no viscous term). The series records the error of the velocity profile
against :func:`sphillway.core.reference.poiseuille_start_up`.
"""
from __future__ import annotations

import numpy as np

from ..geometry import wall_ghosts
from ..physics.eos import TaitEOS
from ..physics.viscosity import LaminarViscosity
from ..core.reference import poiseuille_start_up
from ..solver.scheme import Scheme
from ..core.state import FLUID, WALL, Particles
from .case import Box, Case, CaseError, check_resolution, check_t_end
from .params import check_params, common

WIDTH = 0.05      # m between the wall surfaces
PERIOD = 0.05     # m, the periodic length along the plates
NU = 1e-3         # m^2/s
G = 0.16          # m/s^2, the driving body force (gravity of this case's scheme)
U_MAX = G * WIDTH ** 2 / (8.0 * NU)
ALPHA = 0.0       # no artificial viscosity
PARAMETERS = common(dx=WIDTH / 20, t_end=1.5)


def own_scheme() -> Scheme:
    """The case's own scheme: laminar viscosity NU only, gravity G, no kernel correction. (The
    step here is the viscous limit's whatever the CFL, c0 following it, below; ab3, stable on
    the real axis only to z = -0.545, Euler's -2, broke at CFL 0.4 with both limits near at
    once and holds at its default 0.3: BENCHMARKS.md.)"""
    return Scheme(laminar=LaminarViscosity(nu0=NU), sps=None, artificial=None, correction=None, gravity=G)


def velocity_error(p, case, t: float) -> dict:
    """The fluid velocity along the plates against the closed form at the same time:
    l2_error = sqrt(mean (v + u_exact)^2) / u_max (v is negative: the flow goes down),
    and the centreline speed (mean of the particles within dx of x = W/2)."""
    fluid = p.kind == FLUID
    x, v = p.x[fluid], p.v[fluid]
    exact = poiseuille_start_up(x, t, WIDTH, G, NU)
    centre = np.abs(x - 0.5 * WIDTH) < case.dx
    return {"l2_error": float(np.sqrt(np.mean((-v - exact) ** 2)) / U_MAX),
            "centre_speed": float(-v[centre].mean()), "centre_speed_exact": float(exact[centre].mean())}


def build(dx: float = WIDTH / 20, t_end: float = 1.5, scheme: Scheme | None = None,
          c0: float | None = None) -> Case:
    """dx (m; at least 10 across the channel), t_end (s), c0 (m/s, default 20 u_max)."""
    check_params(PARAMETERS, {"dx": dx, "t_end": t_end, "c0": c0}, "poiseuille")
    check_resolution(dx, WIDTH, "channel width")
    check_t_end(t_end)
    n_across, n_along = int(round(WIDTH / dx)), int(round(PERIOD / dx))
    if abs(n_across * dx - WIDTH) > 1e-9 * WIDTH or abs(n_along * dx - PERIOD) > 1e-9 * PERIOD:
        raise CaseError(f"dx = {dx:g} m: must divide the width {WIDTH:g} m and the period {PERIOD:g} m "
                        f"(e.g. {WIDTH / 10:g}, {WIDTH / 20:g}, {WIDTH / 40:g})")
    scheme = scheme or own_scheme()
    h = scheme.smoothing_length(dx)
    c0_viscous = scheme.cfl * scheme.laminar.nu0 / (0.125 * h) if scheme.laminar is not None else 0.0
    eos = TaitEOS(c0=c0 or max(20.0 * U_MAX, 1.5 * c0_viscous))
    if scheme.laminar is not None and scheme.cfl * h / eos.c0 > 0.125 * h * h / scheme.laminar.nu0:
        raise CaseError(f"c0 = {eos.c0:g} m/s: the acoustic dt {scheme.cfl * h / eos.c0:.3g} s exceeds the viscous "
                        f"limit 0.125 h^2 / nu = {0.125 * h * h / scheme.laminar.nu0:.3g} s; allowed c0 >= "
                        f"{c0_viscous:.3g} m/s")
    ys = (np.arange(n_along) + 0.5) * dx
    fx, fy = np.meshgrid((np.arange(n_across) + 0.5) * dx, ys)
    if scheme.wall_layers is None:  # the staggered double layer of DBC, or mDBC's layers on the lattice
        walls = [(-0.5 * dx, ys), (-dx, ys - 0.5 * dx), (WIDTH + 0.5 * dx, ys), (WIDTH + dx, ys - 0.5 * dx)]
    else:
        walls = [(x, ys) for k in range(scheme.wall_layers) for x in (-(k + 0.5) * dx, WIDTH + (k + 0.5) * dx)]
    wx = np.concatenate([np.full(n_along, x) for x, _ in walls])
    wy = np.concatenate([y % PERIOD for _, y in walls])
    x, y = np.concatenate([fx.ravel(), wx]), np.concatenate([fy.ravel(), wy])
    kind = np.concatenate([np.full(fx.size, FLUID), np.full(wx.size, WALL)])
    rho = np.full(x.size, eos.rho0)
    plates = [[(0.0, PERIOD + dx), (0.0, -dx)], [(WIDTH, -dx), (WIDTH, PERIOD + dx)]]  # the fluid on their left
    ghost = wall_ghosts(x, y, kind == WALL, plates)
    parameters = {"width_m": WIDTH, "period_m": PERIOD, "nu_m2_per_s": NU, "g_m_per_s2": G,
                  "u_max_m_per_s": U_MAX}
    return Case(name="poiseuille",
                description="plane Poiseuille flow from rest between plates 0.05 m apart, periodic along them "
                            "(Morris et al. 1997)",
                particles=Particles.create(x, y, rho, rho * dx * dx, kind, ghost=ghost), dx=dx, eos=eos, scheme=scheme,
                domain=Box(-2 * dx, WIDTH + 2 * dx, -1.0, 1.0), t_end=t_end, snapshot_interval=0.25,
                series_interval=0.05, series=velocity_error, period_y=(0.0, PERIOD), parameters=parameters)
