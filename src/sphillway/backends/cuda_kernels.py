"""CUDA kernels of one time step: cell sort, Shepard filter, predictor and corrector.

Data layout on the device: a float block ``F`` (20 x capacity, rows :data:`X` ... :data:`DBC_RHO`,
the fields of :attr:`Particles.FLOAT_FIELDS`, then :data:`RATE_AX` ... :data:`RATE_XV`, those of
:attr:`Particles.RATE_FIELDS`, then :data:`RATE2_AX` ... :data:`RATE2_DRHO`, those of
:attr:`Particles.EARLIER_RATE_FIELDS`) and an int32 block ``I`` (rows
:data:`KIND`, :data:`GROUP`, :data:`PID`, :data:`GONE`). Three float blocks hold the state at
the start of the step (F0, cell-sorted), at the half step (F1) and at its end (F2).

* **Cell sort** (counting sort, as on the CPU): :func:`cell_keys` gives each particle its
  cell in a fixed grid of square cells of side 2h (1 + skin) (particles beyond the grid are
  clamped into its edge cells, which keeps every pair closer than a cell in adjacent cells)
  and its rank in the cell by an atomic counter; a three-kernel exclusive scan turns the
  counts into cell starts; :func:`place` writes each particle's new index; :func:`sort_cells`
  orders every cell by the previous index (so the order is deterministic, as a stable
  sort's); :func:`gather` permutes both blocks. Particles the outlet removed sit in one extra
  cell after the grid and are dropped. :func:`cell_keys` also stamps every cell that holds
  fluid (or inlet buffer) with the sort's number (``wet``, never cleared: a stamp of an earlier
  sort is no stamp), so that a stage skips the walls with no fluid in their 3 x 3 cells.
* **Pair loops gather**: thread a sums over the particles of the 3 x 3 cells around its own
  (three contiguous index ranges, one a row), so no two threads write the same particle and
  no atomics are needed. A pair counts when its distance at the stage's positions is below
  the pair radius 2h (the kernels' support) and it is not wall-wall: the pairs the CPU backend's half
  list passes to its pair terms, each now visited from both sides. The pair terms are the CPU backend's scalar functions compiled for the
  device (:func:`sphillway.backends.cuda_device.device_function`), composed exactly as in
  :mod:`sphillway.physics.rates`.
* **mDBC** (``boundary = "mdbc"``, :mod:`sphillway.boundaries.mdbc`): after the cell sort
  (and the Shepard filter), :func:`mdbc_kernel` sets every wall particle's density (and, with
  ``mdbc_slip``, velocity) in the step's start state from the fluid around its ghost point
  (the 3 x 3 cells around the ghost's cell, the same sums and fit as the CPU,
  :mod:`sphillway.physics.ghost_fit`); it writes walls and reads fluid only (with
  ``mdbc_floor = "dbc"`` never below the wall's DBC density, a row of its own advanced by the
  corrector). The stages then advance it as DBC does.
* **Per-particle terms first**: :func:`particle_terms` writes P/rho^2 and 1/rho of every
  particle of the state a stage takes its rates at (one launch a stage), so the pair loop
  reads them instead of evaluating the Tait equation (rho/rho0)^7 for every pair, as the
  CPU backend's first loop does.
* **A stage is one kernel**: the interaction sums, the per-particle finish (kernel
  correction, gravity, XSPH factor, SPS stress) and the predictor-corrector update
  (:mod:`sphillway.solver.integrators`) of particle a, writing the next block. The corrector also
  reduces dt (block minimum in shared memory, one atomic a block), marks fluid in the outlet
  and finds bad particles (:func:`sphillway.solver.checks.bad_code`), into the status block
  (:func:`clock_kernels` resets it at the step's start and judges it at its end), which the
  host reads once a queue of steps.
* **pec** (``integrator = "pec"``): the predictor is :func:`kept_predictor_kernel`, no
  interactions, stepping with the rates the previous corrector kept in the rate rows (the
  first step, with none kept, runs the evaluating predictor); the corrector is the same
  stage, writing its rates into the rate rows.
* **ab3** (``integrator = "ab3"``): one stage a step, the corrector's (status, dt, outlet,
  checks) with its rates taken at the step's start (``cur`` = ``base``) and the update
  :func:`sphillway.solver.integrators.adams_bashforth_update` with the weights of the step and the
  two rate histories, which it shifts (RATE2 <- RATE <- this evaluation's).
"""
from __future__ import annotations

import math
from functools import lru_cache

import numpy as np
from numba import (  # imported once a GPU (or the simulator) was found
    cuda,
    float64,
    int32,
)

from ..solver.checks import bad_code
from ..solver.integrators import adams_bashforth_update, particle_update, step_weights
from ..boundaries.dynamic import wall_density
from ..boundaries.mdbc import MDBC_FLOORS, MDBC_SLIPS, wall_from_fit
from ..boundaries.outflow import in_outlet
from ..physics.eos import tait_pressure
from ..physics.filters import shepard_terms
from ..physics.diffusion import diffusion_pair
from ..physics.ghost_fit import FIT_SUMS, fit_add
from ..physics.pair import pair_continuity, pair_contribution, particle_finish
from ..physics.rates import term_constants
from ..physics.shifting import shift_displacement, shifting_pair
from ..core.compiled import pair_float, single_precision
from ..core.state import BUFFER, FLUID, WALL
from ..solver.timestep import particle_dt, step_towards
from .cuda_device import device_function

X, Y, U, V, RHO, M, SXX, SXY, SYY, GHOST_DX, GHOST_DY, DBC_RHO = range(12)
RATE_AX, RATE_AY, RATE_DRHO, RATE_XU, RATE_XV = range(12, 17)  # the rates pec's predictor steps with
RATE2_AX, RATE2_AY, RATE2_DRHO = range(17, 20)  # ab3's rates of the evaluation before
KIND, GROUP, PID, GONE = range(4)
PRHO2, INV_RHO = range(2)  # rows of the per-particle terms block (2 x capacity)
FLOAT_ROWS = 20
INT_ROWS = 4
BLOCK = 128  # threads per block of the particle kernels
SCAN_BLOCK = 256  # threads per block (and elements per block) of the scan
# The status block (issue 29 item 2): the step's reductions, [0] min dt / CFL, [1] particles
# removed, [2] their mass, [3] first bad index; then the clock the device keeps between the
# host's reads (clock_kernels): the step's start time, its dt, its end time, the next stable
# dt, the predictor's half step, the update's weights (ab3's, else dt, 0, 0), the two step sizes
# before it and how many are known, the particles in the blocks (columns, the ones flagged gone
# included) and those flagged gone, why the steps halted, the steps done, whether this step
# lands on the target. After it (an inlet's scalars, cuda_inlet.STATUS_SIZE) a record of
# RECORD numbers a step: its dt, end time, particles removed at the outlet, their mass, and
# the particles after it.
DT, REMOVED, REMOVED_MASS, BAD = range(4)
(T, STEP_DT, T_NEW, DT_NEXT, HALF_DT, W0, W1, W2, PREV_DT, PREV2_DT, KNOWN, COUNT, PENDING, HALT, DONE,
 LANDS) = range(4, 20)
STATUS_SIZE = 20
RECORD = 5
RUNNING, LANDED, BAD_STEP, COLLAPSED = 0.0, 1.0, 2.0, 3.0  # status[HALT]: why the queued steps stopped
# motion array (4 x groups): velocities at the step's midpoint and at its end
MID_U, MID_V, END_U, END_V = range(4)


def blocks(n: int, size: int = BLOCK) -> int:
    return max(1, (n + size - 1) // size)


@cuda.jit(device=True)
def live(status):
    """The particles in the blocks a kernel works on (status[COUNT]); none once the queued
    steps halted (a bad step, a collapse, the target landed on: the later launches do nothing)."""
    return int(status[COUNT]) if status[HALT] == RUNNING else 0


@cuda.jit(device=True)
def verdict(status, cfl, dt_viscous, dt_floor):
    """What the step's reductions say, with the next dt min(cfl x the reduced limit,
    dt_viscous): COLLAPSED under ``dt_floor``, BAD_STEP with a bad particle, else RUNNING (the
    clock's end and the inlet's update, which skips a step that is not RUNNING, ask it alike)."""
    if min(cfl * status[DT], dt_viscous) < dt_floor:
        return COLLAPSED
    return BAD_STEP if status[BAD] < 1e29 else RUNNING


@cuda.jit(device=True)
def cell_of(x, y, gx0, gy0, inv_cell, ncx, ncy):
    """(cx, cy) of the grid cell holding (x, y), clamped into the grid."""
    cx = int(min(max((x - gx0) * inv_cell, 0.0), ncx - 1.0))
    cy = int(min(max((y - gy0) * inv_cell, 0.0), ncy - 1.0))
    return cx, cy


_pressure_of = device_function(tait_pressure)


@cuda.jit(device=True)
def write_terms(terms, k, rho, rho0, b):
    """Particle k's per-particle terms from its density: P/rho^2 (Tait,
    :func:`sphillway.physics.eos.tait_pressure`) and 1/rho."""
    inv = 1.0 / rho
    terms[PRHO2, k] = _pressure_of(rho, rho0, b) * inv * inv
    terms[INV_RHO, k] = inv


@lru_cache(maxsize=None)
def sort_kernels():
    """The cell-sort kernels (see the module docstring), compiled once."""

    @cuda.jit
    def cell_keys(status, F, ints, gx0, gy0, inv_cell, ncx, ncy, keys, rank, counts, wet, sort_no):
        i = cuda.grid(1)
        if i < live(status):
            if ints[GONE, i] != 0:
                k = ncx * ncy
            else:
                cx, cy = cell_of(F[X, i], F[Y, i], gx0, gy0, inv_cell, ncx, ncy)
                k = cy * ncx + cx
                if ints[KIND, i] != WALL:  # every writer writes the same number: no atomics
                    wet[k] = sort_no
            keys[i] = k
            rank[i] = cuda.atomic.add(counts, k, 1)

    @cuda.jit
    def scan_blocks(m, counts, start, block_sums, status):
        """Exclusive scan within blocks of SCAN_BLOCK counts (Hillis-Steele in shared memory)."""
        if status[HALT] != RUNNING:  # (the whole grid returns: no barrier waits)
            return
        sm = cuda.shared.array(SCAN_BLOCK, int32)
        t = cuda.threadIdx.x
        k = cuda.grid(1)
        v = counts[k] if k < m else 0
        sm[t] = v
        cuda.syncthreads()
        d = 1
        while d < SCAN_BLOCK:
            a = sm[t - d] if t >= d else 0
            cuda.syncthreads()
            sm[t] += a
            cuda.syncthreads()
            d *= 2
        if k < m:
            start[k] = sm[t] - v
        if t == SCAN_BLOCK - 1:
            block_sums[cuda.blockIdx.x] = sm[t]

    @cuda.jit
    def scan_totals(nb, block_sums, m, start, status):
        """Exclusive scan of the block sums (one block, a chunk a thread); start[m] = total."""
        if status[HALT] != RUNNING:
            return
        sm = cuda.shared.array(SCAN_BLOCK, int32)
        t = cuda.threadIdx.x
        chunk = (nb + SCAN_BLOCK - 1) // SCAN_BLOCK
        lo = t * chunk
        hi = min(lo + chunk, nb)
        s = 0
        for k in range(lo, hi):
            s += block_sums[k]
        sm[t] = s
        cuda.syncthreads()
        if t == 0:
            run = 0
            for k in range(SCAN_BLOCK):
                c = sm[k]
                sm[k] = run
                run += c
            start[m] = run
        cuda.syncthreads()
        run = sm[t]
        for k in range(lo, hi):
            c = block_sums[k]
            block_sums[k] = run
            run += c

    @cuda.jit
    def add_offsets(m, block_sums, start, counts, status):
        k = cuda.grid(1)
        if k < m and status[HALT] == RUNNING:
            start[k] += block_sums[k // SCAN_BLOCK]
            counts[k] = 0

    @cuda.jit
    def place(status, keys, rank, start, order):
        i = cuda.grid(1)
        if i < live(status):
            order[start[keys[i]] + rank[i]] = i

    @cuda.jit
    def sort_cells(ncells, start, order, status):
        """Insertion sort of each cell's entries by previous index (a handful a cell)."""
        c = cuda.grid(1)
        if c < ncells and status[HALT] == RUNNING:
            lo = start[c]
            for a in range(lo + 1, start[c + 1]):
                v = order[a]
                b = a - 1
                while b >= lo and order[b] > v:
                    order[b + 1] = order[b]
                    b -= 1
                order[b + 1] = v

    @cuda.jit
    def gather(status, start, ncells, order, F_from, F_to, I_from, I_to, terms, rho0, b, with_terms):
        """The kept particles (those before the removed ones' cell) in cell order; their count
        into status[COUNT], none flagged gone; ``with_terms``: with their per-particle terms
        (:func:`particle_terms_kernel`'s, fused here where the sorted state is the one the first
        stage takes its rates at: no Shepard filter or mDBC after the sort)."""
        if status[HALT] != RUNNING:
            return
        k = cuda.grid(1)
        n = start[ncells]
        if k == 0:
            status[COUNT] = n
            status[PENDING] = 0.0
        if k < n:
            o = order[k]
            for r in range(FLOAT_ROWS):
                F_to[r, k] = F_from[r, o]
            for r in range(INT_ROWS - 1):
                I_to[r, k] = I_from[r, o]
            I_to[GONE, k] = 0
            if with_terms:
                write_terms(terms, k, F_from[RHO, o], rho0, b)

    return cell_keys, scan_blocks, scan_totals, add_offsets, place, sort_cells, gather


FASTEST = 5  # the fastest-fluid reduction's result: fluid count, speed (m/s), x, y (m), rho (kg/m^3)


@lru_cache(maxsize=None)
def fastest_kernels():
    """The fluid count and the fastest fluid particle (the flow watch's figures) reduced on the
    device: each block's in shared memory (``block_fastest``, into 3 x blocks: speed^2, index,
    count), then one thread over the blocks (``fastest``, into a 5-number result, the one copy
    to the host). Ties go to the lower index, as the CPU's loop keeps its first."""
    @cuda.jit
    def block_fastest(n, F, ints, best):
        s2 = cuda.shared.array(BLOCK, float64)
        at = cuda.shared.array(BLOCK, float64)
        count = cuda.shared.array(BLOCK, float64)
        t = cuda.threadIdx.x
        i = cuda.grid(1)
        s2[t], at[t], count[t] = -1.0, -1.0, 0.0
        if i < n and ints[KIND, i] == FLUID and ints[GONE, i] == 0:
            s2[t] = F[U, i] * F[U, i] + F[V, i] * F[V, i]
            at[t] = i
            count[t] = 1.0
        cuda.syncthreads()
        half = BLOCK // 2
        while half > 0:
            if t < half:
                b = t + half
                if s2[b] > s2[t] or (s2[b] == s2[t] and 0.0 <= at[b] < at[t]):
                    s2[t], at[t] = s2[b], at[b]
                count[t] += count[b]
            cuda.syncthreads()
            half //= 2
        if t == 0:
            k = cuda.blockIdx.x
            best[0, k], best[1, k], best[2, k] = s2[0], at[0], count[0]

    @cuda.jit
    def fastest(nb, best, F, out):
        if cuda.grid(1) != 0:
            return
        s2, at, count = -1.0, -1.0, 0.0
        for k in range(nb):
            count += best[2, k]
            if best[1, k] >= 0.0 and (best[0, k] > s2 or (best[0, k] == s2 and best[1, k] < at)):
                s2, at = best[0, k], best[1, k]
        out[0] = count
        if at >= 0.0:
            i = int(at)
            out[1], out[2], out[3], out[4] = math.sqrt(s2), F[X, i], F[Y, i], F[RHO, i]
        else:
            out[1], out[2], out[3], out[4] = 0.0, math.nan, math.nan, math.nan

    return block_fastest, fastest


@lru_cache(maxsize=None)
def copy_columns_kernel():
    """The first n columns of a float and an int block into larger ones (the blocks' growth)."""
    @cuda.jit
    def copy_columns(n, F_from, F_to, I_from, I_to):
        i = cuda.grid(1)
        if i < n:
            for r in range(FLOAT_ROWS):
                F_to[r, i] = F_from[r, i]
            for r in range(INT_ROWS):
                I_to[r, i] = I_from[r, i]

    return copy_columns


@lru_cache(maxsize=None)
def shepard_kernel(kernel):
    """Shepard density filter (:mod:`sphillway.physics.filters`) as a gather over fluid
    neighbours; writes the whole block ``F_to`` (the filtered state)."""
    w_of = device_function(kernel.value)
    terms = device_function(shepard_terms)

    @cuda.jit
    def shepard(status, F, ints, start, gx0, gy0, inv_cell, ncx, ncy, r2max, h, F_to):
        i = cuda.grid(1)
        if i < live(status):
            for r in range(FLOAT_ROWS):
                F_to[r, i] = F[r, i]
            if ints[KIND, i] == FLUID:
                inv_h = 1.0 / h
                w0 = w_of(0.0, h)
                xi = F[X, i]
                yi = F[Y, i]
                num, den = terms(w0, F[M, i], F[RHO, i])
                cx, cy = cell_of(xi, yi, gx0, gy0, inv_cell, ncx, ncy)
                for yy in range(max(cy - 1, 0), min(cy + 2, ncy)):
                    row = yy * ncx
                    for j in range(start[row + max(cx - 1, 0)], start[row + min(cx + 1, ncx - 1) + 1]):
                        if j == i or ints[KIND, j] == WALL:  # inlet buffer particles count as fluid
                            continue
                        dx = xi - F[X, j]
                        dy = yi - F[Y, j]
                        r2 = dx * dx + dy * dy
                        if r2 >= r2max:
                            continue
                        a_num, a_den = terms(w_of(math.sqrt(r2) * inv_h, h), F[M, j], F[RHO, j])
                        num += a_num
                        den += a_den
                F_to[RHO, i] = num / den

    return shepard


@lru_cache(maxsize=None)
def mdbc_kernel(kernel, slip: str = "none", floor: str = "none"):
    """mDBC wall densities (and, with a slip option, velocities; :mod:`sphillway.boundaries.mdbc`)
    in the block ``F``, in place: a wall particle's ghost point x_b + (ghost_dx, ghost_dy), the
    first-order fit over the fluid (and inlet buffer) within 2h of it in the 3 x 3 cells around
    the ghost's cell (:mod:`sphillway.physics.ghost_fit`, the CPU's functions), extrapolated
    back, at least the floor of ``floor``; with no fluid there the wall keeps its density
    (``floor = "dbc"``: takes its DBC density)."""
    w_of = device_function(kernel.value)
    f_of = device_function(kernel.grad_factor)
    add = device_function(fit_add)
    finish = device_function(wall_from_fit)  # the CPU pass's own finish
    slip_code = MDBC_SLIPS.index(slip)
    floor_code = MDBC_FLOORS.index(floor)

    @cuda.jit
    def mdbc(status, F, ints, start, gx0, gy0, inv_cell, ncx, ncy, h, rho0):
        i = cuda.grid(1)
        if i < live(status) and ints[KIND, i] == WALL:
            inv_h = 1.0 / h
            reach2 = 4.0 * h * h
            gx = F[X, i] + F[GHOST_DX, i]
            gy = F[Y, i] + F[GHOST_DY, i]
            sums = cuda.local.array(FIT_SUMS, float64)
            for k in range(FIT_SUMS):
                sums[k] = 0.0
            cx, cy = cell_of(gx, gy, gx0, gy0, inv_cell, ncx, ncy)
            for yy in range(max(cy - 1, 0), min(cy + 2, ncy)):
                row = yy * ncx
                for j in range(start[row + max(cx - 1, 0)], start[row + min(cx + 1, ncx - 1) + 1]):
                    if ints[KIND, j] == WALL:
                        continue
                    ex = F[X, j] - gx
                    ey = F[Y, j] - gy
                    d2 = ex * ex + ey * ey
                    if d2 < reach2:
                        q = math.sqrt(d2) * inv_h
                        add(sums, ex, ey, w_of(q, h), f_of(q, h), F[M, j], F[RHO, j], F[U, j], F[V, j], h)
            F[RHO, i], F[U, i], F[V, i] = finish(sums, h, F[RHO, i], F[U, i], F[V, i], ints[GROUP, i] >= 0,
                                                 F[GHOST_DX, i], F[GHOST_DY, i], F[DBC_RHO, i], rho0, slip_code,
                                                 floor_code)

    return mdbc




@cuda.jit(device=True)
def near_fluid(wet, sort_no, cx, y_lo, y_hi, ncx):
    """True when a cell of rows y_lo .. y_hi - 1, columns cx - 1 .. cx + 1 holds fluid (its
    ``wet`` stamp is this sort's number, :func:`sort_kernels`)."""
    for yy in range(y_lo, y_hi):
        for xx in range(max(cx - 1, 0), min(cx + 2, ncx)):
            if wet[yy * ncx + xx] == sort_no:
                return True
    return False


@lru_cache(maxsize=None)
def particle_terms_kernel():
    """P/rho^2 (Tait, :func:`sphillway.physics.eos.tait_pressure`) and 1/rho of each
    particle of ``F``, into ``terms`` (2 x n; :func:`write_terms`)."""

    @cuda.jit
    def particle_terms(status, F, rho0, b, terms):
        i = cuda.grid(1)
        if i < live(status):
            write_terms(terms, i, F[RHO, i], rho0, b)

    return particle_terms


@lru_cache(maxsize=None)
def clock_kernels():
    """The clock the device keeps in the status block (issue 29 item 2), so that the host can
    queue several steps and read the status once after them (one thread each):

    * ``begin`` (a step's first launch): the step of the queue's first (``s`` = 0) is the host's
      (t, dt, t_new: the host landed it on its schedule; with the particle count where the host
      set the state, ``count`` >= 0, and a resumed run's step sizes, ``known`` >= 0); a later one starts where the last
      ended, with the dt the last one's corrector reduced, shortened to land on ``target`` by
      the host's own rule (:func:`sphillway.solver.timestep.step_towards`); then the step's reductions reset (the corrector's dt limit,
      outflow and first bad particle), the predictor's half step and the update's weights (ab3:
      :func:`sphillway.solver.integrators.step_weights` of the two steps before, else dt, 0, 0).
      A target within 1e-9 dt ends the queue there (the host's next step goes on to the next).
    * ``end`` (a step's last launch): the next dt, min(cfl x the reduced limit, dt_viscous);
      under ``dt_floor`` the queue halts COLLAPSED, with a bad particle BAD_STEP (the host
      raises, with the step's time and place); else the step's record (dt, end time, removed
      and their mass, particles after it), the clock moved on, and LANDED if it landed."""
    weights = device_function(step_weights)
    towards = device_function(step_towards)

    @cuda.jit
    def begin(status, s, t0, dt0, t_new0, target, ab3, count, prev, prev2, known):
        if cuda.grid(1) != 0:
            return
        lands = 0.0
        if s == 0:
            status[HALT] = RUNNING
            status[DONE] = 0.0
            if count >= 0:  # the host set the state
                status[COUNT] = count
                status[PENDING] = 0.0
            if known >= 0:  # a resumed run's step sizes
                status[PREV_DT], status[PREV2_DT], status[KNOWN] = prev, prev2, known
            t, dt, t_new = t0, dt0, t_new0
        else:
            if status[HALT] != RUNNING:
                return
            t = status[T]
            if target - t <= 1e-9 * status[DT_NEXT]:
                status[HALT] = LANDED
                return
            dt, t_new, landing = towards(t, status[DT_NEXT], target)
            lands = 1.0 if landing else 0.0
        status[DT] = 1e30  # the step's reductions (the corrector's), reset
        status[REMOVED] = 0.0
        status[REMOVED_MASS] = 0.0
        status[BAD] = 1e30
        status[T] = t
        status[STEP_DT] = dt
        status[T_NEW] = t_new
        status[HALF_DT] = 0.5 * dt
        status[LANDS] = lands
        if ab3:
            status[W0], status[W1], status[W2] = weights(dt, status[PREV_DT], status[PREV2_DT], int(status[KNOWN]))
        else:
            status[W0], status[W1], status[W2] = dt, 0.0, 0.0

    @cuda.jit
    def end(status, s, cfl, dt_viscous, dt_floor, records_at):
        if cuda.grid(1) != 0 or status[HALT] != RUNNING:
            return
        status[DT_NEXT] = min(cfl * status[DT], dt_viscous)
        failed = verdict(status, cfl, dt_viscous, dt_floor)
        if failed != RUNNING:
            status[HALT] = failed
            return
        dt = status[STEP_DT]
        status[PENDING] += status[REMOVED]  # (the inlet's update adds those it flags itself)
        r = records_at + RECORD * s
        status[r] = dt
        status[r + 1] = status[T_NEW]
        status[r + 2] = status[REMOVED]
        status[r + 3] = status[REMOVED_MASS]
        status[r + 4] = status[COUNT] - status[PENDING]
        status[T] = status[T_NEW]
        status[PREV2_DT] = status[PREV_DT]
        status[PREV_DT] = dt
        status[KNOWN] = min(status[KNOWN] + 1.0, 2.0)
        status[DONE] = s + 1.0
        if status[LANDS] != 0.0:
            status[HALT] = LANDED

    return begin, end


@lru_cache(maxsize=None)
def kept_predictor_kernel():
    """pec's predictor (:class:`sphillway.solver.integrators.PredictEvaluateCorrect`), no evaluation:
    ``out = base + c * (the rates kept in base's rate rows)`` through the CPU's
    :func:`~sphillway.solver.integrators.particle_update` (moving walls displaced by c times, and
    taking, their midpoint velocity); every other row passes through (c: the clock's half
    step, :func:`clock_kernels`)."""
    update = device_function(particle_update)

    @cuda.jit
    def kept_predictor(base, out, ints, rho0, motion, status):
        i = cuda.grid(1)
        n = live(status)
        c = status[HALF_DT]
        if i < n:
            g = ints[GROUP, i]
            gm = max(g, 0)
            nx, ny, nu, nv, nrho = update(ints[KIND, i], g >= 0, c, base[X, i], base[Y, i], base[U, i], base[V, i],
                                          base[RHO, i], base[U, i], base[V, i], base[RATE_AX, i], base[RATE_AY, i],
                                          base[RATE_DRHO, i], base[RATE_XU, i], base[RATE_XV, i], motion[MID_U, gm],
                                          motion[MID_V, gm], motion[MID_U, gm], motion[MID_V, gm], rho0)
            out[X, i] = nx
            out[Y, i] = ny
            out[U, i] = nu
            out[V, i] = nv
            out[RHO, i] = nrho
            for r in range(M, FLOAT_ROWS):
                out[r, i] = base[r, i]

    return kept_predictor


@lru_cache(maxsize=None)
def stage_kernel(kernel, laminar, sps, artificial, xsph, correction, diffusion, corrector: bool,
                 mdbc: bool = False, keep_rates: bool = False, adams_bashforth: bool = False, shifting=None,
                 free_slip: bool = False, single: bool = False):
    """One predictor-corrector stage for one choice of kernel and optional terms (compiled
    in or out, as :func:`sphillway.physics.rates.compiled_rates` does).

    ``base`` is the state at the start of the step (positions for the pair test, masses,
    the values the update starts from), ``cur`` the state the rates are taken at (``base``
    in the predictor, the half step in the corrector), ``terms`` its per-particle P/rho^2 and
    1/rho (:func:`particle_terms_kernel`, or the gather's); the stage writes
    ``out = base + c * rates``, the new SPS stress and, in the corrector, the status. The
    step's numbers come from the clock in the status block (:func:`clock_kernels`): the
    particle count, c (the half step in the predictor, the update's first weight in the
    corrector: dt, or ab3's w0), ab3's w1 and w2, the step ``step_dt``.
    Moving walls are displaced by c times their midpoint velocity and take the velocity of
    the stage's end time (``motion``, 4 x groups); with ``mdbc`` the corrector advances the
    walls' DBC densities (:mod:`sphillway.boundaries.mdbc`); with ``keep_rates`` (pec) the
    corrector writes its rates into the rate rows, else they pass through. With
    ``adams_bashforth`` (ab3, a corrector with ``cur`` = ``base``) the update is AB3's with
    the weights (c, w1, w2) (c = w0) over the step ``step_dt``, shifting the rate rows. With
    ``shifting`` (a corrector's; :mod:`sphillway.physics.shifting`) a fluid particle's new
    position is shifted by its concentration gradient at the stage's positions and its new
    velocity over ``step_dt``, as the CPU backend's step ends. ``free_slip``: wall pairs without
    viscous terms, as on the CPU. A wall particle with no fluid in its 3 x 3 cells (no cell
    stamped ``wet`` with this step's ``sort_no``, :func:`sort_kernels`) has no pair: it skips the
    cell walk, which leaves its sums zero as the walk would.

    ``single`` (``pair_precision = "float32"``, issue 29 item 3): the pair arithmetic in float32,
    as the CPU pass's variant (:func:`sphillway.physics.rates.compiled_rates`): each pair's
    differences of position, velocity and density (from rho0) taken in the state's float64 and
    rounded once (:func:`~sphillway.core.compiled.pair_float`), the kernel, the pair terms, the
    diffusion and the shifting terms compiled in float32 from the same source
    (:func:`~sphillway.core.compiled.single_precision`), their products with the masses summed in
    float64; the particle's finish, its update and the state stay float64."""
    precision = single_precision if single else (lambda function: function)
    w_of = device_function(precision(kernel.value))
    f_of = device_function(precision(kernel.grad_factor))
    pair_terms = device_function(precision(pair_contribution))
    wall_terms = device_function(precision(pair_continuity))
    diffusion_terms = device_function(precision(diffusion_pair))
    pf = device_function(precision(pair_float))
    finish = device_function(particle_finish)
    update = device_function(particle_update)
    ab3_update = device_function(adams_bashforth_update)
    clamped = device_function(wall_density)
    dt_limit = device_function(particle_dt)
    leaves = device_function(in_outlet)
    bad = device_function(bad_code)
    (use_lam, use_sps, use_art, use_xsph, use_corr, use_diff,
     nu0, cs, ci, alpha, eps, min_sum, delta, hydro) = term_constants(laminar, sps, artificial, xsph, correction,
                                                                       diffusion)
    if single:  # the pair terms' constants in the pair arithmetic's float
        alpha, nu0 = np.float32(alpha), np.float32(nu0)
    use_w = use_xsph or use_corr  # the kernel value is needed
    use_shift = shifting is not None and corrector
    shift_a, shift_fst = (shifting.coefficient, shifting.surface_threshold) if use_shift else (0.0, 0.0)
    pair_shift = device_function(precision(shifting_pair))
    displacement = device_function(shift_displacement)

    @cuda.jit
    def stage(base, cur, terms, out, ints, start, gx0, gy0, inv_cell, ncx, ncy, r2max, wet, sort_no,
              h, dl, c0, rho0, b, gravity, motion,
              status, limit, box, outlet, floor_x, floor_y, floor_x0, floor_inv_bin, floor_lowest,
              depth, rho_lo, rho_hi, speed2_max):
        i = cuda.grid(1)
        n = live(status)
        step_dt = status[STEP_DT]  # the clock's (clock_kernels): c the update's step, w1 w2 ab3's
        c = status[W0] if corrector else status[HALF_DT]
        w1 = status[W1]
        w2 = status[W2]
        lim = 1e30
        if i < n:
            inv_h = 1.0 / h
            eta2 = 0.01 * h * h
            dhc = delta * h * c0  # the diffusion's delta h c0
            fluid_i = ints[KIND, i] == FLUID
            buffer_i = ints[KIND, i] == BUFFER
            acts_i = fluid_i or buffer_i  # a buffer particle takes the pair terms as fluid, then discards them
            bxi = base[X, i]
            byi = base[Y, i]
            xi = cur[X, i]
            yi = cur[Y, i]
            ui = cur[U, i]
            vi = cur[V, i]
            rhoi = cur[RHO, i]
            mi = base[M, i]
            sxi = cur[SXX, i]
            sxyi = cur[SXY, i]
            syi = cur[SYY, i]
            pi2 = terms[PRHO2, i]
            fx = 0.0
            fy = 0.0
            dr = 0.0
            xs_u = 0.0
            xs_v = 0.0
            sh = mi * terms[INV_RHO, i] * w_of(0.0, h)
            a11 = 0.0
            a12 = 0.0
            a21 = 0.0
            a22 = 0.0
            vmax = 0.0
            sgx = 0.0
            sgy = 0.0
            sdiv = 0.0
            hp = pf(h)  # the pair arithmetic's inputs (float32 with ``single``)
            inv_hp = pf(inv_h)
            eta2p = pf(eta2)
            c0p = pf(c0)
            rho0p = pf(rho0)
            bp = pf(b)
            gp = pf(gravity)
            rhoip = pf(rhoi)
            rdi = pf(rhoi - rho0)  # density differences from these: exact in float32
            pi2p = pf(pi2)
            cx, cy = cell_of(bxi, byi, gx0, gy0, inv_cell, ncx, ncy)
            y_lo, y_hi = max(cy - 1, 0), min(cy + 2, ncy)
            if not acts_i and not near_fluid(wet, sort_no, cx, y_lo, y_hi, ncx):
                y_hi = y_lo  # a dry wall: no pair, its sums stay zero
            for yy in range(y_lo, y_hi):
                row = yy * ncx
                for j in range(start[row + max(cx - 1, 0)], start[row + min(cx + 1, ncx - 1) + 1]):
                    fluid_j = ints[KIND, j] != WALL  # fluid or inlet buffer
                    if j == i or not (acts_i or fluid_j):
                        continue
                    dx = pf(xi - cur[X, j])
                    dy = pf(yi - cur[Y, j])
                    r2 = dx * dx + dy * dy
                    if r2 >= r2max:  # beyond the pair radius now, as on the CPU
                        continue
                    q = math.sqrt(r2) * inv_hp
                    f = f_of(q, hp)
                    du = pf(ui - cur[U, j])
                    dv = pf(vi - cur[V, j])
                    mj = base[M, j]
                    if not acts_i:  # a wall particle takes the continuity sum, the signal speed and, from
                        cf, mu = wall_terms(f, dx, dy, du, dv, hp, eta2p)  # fluid, the diffusion (physics.diffusion)
                        dr += mj * cf
                        if use_diff:
                            dr += dhc * mj * terms[INV_RHO, j] * diffusion_terms(f, r2, eta2p, rdi,
                                                                                 pf(cur[RHO, j] - rho0), dy,
                                                                                 rho0p, bp, gp, hydro)
                        vmax = max(vmax, mu)
                        continue
                    w = w_of(q, hp) if use_w else pf(0.0)
                    volj = mj * terms[INV_RHO, j]
                    cf, px, py, xw, mu, gxx, gxy, gyx, gyy = pair_terms(
                        f, w, dx, dy, du, dv, rhoip, pf(cur[RHO, j]), pi2p, pf(terms[PRHO2, j]),
                        pf(sxi + cur[SXX, j]), pf(sxyi + cur[SXY, j]), pf(syi + cur[SYY, j]), not fluid_j, fluid_j,
                        hp, eta2p, c0p, alpha, nu0, use_art, use_lam, use_sps, use_xsph, free_slip)
                    dr += mj * cf
                    if use_diff and fluid_j:
                        dr += dhc * volj * diffusion_terms(f, r2, eta2p, rdi, pf(cur[RHO, j] - rho0), dy, rho0p, bp,
                                                           gp, hydro)
                    vmax = max(vmax, mu)
                    fx += mj * px
                    fy += mj * py
                    if use_xsph:
                        xs_u -= mj * xw * du
                        xs_v -= mj * xw * dv
                    if use_corr:
                        sh += volj * w
                    if use_sps:
                        a11 += volj * gxx
                        a12 += volj * gxy
                        a21 += volj * gyx
                        a22 += volj * gyy
                    if use_shift:
                        gcx, gcy, gd = pair_shift(f, dx, dy, r2)
                        sgx += volj * gcx
                        sgy += volj * gcy
                        sdiv += volj * gd
            t1 = 0.0
            t2 = 0.0
            t3 = 0.0
            if acts_i:
                fx, fy, xs_u, xs_v, t1, t2, t3 = finish(fx, fy, xs_u, xs_v, sh, a11, a12, a21, a22, rhoi, gravity,
                                                        eps, dl, use_corr, min_sum, use_sps, cs, ci)
            g = ints[GROUP, i]
            kind = ints[KIND, i]
            gm = max(g, 0)
            if adams_bashforth:
                nx, ny, nu, nv, nrho = ab3_update(kind, g >= 0, step_dt, c, w1, w2, bxi, byi, ui, vi, rhoi,
                                                  fx, fy, dr, xs_u, xs_v, base[RATE_AX, i], base[RATE_AY, i],
                                                  base[RATE_DRHO, i], base[RATE2_AX, i], base[RATE2_AY, i],
                                                  base[RATE2_DRHO, i], motion[MID_U, gm], motion[MID_V, gm],
                                                  motion[END_U, gm], motion[END_V, gm], rho0)
            else:
                nx, ny, nu, nv, nrho = update(kind, g >= 0, c, bxi, byi, base[U, i], base[V, i], base[RHO, i],
                                              ui if corrector else base[U, i], vi if corrector else base[V, i],
                                              fx, fy, dr, xs_u, xs_v, motion[MID_U, gm], motion[MID_V, gm],
                                              motion[END_U if corrector else MID_U, gm],
                                              motion[END_V if corrector else MID_V, gm], rho0)
            # walls inside the outlet rest at rho0 (boundaries.outflow.rest_walls)
            resting = corrector and kind == WALL and leaves(nx, ny, outlet[0], outlet[1], outlet[2], outlet[3])
            if resting:
                nrho = rho0
            if use_shift and fluid_i:
                sx, sy = displacement(sgx, sgy, sdiv, nu, nv, step_dt, h, shift_a, shift_fst)
                nx += sx
                ny += sy
            out[X, i] = nx
            out[Y, i] = ny
            out[U, i] = nu
            out[V, i] = nv
            out[RHO, i] = nrho
            out[M, i] = mi
            out[SXX, i] = t1
            out[SXY, i] = t2
            out[SYY, i] = t3
            out[GHOST_DX, i] = base[GHOST_DX, i]
            out[GHOST_DY, i] = base[GHOST_DY, i]
            dbc = base[DBC_RHO, i]
            if mdbc and corrector and kind == WALL:  # the wall's DBC density over the step (boundaries.mdbc)
                dbc = clamped(dbc + (step_dt if adams_bashforth else c) * dr, rho0)
            out[DBC_RHO, i] = rho0 if resting else dbc
            if adams_bashforth:  # the history shifted: RATE2 <- RATE <- this evaluation's
                out[RATE2_AX, i] = base[RATE_AX, i]
                out[RATE2_AY, i] = base[RATE_AY, i]
                out[RATE2_DRHO, i] = base[RATE_DRHO, i]
                out[RATE_AX, i] = fx
                out[RATE_AY, i] = fy
                out[RATE_DRHO, i] = dr
                out[RATE_XU, i] = base[RATE_XU, i]
                out[RATE_XV, i] = base[RATE_XV, i]
            elif keep_rates and corrector:  # the rates of the step's one evaluation, for the next predictor
                out[RATE_AX, i] = fx
                out[RATE_AY, i] = fy
                out[RATE_DRHO, i] = dr
                out[RATE_XU, i] = xs_u
                out[RATE_XV, i] = xs_v
                for r in range(RATE2_AX, FLOAT_ROWS):
                    out[r, i] = base[r, i]
            else:
                for r in range(RATE_AX, FLOAT_ROWS):
                    out[r, i] = base[r, i]
            if corrector:
                lim = dt_limit(fx, fy, vmax, fluid_i, h, c0)
                limit[i] = lim
                gone = 0
                if fluid_i and leaves(nx, ny, outlet[0], outlet[1], outlet[2], outlet[3]):
                    gone = 1
                    cuda.atomic.add(status, REMOVED, 1.0)
                    cuda.atomic.add(status, REMOVED_MASS, mi)
                elif bad(nx, ny, nu, nv, nrho, fluid_i, box[0], box[1], box[2], box[3], floor_x,
                         floor_y, floor_x0, floor_inv_bin, floor_lowest, depth, rho_lo, rho_hi, speed2_max) != 0:
                    cuda.atomic.min(status, BAD, float64(i))
                ints[GONE, i] = gone
        if corrector:  # block minimum of the dt limits, one atomic a block
            sm = cuda.shared.array(BLOCK, float64)
            t = cuda.threadIdx.x
            sm[t] = lim
            cuda.syncthreads()
            s = BLOCK // 2
            while s > 0:
                if t < s:
                    sm[t] = min(sm[t], sm[t + s])
                cuda.syncthreads()
                s //= 2
            if t == 0:
                cuda.atomic.min(status, DT, sm[0])

    return stage

