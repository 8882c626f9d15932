"""The CPU backend: numba-parallel loops over a half neighbour list (the default).

One time step: cell list and neighbour list (particles reordered by cell), the Shepard
filter on its steps, the predictor-corrector (:mod:`sphillway.integrators`), the next dt
from the corrector's rates, the inlet's buffer update, outflow removal, and the instability
checks.
"""
from __future__ import annotations

import numba

from ..boundaries.bounds import Boundaries
from ..checks import InstabilityError, check_state, floor_lookup
from ..integrators import PredictorCorrector
from ..model import Model
from ..physics.eos import TaitEOS
from ..scheme import Scheme
from ..neighbours import wrap_periodic
from ..state import Particles
from ..timestep import limiting_particle, stable_dt


class CpuStepper:
    """Advances particles on the CPU; :attr:`particles` is the live state."""

    name = "cpu"
    device = f"CPU, numba {numba.__version__}"

    def __init__(self, particles: Particles, scheme: Scheme, eos: TaitEOS, dx: float, boundaries: Boundaries):
        self.scheme, self.eos, self.dx, self.bounds = scheme, eos, dx, boundaries
        self.model = Model(particles, scheme, eos, dx, boundaries.motions, boundaries.period_y)
        self.integrator = PredictorCorrector()
        self._floor = floor_lookup(boundaries, dx)

    @property
    def particles(self) -> Particles:
        return self.model.particles

    @property
    def count(self) -> int:
        """Particles now (no copy)."""
        return self.model.particles.n

    @property
    def h(self) -> float:
        return self.model.h

    def step(self, step: int, t: float, dt: float, t_new: float, dt_floor: float) -> tuple[float, int, float]:
        """Advance from t to t + dt; return (next dt, fluid particles removed at the outlet,
        their mass in kg/m). Raises :class:`InstabilityError` at ``t_new``."""
        m = self.model
        m.prepare_step(step)
        r = self.integrator.step(m, t, dt)
        # the next dt from this step's rates, before the outlet removes particles (the rate
        # arrays are aligned with the particles as they were integrated)
        args = (r.ax, r.ay, r.signal, m.particles.kind, m.h, self.eos.c0, self.scheme.cfl)
        dt_next = stable_dt(*args)
        if dt_next < dt_floor:
            _, where = limiting_particle(*args)
            p = m.particles
            raise InstabilityError(f"time step collapsed to {dt_next:.3g} s (floor {dt_floor:.3g} s)",
                                   t_new, int(p.pid[where]), float(p.x[where]), float(p.y[where]))
        b = self.bounds
        if b.inlet is not None:
            b.inlet.update(m.particles, t_new, dt)
        count, mass = (0, 0.0) if b.outlet is None else b.outlet.remove(m.particles)
        if b.period_y is not None:
            wrap_periodic(m.particles.y, *b.period_y)
        check_state(m.particles, b.domain, self._floor, self.dx, t_new)
        return dt_next, count, mass

    def last_good(self) -> Particles:
        """The state at the start of the step in progress."""
        return self.integrator.last_good(self.model)
