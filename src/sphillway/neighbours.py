"""Neighbour search: cell list by counting sort, particles reordered by cell, and a
half neighbour list (each pair once, j > i) shared by every term of a time step.

Cells are squares of side ``radius`` >= 2h laid over the particles' bounding box. A
counting sort (O(N)) gives the cell order; every particle array is permuted into it, so the
particles of a cell are contiguous. Because j > i, the pairs of particle i lie in its own
cell and the next one along the row (one contiguous index range), and in the three cells of
the next row (another). The list radius is 2h (1 + skin): the skin keeps the list valid for
the predicted half-step positions; the kernels are zero beyond 2h. Pairs of two wall
particles are not listed: dynamic boundary particles interact with fluid only.

The list also reports its *span*, max (j - i): pair loops that scatter into j split the
particles into chunks at least a span long and run alternate chunks in parallel, so no two
threads write the same particle.

A domain periodic in y (``period`` = its length L from ``y0``; a channel with no ends,
e.g. the Poiseuille case) tiles [y0, y0 + L) with ncy >= 3 rows exactly; the pairs across
the seam are listed by the bottom row's particles (their partners in the top row have the
larger indices), with the minimum-image separation dy - L round(dy / L). Those pairs span
the whole list, so a periodic case's pair loops run as one chunk (serially).
"""
from __future__ import annotations

import logging
import math

import numpy as np
from numba import njit, prange

from .state import WALL, Particles

log = logging.getLogger(__name__)

SKIN = 0.08  # list radius = 2h (1 + SKIN)


@njit(cache=True)
def cell_order(x, y, cell_size, y0, period):
    """Counting sort of particles by cell (row-major, rows along y); with ``period`` > 0 the
    rows tile [y0, y0 + period) (row height period / ncy >= cell_size).

    Returns ``order`` (new[i] = old[order[i]]), ``cell_start`` (length ncells + 1),
    the grid size ``ncx, ncy``, the grid origin and the row height.
    """
    n = x.shape[0]
    xmin = x.min() - 1e-9
    ncx = int((x.max() - xmin) / cell_size) + 1
    if period > 0.0:
        ymin = y0
        ncy = int(period / cell_size)
        row_h = period / ncy
    else:
        ymin = y.min() - 1e-9
        ncy = int((y.max() - ymin) / cell_size) + 1
        row_h = cell_size
    inv = 1.0 / cell_size
    inv_row = 1.0 / row_h
    cell = np.empty(n, np.int64)
    counts = np.zeros(ncx * ncy + 1, np.int64)
    for i in range(n):
        c = min(int((y[i] - ymin) * inv_row), ncy - 1) * ncx + int((x[i] - xmin) * inv)
        cell[i] = c
        counts[c + 1] += 1
    for c in range(ncx * ncy):
        counts[c + 1] += counts[c]
    cell_start = counts.copy()
    order = np.empty(n, np.int64)
    for i in range(n):
        c = cell[i]
        order[counts[c]] = i
        counts[c] += 1
    return order, cell_start, ncx, ncy, xmin, ymin, row_h


@njit(cache=True, fastmath=True, inline="always")
def minimum_image(d, period):
    """The separation ``d`` across a periodic length ``period`` (0: not periodic), brought
    into [-period/2, period/2): d - period round(d / period). Used by every pair loop."""
    if period > 0.0:
        return d - period * math.floor(d / period + 0.5)
    return d


@njit(cache=True, fastmath=True, inline="always")
def _scan(i, xi, yi, wall_i, start, stop, x, y, kind, r2max, period, nbl, count, far):
    """Append to row i of the list the j in [start, stop) closer than sqrt(r2max); pairs
    of two wall particles are left out (no term uses them)."""
    width = nbl.shape[1]
    for j in range(start, stop):
        if wall_i and kind[j] == WALL:
            continue
        dx = xi - x[j]
        dy = minimum_image(yi - y[j], period)
        if dx * dx + dy * dy < r2max:
            if count < width:
                nbl[i, count] = j
            count += 1
            far = j - i
    return count, far


@njit(parallel=True, cache=True, fastmath=True)
def fill_half_list(x, y, kind, cell_start, ncx, ncy, xmin, ymin, cell_size, row_h, period, radius, nbl, nbc):
    """Write the neighbours j > i with |r_ij| < radius of each cell-sorted particle i
    (wall-wall pairs excluded; with ``period`` > 0 the bottom row also lists its partners
    across the seam in the top row).

    Returns (largest count, span = max(j - i)); if the count exceeds the list width the
    caller widens the list and calls again.
    """
    n = x.shape[0]
    width = nbl.shape[1]
    r2max = radius * radius
    inv = 1.0 / cell_size
    inv_row = 1.0 / row_h
    most = 0
    span = 0
    for i in prange(n):
        xi = x[i]
        yi = y[i]
        cx = int((xi - xmin) * inv)
        cy = min(int((yi - ymin) * inv_row), ncy - 1)
        wall_i = kind[i] == WALL
        # own row: the rest of the own cell and the next cell
        stop = cell_start[cy * ncx + min(cx + 1, ncx - 1) + 1]
        count, far = _scan(i, xi, yi, wall_i, i + 1, stop, x, y, kind, r2max, period, nbl, 0, 0)
        # the three cells of the next row, and across the seam those of the top row
        for ry in (cy + 1, ncy - 1 if period > 0.0 and cy == 0 else ncy):
            if ry < ncy:
                row = ry * ncx
                count, far = _scan(i, xi, yi, wall_i, cell_start[row + max(cx - 1, 0)],
                                   cell_start[row + min(cx + 1, ncx - 1) + 1], x, y, kind, r2max, period, nbl,
                                   count, far)
        nbc[i] = min(count, width)
        most = max(most, count)
        span = max(span, far)
    return most, span


@njit(cache=True)
def wrap_periodic(y, y0, period):
    """Bring every coordinate into [y0, y0 + period) (in place)."""
    for i in range(y.shape[0]):
        y[i] = y0 + (y[i] - y0) % period
        if y[i] >= y0 + period:  # (y - y0) % period can round up to period
            y[i] -= period


def chunk_bounds(n: int, span: int, threads: int) -> np.ndarray:
    """Boundaries of 2 x threads equal chunks (fewer if a chunk would be shorter than the
    span), so that a chunk scatters only into itself and the next chunk."""
    chunks = max(1, min(2 * threads, n // max(span + 1, 1)))
    return np.linspace(0, n, chunks + 1).astype(np.int64)


class NeighbourList:
    """Cell list + half neighbour list, rebuilt once per step and used by every term.

    ``update(particles)`` reorders the particles by cell (in place) and fills ``nbl``
    (n x width, int32 indices j > i), ``nbc`` (counts) and ``span``; ``grid`` keeps the cell
    list (cell starts, ncx, ncy, origin x and y, cell width, row height) for searches around
    points that are not particles (the mDBC ghosts).
    """

    def __init__(self, h: float, skin: float = SKIN, width: int = 24, period_y: tuple[float, float] | None = None):
        self.h = h
        self.radius = 2.0 * h * (1.0 + skin)
        self.y0, self.period = period_y if period_y is not None else (0.0, 0.0)
        if self.period and self.period < 3.0 * self.radius:
            raise ValueError(f"periodic length {self.period:g} m: allowed >= 3 neighbour-list radii "
                             f"({3.0 * self.radius:.4g} m at h = {h:.4g} m)")
        self.width = width
        self.nbl = np.empty((0, width), np.int32)
        self.nbc = np.empty(0, np.int32)
        self.span = 0
        self.n = 0

    def update(self, p: Particles) -> None:
        if self.period:
            wrap_periodic(p.y, self.y0, self.period)
        order, cell_start, ncx, ncy, xmin, ymin, row_h = cell_order(p.x, p.y, self.radius, self.y0, self.period)
        p.permute(order)
        self.grid = (cell_start, ncx, ncy, xmin, ymin, self.radius, row_h)
        self.n = p.n
        if self.nbl.shape[0] < p.n:
            self.nbl = np.empty((p.n, self.width), np.int32)
            self.nbc = np.empty(p.n, np.int32)
        while True:
            most, self.span = fill_half_list(p.x, p.y, p.kind, cell_start, ncx, ncy, xmin, ymin,
                                             self.radius, row_h, self.period, self.radius, self.nbl, self.nbc)
            if most <= self.width:
                return
            self.width = int(most * 1.25) + 1
            log.debug("neighbour list widened to %d", self.width)
            self.nbl = np.empty((p.n, self.width), np.int32)

    @property
    def lists(self):
        return self.nbl, self.nbc

    def pairs(self) -> tuple[np.ndarray, np.ndarray]:
        """All listed pairs (i, j), j > i, as two index arrays (for tests and analysis)."""
        n = self.n
        i = np.repeat(np.arange(n), self.nbc[:n])
        mask = np.arange(self.nbl.shape[1])[None, :] < self.nbc[:n, None]
        return i, self.nbl[:n][mask].astype(np.int64)
