"""Slabs along the flow (x): where each rank's domain begins and ends, when to move the
bounds, and which particles cross them.

* **Bounds by particle counts**: rank r owns [b_r, b_r+1) with b_0 = -inf, b_N = +inf and the
  inner bounds at the r/N quantiles of the particles' x, so that every rank steps about the
  same number of particles (the cost of a step is proportional to it; DESIGN §8).
* **Rebalancing rule**: the bounds are recomputed when the busiest rank holds more than
  ``REBALANCE_AT`` = 1.2 times the mean count (checked every step from the counts the step's
  gather brings); where the bounds could not balance (the inlet's slab below), when a rank
  holds 0.2 times the mean more than the bounds gave it. The flows move from the reservoir to the chute, so fixed bounds would leave the
  upstream ranks with the water's start and the downstream ranks idle.
* **A slab is at least** ``MIN_SLAB_SUPPORTS`` = 4 kernel supports (2h) wide, and at least
  as wide as the halo (with mDBC the halo carries the ghosts' reach, ~28 dx), so a halo only
  reaches the adjacent ranks; more ranks than that allows is refused before the run starts,
  naming the most the case takes, and a rebalance that would break it keeps the old bounds.
* **Halo**: a rank receives every particle within ``width`` of its slab (the neighbours'
  particles it needs). With ``width`` = two list radii the halo's inner half has all its own
  neighbours present, so its predictor state is exact and the corrector of the owned
  particles needs no second exchange: one exchange a step, the outer halo computed and
  discarded. The Shepard filter adds one more radius (the inner halo's predictor reads
  filtered densities of particles whose own neighbours must be there): three list radii.
* **The inlet stays on rank 0**: its buffer update reads and changes the particles from the
  buffer's back to its level probe and MLS zone (:attr:`sphillway.boundaries.inlet.Inlet.reach`),
  and numbers the particles it adds. The first inner bound is kept at least one kernel support
  beyond that reach (the particles move far less than that in a step), so one rank holds the
  whole zone and does exactly what one process does; its state goes to the other ranks with
  the step's gather.
* **Migration**: after the step, a particle whose x left the slab goes to the rank that owns
  its new x.
"""
from __future__ import annotations

import numpy as np

from ..core.inputs import CaseError

REBALANCE_AT = 1.2      # max count / mean count above which the bounds move
MIN_SLAB_SUPPORTS = 4   # the narrowest slab, in kernel supports (2h): wider than the halo


class DecompositionError(CaseError):
    """The domain cannot be cut into this many slabs (bad input: too many ranks)."""


def slab_bounds(x: np.ndarray, ranks: int, h: float, first_beyond: float | None = None,
                halo: float = 0.0) -> np.ndarray:
    """The N + 1 bounds (-inf, b_1, ..., b_N-1, +inf) of ``ranks`` slabs at the count
    quantiles of ``x`` (m); with ``first_beyond`` (m), b_1 >= first_beyond + 2h and the other
    slabs share the particles beyond b_1 equally. :class:`DecompositionError` when a slab
    would be narrower than MIN_SLAB_SUPPORTS x 2h or than the ``halo`` width (m), naming the
    most ranks the case takes."""
    bounds, narrow = _bounds(np.asarray(x, float), ranks, h, first_beyond, halo)
    if narrow is None:
        return bounds
    width, narrowest = narrow
    most = most_ranks(x, h, ranks - 1, first_beyond, halo)
    what = (f"its halo ({narrowest:.3g} m, the reach a rank needs of its neighbours)" if halo > MIN_SLAB_SUPPORTS * 2.0 * h
            else f"{MIN_SLAB_SUPPORTS} kernel supports ({narrowest:.3g} m)")
    raise DecompositionError(f"{ranks} ranks: a slab would be {max(width, 0.0):.3g} m wide, under {what}; this "
                             f"case at this dx takes at most {most} rank{'s' if most > 1 else ''} (mpirun -n {most}), "
                             f"more with a finer dx")


def most_ranks(x: np.ndarray, h: float, up_to: int, first_beyond: float | None = None, halo: float = 0.0) -> int:
    """The largest rank count <= ``up_to`` the slab rule allows for these particles (at least 1)."""
    x = np.asarray(x, float)
    lo, hi = 1, max(up_to, 1)
    while lo < hi:  # feasibility is monotone in the rank count
        mid = (lo + hi + 1) // 2
        if _bounds(x, mid, h, first_beyond, halo)[1] is None:
            lo = mid
        else:
            hi = mid - 1
    return lo


def _bounds(x: np.ndarray, ranks: int, h: float, first_beyond, halo: float):
    """(bounds, None) or (bounds, (narrowest slab width, the width allowed)) of slab_bounds."""
    if ranks < 1:
        raise DecompositionError(f"ranks = {ranks}: allowed >= 1")
    inner = np.quantile(x, np.arange(1, ranks) / ranks) if ranks > 1 else np.zeros(0)
    if ranks > 1 and first_beyond is not None and inner[0] < first_beyond + 2.0 * h:
        first = first_beyond + 2.0 * h
        rest = x[x >= first]
        inner = np.concatenate([[first], np.quantile(rest, np.arange(1, ranks - 1) / (ranks - 1))
                                if rest.size else np.full(ranks - 2, first)])
    edges = np.concatenate([[x.min()], inner, [x.max()]])
    widths = np.diff(edges)
    narrowest = max(MIN_SLAB_SUPPORTS * 2.0 * h, halo)
    bounds = np.concatenate([[-np.inf], inner, [np.inf]])
    if ranks > 1 and widths.min() < narrowest:
        return bounds, (float(widths.min()), narrowest)
    return bounds, None


def owner(x: np.ndarray, bounds: np.ndarray) -> np.ndarray:
    """The rank that owns each x: r with bounds[r] <= x < bounds[r + 1]."""
    return np.searchsorted(bounds, np.asarray(x, float), side="right") - 1


def needs_rebalance(counts, given=None) -> bool:
    """True when a rank holds more than (REBALANCE_AT - 1) x the mean count beyond what the
    last bounds ``given`` it (default: the mean, so the busiest rank above REBALANCE_AT x
    the mean); ``given`` matters where the bounds could not balance (the inlet's slab)."""
    counts = np.asarray(counts, float)
    if counts.size < 2:
        return False
    given = np.full(counts.size, counts.mean()) if given is None else np.asarray(given, float)
    return bool(np.max(counts - given) > (REBALANCE_AT - 1.0) * counts.mean())


def halo_for(x: np.ndarray, rank: int, bounds: np.ndarray, width: float) -> dict[int, np.ndarray]:
    """What rank ``rank`` (owning the particles at ``x``) sends as halo: {neighbour rank:
    indices of its particles within ``width`` of that neighbour's slab}. Slabs at least
    ``width`` wide only reach their adjacent ranks."""
    x = np.asarray(x, float)
    out = {}
    if rank > 0:
        out[rank - 1] = np.nonzero(x < bounds[rank] + width)[0]
    if rank + 1 < bounds.size - 1:
        out[rank + 1] = np.nonzero(x >= bounds[rank + 1] - width)[0]
    return out


def migrants(x: np.ndarray, rank: int, bounds: np.ndarray) -> dict[int, np.ndarray]:
    """The particles of rank ``rank`` whose x has left its slab: {new owner: indices}."""
    who = owner(x, bounds)
    return {int(r): np.nonzero(who == r)[0] for r in np.unique(who) if r != rank}
