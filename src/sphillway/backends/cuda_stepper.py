"""The CUDA backend: the whole time step on one NVIDIA GPU (numba-cuda).

Per step, all on the device (kernels in :mod:`sphillway.backends.cuda_kernels`): the cell
sort (7 small kernels: keys, a 3-kernel scan, place, per-cell order, gather), the Shepard
filter on its steps, with mDBC the wall densities, the predictor and the corrector (one kernel each: interactions,
update, and in the corrector dt, outflow marking and the instability checks; with ``integrator = "pec"`` the
predictor steps with the rates the last corrector kept, without interactions; with ``"ab3"`` one stage
a step, at the step's start). The host then reads a 4-number status (dt, particles removed and
their mass, first bad particle; with an inlet 14: its level, probe time, next id and ledger too)
and, when there are moving walls, sends their velocities (one 4 x groups array). Nothing
else crosses the bus unless an output or a checkpoint asks for :attr:`particles`, or a gauge
for the rows it reads (:meth:`CudaStepper.view`).

Outflow: fluid the corrector finds in the outlet is flagged and dropped by the next cell
sort; :attr:`particles` leaves it out already.

Inlet (:mod:`sphillway.boundaries.inlet`): its buffer particles take the pair terms as fluid
and move with their imposed velocity on the device, as on the CPU; the inlet's own update
(conversion, back-flow, level, new columns, buffer density) runs on the device too, after the
corrector (:mod:`sphillway.backends.cuda_inlet`), its scalars in the same status block, so an
inlet step copies that block and nothing else. The blocks keep room for one update's new
particles (every lattice point of the buffer) and grow by doubling when the count nears it.
"""
from __future__ import annotations

import logging
import math

import numpy as np

from ..boundaries.motion import group_velocities
from ..boundaries.bounds import Box, Boundaries
from ..solver.integrators import INTEGRATORS, StepSizes
from ..solver.checks import BAD_WHAT, ESCAPE_DEPTH, InstabilityError, bad_code, floor_lookup, state_limits
from ..physics.kernels import SUPPORT
from ..physics.neighbours import SKIN
from ..physics.eos import TaitEOS
from ..solver.scheme import Scheme
from ..core.state import FLUID, ParticleView, Particles
from ..solver.timestep import viscous_dt
from . import BackendError, cuda_kernels as K
from .cuda_device import device_name, require_cuda
from .cuda_inlet import STATUS_SIZE as INLET_STATUS_SIZE, DeviceInlet

log = logging.getLogger(__name__)
DEVICE_FIELDS = Particles.FLOAT_FIELDS + Particles.RATE_FIELDS + Particles.EARLIER_RATE_FIELDS  # the float rows


class CellGrid:
    """A fixed grid of square cells of side ``cell`` (m) over the case's domain box and the
    initial particles (where the box is open, the particles' extent and, above them, their
    height again). Particles beyond it are clamped into its edge cells, which keeps every
    pair closer than a cell in neighbouring cells."""

    def __init__(self, p: Particles, box: Box, cell: float):
        finite = lambda v, open_side: v if math.isfinite(v) else open_side
        xlo, xhi, ylo, yhi = float(p.x.min()), float(p.x.max()), float(p.y.min()), float(p.y.max())
        left = min(finite(box.xmin, xlo), xlo)
        right = max(finite(box.xmax, xhi + 10 * cell), xhi)
        bottom = min(finite(box.ymin, ylo), ylo)
        top = max(finite(box.ymax, yhi + max(yhi - ylo, 10 * cell)), yhi)
        self.cell = cell
        self.inv = 1.0 / cell
        self.x0 = left - cell
        self.y0 = bottom - cell
        self.ncx = int((right + cell - self.x0) * self.inv) + 1
        self.ncy = int((top + cell - self.y0) * self.inv) + 1
        self.ncells = self.ncx * self.ncy

    def args(self):
        return self.x0, self.y0, self.inv, self.ncx, self.ncy


class CudaStepper:
    """Advances particles on the GPU; see the module docstring."""

    name = "cuda"

    def __init__(self, particles: Particles, scheme: Scheme, eos: TaitEOS, dx: float, boundaries: Boundaries):
        self.cuda = require_cuda()
        self.device = device_name()
        self.scheme, self.eos, self.dx, self.bounds = scheme, eos, dx, boundaries
        self.h = scheme.smoothing_length(dx)
        self.dt_viscous = viscous_dt(scheme, self.h, eos.c0, INTEGRATORS[scheme.integrator].real_axis_bound)
        self.radius = 2.0 * self.h * (1.0 + SKIN)
        self.grid = CellGrid(particles, boundaries.domain, self.radius)
        self._sort = K.sort_kernels()
        self._shepard = K.shepard_kernel(scheme.kernel) if scheme.shepard is not None else None
        terms = (scheme.kernel, scheme.laminar, scheme.sps, scheme.artificial, scheme.xsph, scheme.correction,
                 scheme.diffusion)
        self._particle_terms = K.particle_terms_kernel()
        mdbc = scheme.boundary == "mdbc"
        self._mdbc = K.mdbc_kernel(scheme.kernel, scheme.mdbc_slip, scheme.mdbc_floor) if mdbc else None
        self._pec = scheme.integrator == "pec"
        self._ab3 = scheme.integrator == "ab3"
        self._steps = StepSizes()  # ab3's step sizes
        slip = scheme.wall_slip == "free-slip"
        single = scheme.pair_precision == "float32"  # the pair arithmetic's float (cuda_kernels.stage_kernel)
        self._predictor = K.stage_kernel(*terms, False, mdbc, free_slip=slip, single=single)
        self._corrector = K.stage_kernel(*terms, True, mdbc, self._pec, self._ab3, scheme.shifting, slip, single)
        self._kept_predictor = K.kept_predictor_kernel() if self._pec else None
        self._status_reset = K.status_reset_kernel() if self._ab3 else None
        dev = self.cuda.to_device
        box = boundaries.domain
        self._box = (box.xmin, box.xmax, box.ymin, box.ymax)
        o = boundaries.outlet
        self._outlet = (math.inf, -math.inf, math.inf, -math.inf) if o is None else (o.xmin, o.xmax, o.ymin, o.ymax)
        self._floor = xs, ys, (x0, inv_bin, lowest) = floor_lookup(boundaries, dx)
        self._floor_dev = (dev(np.ascontiguousarray(xs)), dev(np.ascontiguousarray(ys)), x0, inv_bin,
                           dev(np.ascontiguousarray(lowest)), ESCAPE_DEPTH * dx)
        self._limits = state_limits(eos)
        self._motion_host = np.zeros((4, max(1, len(boundaries.motions))))
        self._motion = dev(self._motion_host)
        self._status = dev(np.zeros(K.STATUS_SIZE if boundaries.inlet is None else INLET_STATUS_SIZE))
        self._inlet = None if boundaries.inlet is None else DeviceInlet(boundaries.inlet, self.cuda, self._status)
        self._room = 0 if self._inlet is None else self._inlet.most_added  # free columns an inlet update may fill
        m = self.grid.ncells + 1  # the grid's cells and the cell of removed particles
        self._counts = dev(np.zeros(m, np.int32))
        self._wet = dev(np.zeros(m, np.int32))  # the number of the last sort that found fluid in the cell
        self._sorts = 0
        self._start = dev(np.zeros(m + 1, np.int32))
        self._block_sums = dev(np.zeros(K.blocks(m, K.SCAN_BLOCK), np.int32))
        self._removed = 0
        self._fastest = K.fastest_kernels()
        self._fastest_blocks = dev(np.zeros((3, 1)))
        self._fastest_out = dev(np.zeros(K.FASTEST))
        self.particles = particles
        log.info("cuda backend on %s: %d x %d cells of %.4g m", self.device, self.grid.ncx,
                 self.grid.ncy, self.radius)

    # ----------------------------------------------------------------- host <-> device
    @property
    def particles(self) -> Particles:
        """The state after the last step (removed particles left out), copied from the GPU
        once per step at most (with an inlet, its rows too)."""
        if self._host is None:
            F, ints = _download(self.F2, self.n), _download(self.I, self.n)
            keep = ints[K.GONE] == 0
            self._host = _particles(F[:, keep], ints[:, keep])
            if self._inlet is not None:
                self._inlet.pull()
        return self._host

    def view(self, fields: tuple[str, ...]) -> Particles | ParticleView:
        """The float ``fields`` (names of :attr:`Particles.FLOAT_FIELDS`) with kind and pid of
        the state after the last step, removed particles left out: only those rows copied from
        the GPU (the whole state where it was copied already this step)."""
        if self._host is not None:
            return self._host
        ints = _download(self.I, self.n)
        keep = ints[K.GONE] == 0
        rows = {k: self.F2[DEVICE_FIELDS.index(k), :self.n].copy_to_host()[keep] for k in fields}
        return ParticleView(kind=ints[K.KIND][keep].astype(np.int8), pid=ints[K.PID][keep].astype(np.int64), **rows)

    @particles.setter
    def particles(self, p: Particles) -> None:
        """Upload a particle state (the next step starts from it; with an inlet, the host
        inlet's state too, before that step's update)."""
        self._make_room(p.n)
        F = np.zeros((K.FLOAT_ROWS, self._capacity))  # the whole block: one copy, the free columns zero
        F[:, :p.n] = [getattr(p, k) for k in DEVICE_FIELDS]
        ints = np.zeros((K.INT_ROWS, self._capacity), np.int32)
        ints[K.KIND, :p.n], ints[K.GROUP, :p.n], ints[K.PID, :p.n] = p.kind, p.group, p.pid
        self.F2.copy_to_device(F)
        self.I.copy_to_device(ints)
        if self._inlet is not None:
            self._inlet.pull()
            self._inlet.pending = True
        self.n = p.n
        self._removed = 0
        self._host = p
        self._rates_kept = bool(np.any(p.rate_ay))  # pec: rates to step the predictor with

    def _make_room(self, n: int, keep: int = 0) -> None:
        """Blocks for ``n`` particles and an inlet update's new ones: grown, to twice that with an
        inlet (an inlet case's count moves every step), when they are short; the state's first
        ``keep`` columns (F2, I) carried over on the device."""
        if n + self._room <= getattr(self, "_capacity", -1):
            return
        capacity = 2 * (n + self._room) if self._room else n
        c = self.cuda
        old_F2, old_I = (self.F2, self.I) if keep else (None, None)
        self._capacity = capacity
        self.F0, self.F1 = c.device_array((K.FLOAT_ROWS, capacity)), c.device_array((K.FLOAT_ROWS, capacity))
        self.F2 = c.device_array((K.FLOAT_ROWS, capacity))
        self.I, self.I_next = (c.device_array((K.INT_ROWS, capacity), np.int32) for _ in range(2))
        self._keys, self._rank, self._order = (c.device_array(capacity, np.int32) for _ in range(3))
        self._limit = c.device_array(capacity)
        self._terms = c.device_array((2, capacity))
        if keep:
            copy = K.copy_columns_kernel()
            copy[K.blocks(keep), K.BLOCK](keep, old_F2, self.F2, old_I, self.I)

    @property
    def count(self) -> int:
        """Particles after the last step, without copying the state from the GPU."""
        return self.n - self._removed

    def fastest_fluid(self) -> tuple[int, float, float, float, float]:
        """(fluid particles, the fastest one's speed in m/s, its x, y in m and density in
        kg/m^3) of the state after the last step, reduced on the device: one 5-number copy
        instead of the state (the flow watch's and the progress line's figures)."""
        block_fastest, fastest = self._fastest
        nb = K.blocks(self.n)
        if self._fastest_blocks.shape[1] < nb:
            self._fastest_blocks = self.cuda.device_array((3, 2 * nb))
        block_fastest[nb, K.BLOCK](self.n, self.F2, self.I, self._fastest_blocks)
        fastest[1, 1](nb, self._fastest_blocks, self.F2, self._fastest_out)
        count, speed, x, y, rho = self._fastest_out.copy_to_host()
        return int(count), float(speed), float(x), float(y), float(rho)

    def resume(self, dts: list[float]) -> None:
        """Continue a checkpointed run after the steps ``dts`` (ab3's step sizes; the rates pec
        and ab3 step with are the particles' own)."""
        self._steps.resume(dts)

    def last_good(self) -> Particles:
        """The state at the start of the step in progress."""
        return _particles(_download(self.F0, self.n), _download(self.I, self.n))

    # ----------------------------------------------------------------- the step
    def _cell_sort(self) -> None:
        """F2 (with removed particles flagged) -> F0 sorted by cell, removed ones dropped."""
        cell_keys, scan_blocks, scan_totals, add_offsets, place, sort_cells, gather = self._sort
        n, g = self.n, self.grid
        m = g.ncells + 1
        nb = K.blocks(m, K.SCAN_BLOCK)
        self._sorts += 1  # this sort's stamp of the cells holding fluid
        cell_keys[K.blocks(n), K.BLOCK](n, self.F2, self.I, *g.args(), self._keys, self._rank, self._counts,
                                        self._wet, self._sorts)
        scan_blocks[nb, K.SCAN_BLOCK](m, self._counts, self._start, self._block_sums)
        scan_totals[1, K.SCAN_BLOCK](nb, self._block_sums, m, self._start)
        add_offsets[nb, K.SCAN_BLOCK](m, self._block_sums, self._start, self._counts)
        place[K.blocks(n), K.BLOCK](n, self._keys, self._rank, self._start, self._order)
        sort_cells[K.blocks(g.ncells), K.BLOCK](g.ncells, self._start, self._order)
        self.n = n - self._removed
        gather[K.blocks(self.n), K.BLOCK](self.n, self._order, self.F2, self.F0, self.I, self.I_next)
        self.I, self.I_next = self.I_next, self.I
        self._removed = 0

    def _set_motion(self, t: float, dt: float) -> None:
        motions = self.bounds.motions
        if not motions:
            return
        self._motion_host[0], self._motion_host[1] = group_velocities(motions, t + 0.5 * dt)
        self._motion_host[2], self._motion_host[3] = group_velocities(motions, t + dt)
        self._motion.copy_to_device(self._motion_host)

    def step(self, step: int, t: float, dt: float, t_new: float, dt_floor: float) -> tuple[float, int, float]:
        """Advance from t to t + dt; return (next dt, fluid particles removed at the outlet,
        their mass in kg/m). Raises :class:`InstabilityError` at ``t_new``."""
        scheme, eos = self.scheme, self.eos
        self._host = None
        self._make_room(self.n, keep=self.n)  # an inlet's new particles need room
        self._set_motion(t, dt)  # the host-to-device copy first, then the launches queue behind it
        self._cell_sort()
        g = self.grid
        n, nb = self.n, K.blocks(self.n)
        r2max = (SUPPORT * self.h) ** 2  # the pair radius, the kernels' support (the cells are a skin wider)
        if self._shepard is not None and scheme.shepard.due(step):
            self._shepard[nb, K.BLOCK](n, self.F0, self.I, self._start, *g.args(), r2max, self.h, self.F1)
            self.F0, self.F1 = self.F1, self.F0
        common = (self.I, self._start, *g.args(), r2max, self._wet, self._sorts)
        physics = (self.h, self.dx, eos.c0, eos.rho0, eos.b, scheme.gravity, self._motion,
                   self._status, self._limit, self._box, self._outlet, *self._floor_dev, *self._limits)
        if self._mdbc is not None:
            self._mdbc[nb, K.BLOCK](n, self.F0, self.I, self._start, *g.args(), self.h, self.eos.rho0)
        if self._ab3:  # one stage: the rates at the step's start, AB3's update
            self._status_reset[1, 1](self._status)
            self._particle_terms[nb, K.BLOCK](n, self.F0, eos.rho0, eos.b, self._terms)
            self._corrector[nb, K.BLOCK](n, self.F0, self.F0, self._terms, self.F2, *common, *self._steps.weights(dt),
                                         dt, *physics)
            self._steps.taken(dt)
        else:
            if self._pec and self._rates_kept:
                self._kept_predictor[nb, K.BLOCK](n, self.F0, self.F1, self.I, 0.5 * dt, eos.rho0, self._motion,
                                                  self._status)
            else:
                self._particle_terms[nb, K.BLOCK](n, self.F0, eos.rho0, eos.b, self._terms)
                self._predictor[nb, K.BLOCK](n, self.F0, self.F0, self._terms, self.F1, *common, 0.5 * dt, 0.0, 0.0,
                                             dt, *physics)
            self._particle_terms[nb, K.BLOCK](n, self.F1, eos.rho0, eos.b, self._terms)
            self._corrector[nb, K.BLOCK](n, self.F0, self.F1, self._terms, self.F2, *common, dt, 0.0, 0.0, dt,
                                         *physics)
        self._rates_kept = self._pec
        if self._inlet is not None:  # on the device, on the step's end state (skipped by a bad step)
            self._inlet.update(n, self.F2, self.I, self._start, g, t_new, dt, scheme.cfl, self.dt_viscous, dt_floor,
                               eos, self.h)
        status = self._status.copy_to_host()
        dt_next = min(scheme.cfl * status[K.DT], self.dt_viscous)
        if dt_next < dt_floor:
            where = int(np.argmin(self._limit[:n].copy_to_host()))
            pid, x, y = self._where(where)
            raise InstabilityError(f"time step collapsed to {dt_next:.3g} s (floor {dt_floor:.3g} s)",
                                   t_new, pid, x, y)
        if status[K.BAD] < n:
            self._raise_bad(int(status[K.BAD]), t_new)
        self._removed = int(status[K.REMOVED])
        removed, mass = self._removed, float(status[K.REMOVED_MASS])
        if self._inlet is not None:  # its particles flagged gone (dropped by the next sort) and added
            added, dropped = self._inlet.mirror(status)
            self._removed += dropped
            self.n += added
        return dt_next, removed, mass

    def _where(self, i: int) -> tuple[int, float, float]:
        return int(self.I[K.PID, i]), float(self.F2[K.X, i]), float(self.F2[K.Y, i])

    def _raise_bad(self, i: int, t: float) -> None:
        f = [float(self.F2[r, i]) for r in range(K.FLOAT_ROWS)]
        fluid = int(self.I[K.KIND, i]) == FLUID
        xs, ys, (x0, inv_bin, lowest) = self._floor
        code = bad_code(f[K.X], f[K.Y], f[K.U], f[K.V], f[K.RHO], fluid, *self._box, xs, ys, x0,
                        inv_bin, lowest, ESCAPE_DEPTH * self.dx, *self._limits)
        pid, x, y = self._where(i)
        raise InstabilityError(BAD_WHAT.get(code, BAD_WHAT[2]), t, pid, x, y)


def _download(block, n: int) -> np.ndarray:
    """The first n columns of a device block (row by row: each row is contiguous)."""
    return np.stack([block[r, :n].copy_to_host() for r in range(block.shape[0])])


def _particles(F: np.ndarray, ints: np.ndarray) -> Particles:
    fields = {k: np.ascontiguousarray(F[r]) for r, k in enumerate(DEVICE_FIELDS)}
    return Particles(kind=ints[K.KIND].astype(np.int8), group=ints[K.GROUP].astype(np.int32),
                     pid=ints[K.PID].astype(np.int64), **fields)
