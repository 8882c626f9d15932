"""Steady-state detection on a hydrograph.

Criterion (documented in docs/analysis.md): the record is cut into blocks of ``block`` s
and each block's mean q_k is taken. The steady window starts at the earliest block from
which every later block mean lies within ``tol`` (relative) of the mean over those blocks,
and it must span at least ``min_blocks`` blocks and a quarter of the record (so that the
last few seconds of a slow ramp do not pass for steady). Without such a window the flow is reported
as not steady and the last third of the record is used, flagged.
"""
from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class SteadyWindow:
    t0: float          # start of the window (s)
    t1: float          # end of the window (s)
    mean: float        # mean over the window
    spread: float      # largest relative deviation of a block mean from ``mean``
    steady: bool       # whether the criterion was met

    def as_dict(self) -> dict:
        return {"t0_s": self.t0, "t1_s": self.t1, "mean": self.mean, "spread": self.spread,
                "steady": self.steady}


def block_means(t: np.ndarray, q: np.ndarray, block: float) -> tuple[np.ndarray, np.ndarray]:
    """(block start times, block means) of the finite samples, blocks of ``block`` s
    ending at the last sample (a partial first block is dropped)."""
    ok = np.isfinite(q)
    t, q = np.asarray(t)[ok], np.asarray(q)[ok]
    if t.size == 0:
        return np.zeros(0), np.zeros(0)
    edges = t[-1] - block * np.arange(int((t[-1] - t[0]) // block) + 1)[::-1]
    starts, means = [], []
    for a, b in zip(edges[:-1], edges[1:]):
        sel = (t > a) & (t <= b)
        if sel.any():
            starts.append(a)
            means.append(q[sel].mean())
    return np.array(starts), np.array(means)


def steady_window(t, q, block: float = 1.0, tol: float = 0.05, min_blocks: int = 2) -> SteadyWindow:
    """The steady window of ``q(t)`` by the criterion of the module docstring (samples
    that are not finite, such as a gauge's first, are left out)."""
    t, q = np.asarray(t, float), np.asarray(q, float)
    t, q = t[np.isfinite(q)], q[np.isfinite(q)]
    starts, means = block_means(t, q, block)
    t_end = float(t[-1]) if t.size else math.nan
    need = max(min_blocks, math.ceil(0.25 * starts.size))
    for i in range(max(starts.size - need + 1, 0)):
        m = means[i:].mean()
        spread = float(np.max(np.abs(means[i:] - m)) / abs(m)) if m else math.inf
        if spread <= tol:
            return SteadyWindow(float(starts[i]), t_end, float(m), spread, True)
    t0 = t_end - (t_end - (t[0] if t.size else 0.0)) / 3.0
    sel = t >= t0
    m = float(q[sel].mean()) if sel.any() else math.nan
    tail = means[starts >= t0 - 1e-9] if starts.size else means
    spread = float(np.max(np.abs(tail - m)) / abs(m)) if tail.size and m else math.nan
    return SteadyWindow(float(t0), t_end, m, spread, False)


def _window_stat(stat, t, values, t0: float, t1: float) -> np.ndarray:
    t = np.asarray(t)
    sel = (t >= t0 - 1e-12) & (t <= t1 + 1e-12)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # all-NaN columns give NaN
        return stat(np.asarray(values, float)[sel], axis=0)


def window_mean(t, values, t0: float, t1: float) -> np.ndarray:
    """Time mean over [t0, t1] of samples (rows of ``values``), ignoring NaN per column."""
    return _window_stat(np.nanmean, t, values, t0, t1)


def window_median(t, values, t0: float, t1: float) -> np.ndarray:
    """Time median over [t0, t1] of samples (rows of ``values``), ignoring NaN per column: the
    statistic of a level gauge, whose samples drop out by a row or more (10-40 mm at dx 0.01 m)
    whenever the surface row's kernel fill dips under 0.5 for a sample (see
    :mod:`sphillway.analysis.rating_curve`), a bias a mean keeps and a median does not."""
    return _window_stat(np.nanmedian, t, values, t0, t1)


def window_std(t, values, t0: float, t1: float) -> np.ndarray:
    """Standard deviation in time over [t0, t1], ignoring NaN per column."""
    return _window_stat(np.nanstd, t, values, t0, t1)
