"""The CUDA backend: the whole time step on one NVIDIA GPU (numba-cuda).

Per step, all on the device (kernels in :mod:`sphillway.backends.cuda_kernels`): the clock's
start (the step's dt and weights), the cell sort (7 small kernels: keys, a 3-kernel scan,
place, per-cell order, gather), the Shepard filter on its steps, with mDBC the wall densities,
the predictor and the corrector (one kernel each: interactions, update, and in the corrector
dt, outflow marking and the instability checks; with ``integrator = "pec"`` the predictor
steps with the rates the last corrector kept, without interactions; with ``"ab3"`` one stage
a step, at the step's start), the inlet's update, and the clock's end (the next dt, the
checks' verdict, the step's record).

The host reads the status block once every :data:`STEPS_PER_READ` steps (issue 29 item 2;
:meth:`CudaStepper.steps`): the device keeps the clock (time, dt, the step sizes ab3 weighs,
the particle count), shortens dt to land on the host's next output time and stops the queued
steps there, at a bad step (its time and particle in the block) or at a collapsed dt; the
block holds each step's record (dt, end time, outflow, particles), which the simulation books
as if the steps had come one by one. With moving walls a step is read after each (the host
computes their velocities for its dt and sends them: one 4 x groups array). Nothing else
crosses the bus unless an output or a checkpoint asks for :attr:`particles`, or a gauge for
the rows it reads (:meth:`CudaStepper.view`).

Outflow: fluid the corrector finds in the outlet is flagged and dropped by the next cell
sort; :attr:`particles` leaves it out already.

Inlet (:mod:`sphillway.boundaries.inlet`): its buffer particles take the pair terms as fluid
and move with their imposed velocity on the device, as on the CPU; the inlet's own update
(conversion, back-flow, level, new columns, buffer density) runs on the device too, after the
corrector (:mod:`sphillway.backends.cuda_inlet`), its scalars in the same status block, so an
inlet run copies that block and nothing else. The blocks keep room for the queued updates'
new particles (every lattice point of the buffer, each step) and grow by doubling when the
count nears it; the launches are sized for that many, the kernels take the count itself from
the status block.
"""
from __future__ import annotations

import logging
import math
from dataclasses import dataclass

import numpy as np

from ..boundaries.motion import group_velocities
from ..boundaries.bounds import Box, Boundaries
from ..solver.integrators import INTEGRATORS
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
# Steps queued between two reads of the status block (issue 29 item 2). A read waits for the
# queue to drain; between reads the host launches the next steps while the device runs the
# last ones. The records of the steps take RECORD numbers each of the block.
STEPS_PER_READ = 16


@dataclass
class StepsDone:
    """What :meth:`CudaStepper.steps` did: per step done, its dt (s), end time (s), the fluid
    particles the outlet removed and their mass (kg/m), the particles after it; the dt the next
    step may take; and, where a step went bad, its error (InstabilityError, at its end time) and
    its dt."""

    dts: list
    times: list
    removed: list
    removed_mass: list
    particles: list
    dt_next: float
    error: InstabilityError | None = None
    failed_dt: float = 0.0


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
        slip = scheme.wall_slip == "free-slip"
        single = scheme.pair_precision == "float32"  # the pair arithmetic's float (cuda_kernels.stage_kernel)
        self._predictor = K.stage_kernel(*terms, False, mdbc, free_slip=slip, single=single)
        self._corrector = K.stage_kernel(*terms, True, mdbc, self._pec, self._ab3, scheme.shifting, slip, single)
        self._kept_predictor = K.kept_predictor_kernel() if self._pec else None
        self._clock = K.clock_kernels()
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
        self._records_at = K.STATUS_SIZE if boundaries.inlet is None else INLET_STATUS_SIZE  # the steps' records
        self._status = dev(np.zeros(self._records_at + K.RECORD * STEPS_PER_READ))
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
        self.steps_per_read = STEPS_PER_READ  # (fewer, down to 1: a read after every step, as the benchmark compares)
        self._set: dict = {}  # clock entries the next queue's first launch sets (particles set, a resume)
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
        # into the status block by the next step's first launch (with a resume's step sizes)
        self._set["count"] = float(p.n)
        self._host = p
        self._rates_kept = bool(np.any(p.rate_ay))  # pec: rates to step the predictor with

    def _make_room(self, n: int, keep: int = 0) -> None:
        """Blocks for ``n`` particles and an inlet update's new ones: grown, to twice that with an
        inlet (an inlet case's count moves every step), when they are short; the state's first
        ``keep`` columns (F2, I) carried over on the device."""
        if n + self._room <= getattr(self, "_capacity", -1):
            return
        capacity = 2 * (n + self._room) if self._room else n
        if getattr(self, "_capacity", None) is not None:
            log.debug("cuda blocks grown to %d particles", capacity)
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
        """Continue a checkpointed run after the steps ``dts`` (ab3's step sizes, into the
        device's clock; the rates pec and ab3 step with are the particles' own)."""
        known = min(len(dts), 2)
        self._set.update(prev=float(dts[-1]) if known else 0.0, prev2=float(dts[-2]) if known == 2 else 0.0,
                         known=float(known))

    def last_good(self) -> Particles:
        """The state at the start of the step in progress."""
        return _particles(_download(self.F0, self.n), _download(self.I, self.n))

    # ----------------------------------------------------------------- the step
    def _cell_sort(self, n: int, with_terms: bool) -> None:
        """F2 (with removed particles flagged) -> F0 sorted by cell, removed ones dropped (``n``:
        at most the particles in the blocks; the kernels take the count from the status);
        ``with_terms``: F0's per-particle terms too (the gather's fused particle_terms)."""
        cell_keys, scan_blocks, scan_totals, add_offsets, place, sort_cells, gather = self._sort
        g, st = self.grid, self._status
        m = g.ncells + 1
        nb = K.blocks(m, K.SCAN_BLOCK)
        self._sorts += 1  # this sort's stamp of the cells holding fluid
        cell_keys[K.blocks(n), K.BLOCK](st, self.F2, self.I, *g.args(), self._keys, self._rank, self._counts,
                                        self._wet, self._sorts)
        scan_blocks[nb, K.SCAN_BLOCK](m, self._counts, self._start, self._block_sums, st)
        scan_totals[1, K.SCAN_BLOCK](nb, self._block_sums, m, self._start, st)
        add_offsets[nb, K.SCAN_BLOCK](m, self._block_sums, self._start, self._counts, st)
        place[K.blocks(n), K.BLOCK](st, self._keys, self._rank, self._start, self._order)
        sort_cells[K.blocks(g.ncells), K.BLOCK](g.ncells, self._start, self._order, st)
        gather[K.blocks(n), K.BLOCK](st, self._start, g.ncells, self._order, self.F2, self.F0, self.I, self.I_next,
                                     self._terms, self.eos.rho0, self.eos.b, with_terms)
        self.I, self.I_next = self.I_next, self.I

    def _set_motion(self, t: float, dt: float) -> None:
        motions = self.bounds.motions
        if not motions:
            return
        self._motion_host[0], self._motion_host[1] = group_velocities(motions, t + 0.5 * dt)
        self._motion_host[2], self._motion_host[3] = group_velocities(motions, t + dt)
        self._motion.copy_to_device(self._motion_host)

    @property
    def most_steps(self) -> int:
        """The most steps :meth:`steps` takes between two status reads: :attr:`steps_per_read`,
        at most :data:`STEPS_PER_READ` (the block holds that many records); 1 with moving walls
        (the host computes their velocities for each step's dt)."""
        return 1 if self.bounds.motions else max(1, min(self.steps_per_read, STEPS_PER_READ))

    def step(self, step: int, t: float, dt: float, t_new: float, dt_floor: float) -> tuple[float, int, float]:
        """Advance from t to t + dt; return (next dt, fluid particles removed at the outlet,
        their mass in kg/m). Raises :class:`InstabilityError` at ``t_new``."""
        self._set_motion(t, dt)  # the host-to-device copy first, then the launches queue behind it
        done = self.steps(step, t, dt, t_new, 1, t_new, dt_floor)
        if done.error is not None:
            raise done.error
        return done.dt_next, done.removed[0], done.removed_mass[0]

    def steps(self, step: int, t: float, dt: float, t_new: float, most: int, target: float,
              dt_floor: float) -> "StepsDone":
        """Queue up to ``most`` steps and read the status once after them (issue 29 item 2). The
        first goes from t to t_new (= t + dt, or a time the host landed on); each later one
        starts where the last ended with the dt its corrector reduced, landing on ``target`` as
        the host would (cuda_kernels.clock_kernels), and the queue stops after the step that
        lands there. Returns what was done (:class:`StepsDone`); on an instability the steps
        before the bad one are in it and its error, raised by the caller once they are booked."""
        most = min(most, STEPS_PER_READ)  # (the status block's records)
        self._host = None
        room = most * self._room  # an inlet's new particles need room
        self._make_room(self.n + room, keep=self.n)
        if self._inlet is not None and self._inlet.pending:
            self._inlet.push()
        n = self.n
        blocks = []
        for s in range(most):
            self._queue_step(step + s, s, t, dt, t_new, target, n, dt_floor)
            blocks.append((self.F0, self.F1, self.I, self.I_next))
            n += self._room
        status = self._status.copy_to_host()  # the one read
        done = int(status[K.DONE])
        halt = status[K.HALT]
        failed = halt in (K.BAD_STEP, K.COLLAPSED)
        self.F0, self.F1, self.I, self.I_next = blocks[done if failed else max(done - 1, 0)]
        self._sorts = self._sorts - most + done + failed  # the stamp of the last sort that ran
        self.n = int(status[K.COUNT])
        self._removed = int(status[K.PENDING])
        if self._inlet is not None:
            self._inlet.mirror(status)
        rec = status[self._records_at:self._records_at + K.RECORD * done].reshape(done, K.RECORD).T
        result = StepsDone(dts=rec[0].tolist(), times=rec[1].tolist(), removed=rec[2].astype(int).tolist(),
                           removed_mass=rec[3].tolist(), particles=rec[4].astype(int).tolist(),
                           dt_next=float(status[K.DT_NEXT]))
        if failed:  # the failed step: its index, time and the particle
            t_fail = float(status[K.T_NEW])
            if halt == K.COLLAPSED:
                where = int(np.argmin(self._limit[:self.n].copy_to_host()))
                pid, x, y = self._where(where)
                result.error = InstabilityError(f"time step collapsed to {result.dt_next:.3g} s "
                                                f"(floor {dt_floor:.3g} s)", t_fail, pid, x, y)
            else:
                result.error = self._bad(int(status[K.BAD]), t_fail)
            result.failed_dt = float(status[K.STEP_DT])
        return result

    def _queue_step(self, step: int, s: int, t: float, dt: float, t_new: float, target: float, n: int,
                    dt_floor: float) -> None:
        """Queue the launches of one step, the ``s``-th of the queue (``n``: at most the
        particles in the blocks then; the launches take the count itself from the status)."""
        scheme, eos = self.scheme, self.eos
        begin, end = self._clock
        put = {"count": -1.0, "prev": 0.0, "prev2": 0.0, "known": -1.0} | (self._set if s == 0 else {})
        begin[1, 1](self._status, s, t, dt, t_new, target, self._ab3, put["count"], put["prev"], put["prev2"],
                    put["known"])
        if s == 0:
            self._set = {}
        shepard = self._shepard is not None and scheme.shepard.due(step)
        kept = self._pec and self._rates_kept  # pec's predictor steps with kept rates: no terms at F0
        fused = not shepard and self._mdbc is None and not kept  # F0's terms from the gather
        self._cell_sort(n, fused)
        g = self.grid
        nb = K.blocks(n)
        st = self._status
        r2max = (SUPPORT * self.h) ** 2  # the pair radius, the kernels' support (the cells are a skin wider)
        if shepard:
            self._shepard[nb, K.BLOCK](st, self.F0, self.I, self._start, *g.args(), r2max, self.h, self.F1)
            self.F0, self.F1 = self.F1, self.F0
        common = (self.I, self._start, *g.args(), r2max, self._wet, self._sorts)
        physics = (self.h, self.dx, eos.c0, eos.rho0, eos.b, scheme.gravity, self._motion,
                   st, self._limit, self._box, self._outlet, *self._floor_dev, *self._limits)
        if self._mdbc is not None:
            self._mdbc[nb, K.BLOCK](st, self.F0, self.I, self._start, *g.args(), self.h, self.eos.rho0)
        if not fused and not kept:
            self._particle_terms[nb, K.BLOCK](st, self.F0, eos.rho0, eos.b, self._terms)
        if self._ab3:  # one stage: the rates at the step's start, AB3's update
            self._corrector[nb, K.BLOCK](self.F0, self.F0, self._terms, self.F2, *common, *physics)
        else:
            if kept:
                self._kept_predictor[nb, K.BLOCK](self.F0, self.F1, self.I, eos.rho0, self._motion, st)
            else:
                self._predictor[nb, K.BLOCK](self.F0, self.F0, self._terms, self.F1, *common, *physics)
            self._particle_terms[nb, K.BLOCK](st, self.F1, eos.rho0, eos.b, self._terms)
            self._corrector[nb, K.BLOCK](self.F0, self.F1, self._terms, self.F2, *common, *physics)
        self._rates_kept = self._pec
        if self._inlet is not None:  # on the device, on the step's end state (skipped by a bad step)
            self._inlet.update(n, self.F2, self.I, self._start, g, scheme.cfl, self.dt_viscous, dt_floor, eos, self.h)
        end[1, 1](st, s, scheme.cfl, self.dt_viscous, dt_floor, self._records_at)

    def _where(self, i: int) -> tuple[int, float, float]:
        return int(self.I[K.PID, i]), float(self.F2[K.X, i]), float(self.F2[K.Y, i])

    def _bad(self, i: int, t: float) -> InstabilityError:
        """The error of the bad particle at column i of the step's end state (what was wrong)."""
        f = [float(self.F2[r, i]) for r in range(K.FLOAT_ROWS)]
        fluid = int(self.I[K.KIND, i]) == FLUID
        xs, ys, (x0, inv_bin, lowest) = self._floor
        code = bad_code(f[K.X], f[K.Y], f[K.U], f[K.V], f[K.RHO], fluid, *self._box, xs, ys, x0,
                        inv_bin, lowest, ESCAPE_DEPTH * self.dx, *self._limits)
        pid, x, y = self._where(i)
        return InstabilityError(BAD_WHAT.get(code, BAD_WHAT[2]), t, pid, x, y)


def _download(block, n: int) -> np.ndarray:
    """The first n columns of a device block (row by row: each row is contiguous)."""
    return np.stack([block[r, :n].copy_to_host() for r in range(block.shape[0])])


def _particles(F: np.ndarray, ints: np.ndarray) -> Particles:
    fields = {k: np.ascontiguousarray(F[r]) for r, k in enumerate(DEVICE_FIELDS)}
    return Particles(kind=ints[K.KIND].astype(np.int8), group=ints[K.GROUP].astype(np.int32),
                     pid=ints[K.PID].astype(np.int64), **fields)
