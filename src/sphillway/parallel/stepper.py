"""The CPU backend on one MPI rank: its slab's particles plus a halo, one exchange a step
(:mod:`.decomposition`, docs/mpi.md). Work in progress (issue 15): the step and its
agreement with one rank are in place; the inlet, the gathered outputs and the CLI are not.
"""
from __future__ import annotations

import numpy as np

from ..checks import InstabilityError, check_state, floor_lookup
from ..integrators import PredictorCorrector
from ..model import Model
from ..neighbours import SKIN
from ..state import Particles
from ..timestep import stable_dt
from .decomposition import halo_for, migrants, needs_rebalance, owner, slab_bounds


def subset(p: Particles, idx) -> Particles:
    """The particles at ``idx`` (a copy, pids kept)."""
    return Particles(**{k: np.ascontiguousarray(a[idx]) for k, a in p.arrays().items()})


def join(parts: list[Particles]) -> Particles:
    """The particles of ``parts`` in order, pids kept."""
    parts = [q for q in parts if q is not None and q.n]
    return Particles(**{k: np.ascontiguousarray(np.concatenate([getattr(q, k) for q in parts]))
                        for k in parts[0].arrays()})


class RankStepper:
    """Steps the particles of this rank's slab. Every rank is given the whole initial state
    (each builds the same case) and keeps its slab's part; ``step`` has the CPU stepper's
    signature and returns the global next dt and outflow."""

    name = "cpu"

    def __init__(self, particles: Particles, scheme, eos, dx: float, boundaries, comm):
        if boundaries.inlet is not None or boundaries.period_y is not None:
            raise NotImplementedError("an inlet or a periodic case on several ranks: not yet (issue 15)")
        self.comm, self.rank, self.size = comm, comm.Get_rank(), comm.Get_size()
        self.scheme, self.eos, self.dx, self.bounds_of = scheme, eos, dx, boundaries
        self.h = scheme.smoothing_length(dx)
        # one exchange a step: the owned particles' corrector needs the inner halo's half step
        # (one list radius), which needs its neighbours' start (two), and on a Shepard step
        # their filtered densities need theirs (three)
        radii = 3.0 if scheme.shepard is not None else 2.0
        self.halo_width = radii * 2.0 * self.h * (1.0 + SKIN)
        self.bounds = slab_bounds(particles.x, self.size, self.h)
        self.own = subset(particles, np.nonzero(owner(particles.x, self.bounds) == self.rank)[0])
        self.model = Model(self.own, scheme, eos, dx, boundaries.motions)
        self.integrator = PredictorCorrector()
        self._floor = floor_lookup(boundaries, dx)
        self.device = f"CPU, {self.size} MPI ranks"

    @property
    def count(self) -> int:
        return self.comm.allreduce(self.own.n)

    @property
    def particles(self) -> Particles:
        """All ranks' particles in pid order on every rank (a collective call)."""
        parts = self.comm.allgather(self.own)
        p = join(parts)
        p.permute(np.argsort(p.pid, kind="stable"))
        return p

    def _exchange(self, send: dict[int, Particles]) -> list[Particles]:
        """Send ``send[r]`` to each rank r (absent: nothing), receive one part from each."""
        out = self.comm.alltoall([send.get(r) for r in range(self.size)])
        return [q for q in out if q is not None and q.n]

    def step(self, step: int, t: float, dt: float, t_new: float, dt_floor: float) -> tuple[float, int, float]:
        own = self.own
        halo = self._exchange({r: subset(own, idx) for r, idx in halo_for(own.x, self.rank, self.bounds,
                                                                          self.halo_width).items()})
        owned_pids = own.pid.copy()
        self.model.particles = join([own] + halo) if halo else own
        m = self.model
        m.prepare_step(step)
        r = self.integrator.step(m, t, dt)
        p = m.particles
        mine = np.isin(p.pid, owned_pids)
        local_dt = stable_dt(r.ax[mine], r.ay[mine], r.signal[mine], p.kind[mine], m.h, self.eos.c0, self.scheme.cfl) \
            if mine.any() else 1e30
        dt_next = self.comm.allreduce(local_dt, op=_min())
        own = subset(p, np.nonzero(mine)[0])
        b = self.bounds_of
        count, mass = (0, 0.0) if b.outlet is None else b.outlet.remove(own)
        error = None
        try:
            check_state(own, b.domain, self._floor, self.dx, t_new)
        except InstabilityError as e:
            error = e
        errors = [e for e in self.comm.allgather(error) if e is not None]
        if errors:
            raise errors[0]
        if dt_next < dt_floor:
            raise InstabilityError(f"time step collapsed to {dt_next:.3g} s (floor {dt_floor:.3g} s)", t_new, -1,
                                   float("nan"), float("nan"))
        # migration, and new bounds when the load has drifted
        counts = self.comm.allgather(own.n)
        if needs_rebalance(counts):
            self.bounds = slab_bounds(np.concatenate(self.comm.allgather(own.x)), self.size, self.h)
        leaving = migrants(own.x, self.rank, self.bounds)
        arrived = self._exchange({r: subset(own, idx) for r, idx in leaving.items()})
        stay = np.ones(own.n, bool)
        for idx in leaving.values():
            stay[idx] = False
        self.own = join([subset(own, np.nonzero(stay)[0])] + arrived)
        self.model.particles = self.own
        return dt_next, self.comm.allreduce(count), self.comm.allreduce(mass)

    def last_good(self) -> Particles:
        """The state at the start of the failed step, all ranks' owned particles (collective)."""
        local = self.integrator.last_good(self.model)
        mine = subset(local, np.nonzero(np.isin(local.pid, self.own.pid))[0])
        p = join(self.comm.allgather(mine))
        p.permute(np.argsort(p.pid, kind="stable"))
        return p


def _min():
    from mpi4py import MPI
    return MPI.MIN
