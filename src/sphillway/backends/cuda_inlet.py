"""The inlet's update on the GPU (issue 29 item 1): what :meth:`sphillway.boundaries.inlet.Inlet.update`
does on the host, as kernels on the step's end state, so that an inlet-fed step copies nothing but
its status block.

Per step, after the corrector (F2, the int block I, the cell starts of the step's sort; the
step's dt, end time and the particle count from the status block's clock,
:func:`sphillway.backends.cuda_kernels.clock_kernels`):

1. :func:`rows` (one thread a row): a bad step, and the steps queued after a halt, are skipped;
   whether this step probes (``level_tau`` / PROBES_PER_TAU after the last probe, as
   ``Inlet.probe_due``); each row's phase advances, shift_k += u_k dt / dx, and its whole part
   floor(shift_k) is kept (the CPU's ``convert_and_snap`` prologue).
2. :func:`convert` (one thread a particle): a buffer particle whose column reached the line
   becomes fluid (the ledger's count and mass added atomically), the others snap to their column;
   fluid upstream of the back-flow line is flagged gone (as the outlet flags its fluid: the next
   cell sort drops both) and its mass booked as back-flow.
3. On a probe step: :func:`probe` (one
   thread a probe point) sums the fluid's kernel fill sum_b V_b W and sum_b V_b W u_b on the probe
   line through the cells around each point, and :func:`level` (one thread) finds the level
   where the fill reaches 0.5, filters it and (``profile = "fluid"``) the row profile in time,
   as ``Inlet._probe`` does; then :func:`above` flags the buffer particles above the new level.
4. :func:`speeds` (one thread): the phases' whole parts taken off, the row speeds
   q(t) s_k / (dx sum s) of the profile (q(t) of the hydrograph's table on the device, by the
   host's own :func:`~sphillway.boundaries.inlet.discharge_at`), the rows above the level back
   on the lattice (shift 0.5).
5. :func:`mark` and :func:`append` (one thread, in the CPU's order: column by column, row by
   row): every lattice point under the level without a buffer particle gets a new one at the end
   of the blocks (the status block's count grows by them), numbered from the inlet's next id,
   into capacity the host keeps free (the stepper grows its blocks by doubling, never per step).
6. :func:`set_buffer` (one thread a particle): the buffer's velocity and hydrostatic density;
   with ``density = "mls"`` :func:`mls` then extrapolates the fluid's density through the line
   (the first-order fit of :mod:`sphillway.physics.ghost_fit`, as on the CPU).

The lattice arithmetic (rows, columns, rounding, the lattice points, the hydrostatic density),
the level from the fill, the time filter and the row speeds are the CPU's own ``@njit``
functions compiled for the device (:func:`sphillway.backends.cuda_device.device_function`).
The inlet's scalars (level, probe time, next id, the ledger) live in the status block, which
the host reads once a queue of steps and mirrors into the :class:`~sphillway.boundaries.inlet.Inlet`; its
row arrays (phases, speeds, profile) are copied back only when the host reads the state (an
output, a checkpoint, the summary). A step the corrector found bad (or whose dt collapsed) leaves
the inlet untouched (``SKIP``), so the last good state keeps its buffer.
"""
from __future__ import annotations

import math
from functools import lru_cache

import numpy as np
from numba import cuda, float64

from ..boundaries.inlet import (FLUID_PROFILE, PROFILES, clamped_row, column_index, discharge_at, filter_weight, probed_rows,
                                hydrostatic_density, lattice_point, level_of_fill, rows_under, unit_speeds)
from ..core.state import BUFFER, FLUID, Particles
from ..physics.ghost_fit import FIT_SUMS, fit_add, fit_solve
from ..physics.kernels import SUPPORT
from . import cuda_kernels as K
from .cuda_device import device_function

SHIFT, ROW_U, SHAPE, WHOLE, UNIT = range(5)  # rows of the inlet's row block (5 x rows)
ROW_BLOCK_ROWS = 5
# the inlet's scalars in the status block, after the step's own and the clock (cuda_kernels.STATUS_SIZE):
# the record the host mirrors, then the update's own flags (skipped, probing) and the rows a probe measures
LEVEL, PROBED_AT, NEXT_PID, MASS_IN, COUNT_IN, MASS_BACK, COUNT_BACK, SKIP, PROBING, PROBED_ROWS = range(
    K.STATUS_SIZE, K.STATUS_SIZE + 10)
STATUS_SIZE = K.STATUS_SIZE + 10
TINY = float(np.finfo(float).tiny)  # a probe point with less fill has no fluid (the CPU's min_fill)
MIRRORED = {"level": LEVEL, "probed_at": PROBED_AT, "next_pid": NEXT_PID, "mass_in": MASS_IN,
            "count_in": COUNT_IN, "mass_back": MASS_BACK, "count_back": COUNT_BACK}


@cuda.jit(device=True)
def live_buffer(i, count, ints, status):
    """Whether thread i holds a buffer particle this update works on: among the first ``count``,
    not gone, and the step not skipped."""
    return (i < count and status[SKIP] == 0.0 and ints[K.GONE, i] == 0
            and ints[K.KIND, i] == BUFFER)


@lru_cache(maxsize=None)
def inlet_kernels(kernel, profile: str, mls: bool):
    """The inlet's kernels (module docstring) for ``kernel``, the row ``profile`` and the
    buffer density mode (``mls``: the fit; else hydrostatic), compiled once."""
    w_of = device_function(kernel.value)
    f_of = device_function(kernel.grad_factor)
    row_of = device_function(clamped_row)
    column_of = device_function(column_index)
    rows_of = device_function(rows_under)
    density_of = device_function(hydrostatic_density)
    point_of = device_function(lattice_point)
    level_from = device_function(level_of_fill)
    weight = device_function(filter_weight)
    speeds_per_q = device_function(unit_speeds)
    q_at = device_function(discharge_at)
    rows_probed = device_function(probed_rows)
    add = device_function(fit_add)
    solve = device_function(fit_solve)
    profile_code = PROFILES.index(profile)

    @cuda.jit
    def rows(size, R, dx, bed, bed_gap, cfl, dt_viscous, dt_floor, probe_every, status):
        """Skip a bad step (the host raises on it) and the steps queued after a halt; whether
        the level is probed after this step (``probe_every`` s after the last probe; inf: never)
        and the rows it measures; advance each row's phase, keep its whole part."""
        k = cuda.grid(1)
        skip = status[K.HALT] != K.RUNNING or K.verdict(status, cfl, dt_viscous, dt_floor) != K.RUNNING
        if k == 0:
            status[SKIP] = 1.0 if skip else 0.0
            probing = not skip and not status[K.T_NEW] < status[PROBED_AT] + probe_every
            status[PROBING] = 1.0 if probing else 0.0
            status[PROBED_ROWS] = rows_probed(profile_code, status[LEVEL], bed, dx, bed_gap, size)
        if k < size and not skip:
            R[SHIFT, k] += R[ROW_U, k] * status[K.STEP_DT] / dx
            R[WHOLE, k] = math.floor(R[SHIFT, k])

    @cuda.jit
    def convert(F, ints, R, size, x_line, dx, bed, bed_gap, back_x, status):
        i = cuda.grid(1)
        if i >= K.live(status) or status[SKIP] != 0.0 or ints[K.GONE, i] != 0:
            return
        kind = ints[K.KIND, i]
        if kind == BUFFER:
            k = row_of(F[K.Y, i], bed, dx, bed_gap, size)
            j = column_of(F[K.X, i], R[SHIFT, k], x_line, dx)
            whole = R[WHOLE, k]
            if j >= whole:
                F[K.X, i] = x_line - (j - whole + 1.0) * dx + (R[SHIFT, k] - whole) * dx
                return
            ints[K.KIND, i] = FLUID
            kind = FLUID
            cuda.atomic.add(status, COUNT_IN, 1.0)
            cuda.atomic.add(status, MASS_IN, F[K.M, i])
        if kind == FLUID and F[K.X, i] < back_x:
            ints[K.GONE, i] = 1
            cuda.atomic.add(status, COUNT_BACK, 1.0)
            cuda.atomic.add(status, MASS_BACK, F[K.M, i])
            cuda.atomic.add(status, K.PENDING, 1.0)

    @cuda.jit
    def probe(F, ints, start, gx0, gy0, inv_cell, ncx, ncy, x_probe, bed, dz, levels, bed_gap, dx, h,
              r2max, P, status):
        """Point k < ``levels``: y = bed + k dz (the level's), else row k - levels' height."""
        k = cuda.grid(1)
        if status[PROBING] == 0.0 or k >= levels + int(status[PROBED_ROWS]):
            return
        y = bed + dz * k if k < levels else bed + (bed_gap + (k - levels)) * dx
        inv_h = 1.0 / h
        s = 0.0
        su = 0.0
        cx, cy = K.cell_of(x_probe, y, gx0, gy0, inv_cell, ncx, ncy)
        for yy in range(max(cy - 1, 0), min(cy + 2, ncy)):
            row = yy * ncx
            for j in range(start[row + max(cx - 1, 0)], start[row + min(cx + 1, ncx - 1) + 1]):
                if ints[K.KIND, j] != FLUID or ints[K.GONE, j] != 0:
                    continue
                rx = x_probe - F[K.X, j]
                ry = y - F[K.Y, j]
                r2 = rx * rx + ry * ry
                if r2 >= r2max:
                    continue
                w = F[K.M, j] / F[K.RHO, j] * w_of(math.sqrt(r2) * inv_h, h)
                s += w
                su += w * F[K.U, j]
        P[0, k] = s
        P[1, k] = su

    @cuda.jit
    def level(R, P, levels, bed, top, dz, tau, status):
        """The level where the fill last reaches 0.5 (interpolated), filtered in time; the
        fluid's row profile filtered likewise."""
        if cuda.grid(1) != 0 or status[PROBING] == 0.0:
            return
        t = status[K.T_NEW]
        measured = level_from(P[0], levels, bed, top, dz)
        a = weight(t, status[PROBED_AT], status[K.STEP_DT], tau)
        status[PROBED_AT] = t
        status[LEVEL] += a * (measured - status[LEVEL])
        if profile_code == FLUID_PROFILE:
            for r in range(int(status[PROBED_ROWS])):
                s = P[0, levels + r]
                u = P[1, levels + r] / s if s >= TINY else R[SHAPE, r]  # no fluid: kept
                R[SHAPE, r] += a * (u - R[SHAPE, r])

    @cuda.jit
    def above(F, ints, size, bed, dx, bed_gap, status):
        i = cuda.grid(1)
        if status[PROBING] == 0.0 or not live_buffer(i, K.live(status), ints, status):
            return
        k = rows_of(status[LEVEL], bed, dx, bed_gap, size)
        if F[K.Y, i] > bed + (bed_gap + (k - 0.5)) * dx:
            ints[K.GONE, i] = 1
            cuda.atomic.add(status, K.PENDING, 1.0)

    @cuda.jit
    def speeds(R, size, times, values, ramp, bed, dx, bed_gap, status):
        """The phases' whole parts off; the row speeds of the profile scaled to q(t) of the
        hydrograph (``times``, ``values``, ``ramp``) at the step's end; the rows above the level
        back on the lattice."""
        if cuda.grid(1) != 0 or status[SKIP] != 0.0:
            return
        q = q_at(status[K.T_NEW], times, values, ramp)
        n = rows_of(status[LEVEL], bed, dx, bed_gap, size)
        speeds_per_q(profile_code, n, R[SHAPE], bed_gap, dx, R[UNIT])
        for k in range(size):
            R[SHIFT, k] -= R[WHOLE, k]
            R[ROW_U, k] = q * R[UNIT, k]
            if k >= n:
                R[SHIFT, k] = 0.5

    @cuda.jit
    def mark(F, ints, R, have, size, columns, x_line, bed, dx, bed_gap, status):
        """have[j size + k] = 1 where a buffer particle sits on column j of row k."""
        i = cuda.grid(1)
        if not live_buffer(i, K.live(status), ints, status):
            return
        rows_now = rows_of(status[LEVEL], bed, dx, bed_gap, size)
        j, k = point_of(F[K.X, i], F[K.Y, i], R[SHIFT], x_line, bed, dx, bed_gap, rows_now, columns)
        if j >= 0:
            have[j * size + k] = 1

    @cuda.jit
    def append(F, ints, R, have, size, columns, x_line, bed, dx, bed_gap, rho0, gravity, b, status):
        """A new buffer particle on every empty lattice point under the level, column by
        column, row by row (the CPU's order), at the end of the blocks (status[COUNT] counts
        them); clears ``have``."""
        if cuda.grid(1) != 0 or status[SKIP] != 0.0:  # (mark left ``have`` clear)
            return
        n = int(status[K.COUNT])
        rows_now = rows_of(status[LEVEL], bed, dx, bed_gap, size)
        z_s = status[LEVEL]
        first = status[NEXT_PID]
        added = 0
        for j in range(columns):
            for k in range(rows_now):
                if have[j * size + k] != 0:
                    continue
                i = n + added
                y = bed + (bed_gap + k) * dx
                rho = density_of(z_s, y, rho0, gravity, b)
                for r in range(K.FLOAT_ROWS):
                    F[r, i] = 0.0
                F[K.X, i] = x_line - (j + 1.0) * dx + R[SHIFT, k] * dx
                F[K.Y, i] = y
                F[K.U, i] = R[ROW_U, k]
                F[K.RHO, i] = rho
                F[K.M, i] = rho * dx * dx
                F[K.DBC_RHO, i] = rho
                ints[K.KIND, i] = BUFFER
                ints[K.GROUP, i] = -1
                ints[K.PID, i] = int(first) + added
                ints[K.GONE, i] = 0
                added += 1
        for j in range(columns * size):
            have[j] = 0
        status[K.COUNT] = float(n + added)
        status[NEXT_PID] = first + added

    @cuda.jit
    def set_buffer(F, ints, R, size, bed, dx, bed_gap, rho0, gravity, b, hydrostatic, status):
        i = cuda.grid(1)
        if not live_buffer(i, K.live(status), ints, status):  # the new ones too
            return
        y = F[K.Y, i]
        F[K.U, i] = R[ROW_U, row_of(y, bed, dx, bed_gap, size)]
        F[K.V, i] = 0.0
        if hydrostatic:
            F[K.RHO, i] = density_of(status[LEVEL], y, rho0, gravity, b)

    @cuda.jit
    def mls(F, ints, start, gx0, gy0, inv_cell, ncx, ncy, x_zone, x_line, h, rho0, gravity, b, status):
        """The buffer's density extrapolated from the fluid at its mirror through the line
        (hydrostatic where no fluid is within 2h of the mirror)."""
        i = cuda.grid(1)
        if not live_buffer(i, K.live(status), ints, status):  # the new ones too
            return
        bx = F[K.X, i]
        gx = 2.0 * x_line - bx
        gy = F[K.Y, i]
        inv_h = 1.0 / h
        reach2 = 4.0 * h * h
        sums = cuda.local.array(FIT_SUMS, float64)
        for k in range(FIT_SUMS):
            sums[k] = 0.0
        cx, cy = K.cell_of(gx, gy, gx0, gy0, inv_cell, ncx, ncy)
        for yy in range(max(cy - 1, 0), min(cy + 2, ncy)):
            row = yy * ncx
            for j in range(start[row + max(cx - 1, 0)], start[row + min(cx + 1, ncx - 1) + 1]):
                if ints[K.KIND, j] != FLUID or ints[K.GONE, j] != 0 or not F[K.X, j] < x_zone:
                    continue
                ex = F[K.X, j] - gx
                ey = F[K.Y, j] - gy
                d2 = ex * ex + ey * ey
                if d2 < reach2:
                    q = math.sqrt(d2) * inv_h
                    add(sums, ex, ey, w_of(q, h), f_of(q, h), F[K.M, j], F[K.RHO, j], 0.0, 0.0, h)
        if sums[0] > 0.0:
            rho_g, grad_x, _, _, _ = solve(sums, h)
            F[K.RHO, i] = rho_g + grad_x * (bx - gx)
        else:
            F[K.RHO, i] = density_of(status[LEVEL], gy, rho0, gravity, b)

    return rows, convert, probe, level, above, speeds, mark, append, set_buffer, mls


class DeviceInlet:
    """The inlet of a CUDA run on the device: its row block, probe sums, lattice marks and
    hydrograph table, its scalars in the stepper's status block (``status``), and the launches
    of one step's update (:meth:`update`). The host :class:`~sphillway.boundaries.inlet.Inlet`
    stays the record: :meth:`push` copies it up (at the first step after the state was set: a
    start, a resume), :meth:`mirror` takes the scalars from each status read, :meth:`pull`
    copies the rows back (the inlet's ``device_sync`` calls it before its state or summary is
    read)."""

    def __init__(self, inlet, cuda_module, status):
        self.inlet, self.cuda, self.status = inlet, cuda_module, status
        self.size = inlet.shift.size
        self.dz, self.levels = inlet.level_points
        self.kernels = inlet_kernels(inlet.kernel, inlet.profile, inlet.density == "mls")
        self.R = cuda_module.device_array((ROW_BLOCK_ROWS, self.size))
        self.P = cuda_module.device_array((2, self.levels + self.size))
        # zeroed once (a device array starts as whatever the memory held; ``append`` clears what
        # ``mark`` set): uninitialised marks made the new particles' order differ between runs
        self.have = cuda_module.to_device(np.zeros(inlet.columns * self.size, np.int32))
        self.hydrograph = tuple(cuda_module.to_device(a) for a in inlet.hydrograph.table)
        self.probe_every = inlet.probe_interval  # (Inlet.probe_due's; inf: never)
        self.pending = True  # the host's state is to be copied up before the next update
        self.stale = False   # the device's rows are newer than the host's
        inlet.device_sync = self.pull

    @property
    def most_added(self) -> int:
        """The most particles one update can add: every lattice point."""
        return self.inlet.columns * self.size

    def push(self) -> None:
        """The host inlet's rows and scalars onto the device (the status block's other entries
        kept)."""
        inlet = self.inlet
        rows = np.zeros((ROW_BLOCK_ROWS, self.size))
        rows[SHIFT], rows[ROW_U], rows[SHAPE] = inlet.shift, inlet.row_u, inlet.shape
        self.R.copy_to_device(rows)
        status = self.status.copy_to_host()
        for name, k in MIRRORED.items():
            status[k] = float(getattr(inlet, name))
        status[SKIP] = status[PROBING] = 0.0
        self.status.copy_to_device(status)
        self.pending, self.stale = False, False

    def pull(self) -> None:
        """The device's rows into the host inlet (its scalars are mirrored at every status read)."""
        if self.stale and not self.pending:
            rows = self.R.copy_to_host()
            self.inlet.shift[:], self.inlet.row_u[:], self.inlet.shape[:] = rows[SHIFT], rows[ROW_U], rows[SHAPE]
            self.stale = False

    def mirror(self, status: np.ndarray) -> None:
        """The inlet's scalars of a status read into the host inlet."""
        inlet = self.inlet
        for name, k in MIRRORED.items():
            setattr(inlet, name, type(getattr(inlet, name))(status[k]))

    def update(self, n: int, F, ints, start, grid, cfl: float, dt_viscous: float, dt_floor: float, eos,
               h: float) -> None:
        """Queue the inlet's update of a step on its end state ``F``, ``ints`` (at most ``n``
        particles, room for :attr:`most_added` more; the step's time, dt and count from the
        status block's clock, cuda_kernels.clock_kernels). A step with a bad particle, or whose
        next dt min(cfl x the status's, dt_viscous) falls under ``dt_floor``, and the steps
        queued after a halt leave the inlet untouched (the host raises on a bad one)."""
        if self.pending:
            self.push()
        inlet, st = self.inlet, self.status
        rows, convert, probe, level, above, speeds, mark, append, set_buffer, mls = self.kernels
        dx, bed, gap, size = inlet.dx, inlet.bed, inlet.bed_gap, self.size
        nb = K.blocks(n)
        rows[K.blocks(size), K.BLOCK](size, self.R, dx, bed, gap, cfl, dt_viscous, dt_floor, self.probe_every, st)
        convert[nb, K.BLOCK](F, ints, self.R, size, inlet.x_line, dx, bed, gap, inlet.back_x, st)
        if math.isfinite(self.probe_every):  # (the device decides whether this step probes)
            r2max = (SUPPORT * h) ** 2
            probe[K.blocks(self.levels + size), K.BLOCK](F, ints, start, *grid.args(), inlet.x_probe, bed, self.dz,
                                                         self.levels, gap, dx, h, r2max, self.P, st)
            level[1, 1](self.R, self.P, self.levels, bed, inlet.top, self.dz, inlet.level_tau, st)
            above[nb, K.BLOCK](F, ints, size, bed, dx, gap, st)
        speeds[1, 1](self.R, size, *self.hydrograph, inlet.hydrograph.ramp, bed, dx, gap, st)
        mark[nb, K.BLOCK](F, ints, self.R, self.have, size, inlet.columns, inlet.x_line, bed, dx, gap, st)
        append[1, 1](F, ints, self.R, self.have, size, inlet.columns, inlet.x_line, bed, dx, gap, eos.rho0,
                     inlet.gravity, eos.b, st)
        wide = K.blocks(n + self.most_added)
        set_buffer[wide, K.BLOCK](F, ints, self.R, size, bed, dx, gap, eos.rho0, inlet.gravity, eos.b,
                                  inlet.density == "hydrostatic", st)
        if inlet.density == "mls":
            mls[wide, K.BLOCK](F, ints, start, *grid.args(), inlet.mls_zone_end, inlet.x_line, h, eos.rho0,
                               inlet.gravity, eos.b, st)
        self.stale = True
