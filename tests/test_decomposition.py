"""Slabs along the flow for MPI runs (issue 15, in progress): bounds by counts, the
rebalancing rule, halo and migration sets against brute force."""
import numpy as np
import pytest

from sphillway.parallel.decomposition import (DecompositionError, halo_for, migrants, needs_rebalance, owner,
                                              slab_bounds)


def test_bounds_split_the_particles_evenly_and_cover_the_line():
    rng = np.random.default_rng(0)
    x = np.concatenate([rng.uniform(0, 1, 9000), rng.uniform(1, 10, 1000)])  # crowded upstream
    b = slab_bounds(x, 4, h=0.01)
    counts = np.bincount(owner(x, b), minlength=4)
    assert b[0] == -np.inf and b[-1] == np.inf and np.all(np.diff(b) > 0)
    assert counts.sum() == x.size and counts.max() - counts.min() <= 2
    assert not needs_rebalance(counts)


def test_the_rebalancing_rule():
    assert not needs_rebalance([100, 110, 95, 95])
    assert needs_rebalance([130, 90, 90, 90])  # 130 > 1.2 x 100
    assert not needs_rebalance([500])


def test_too_many_ranks_for_the_slab_width_is_refused():
    x = np.linspace(0.0, 1.0, 10000)
    with pytest.raises(DecompositionError, match="allowed at most about 12 ranks"):
        slab_bounds(x, 40, h=0.01)  # slabs of 0.025 m < 4 x 0.02 m


def test_halo_and_migrants_against_brute_force():
    rng = np.random.default_rng(1)
    x = rng.uniform(0.0, 4.0, 4000)
    b = slab_bounds(x, 4, h=0.02)
    width = 0.1
    for r in range(4):
        mine = x[owner(x, b) == r]
        for nb, idx in halo_for(mine, r, b, width).items():
            lo, hi = b[nb], b[nb + 1]
            want = np.nonzero((mine >= lo - width) & (mine < hi + width))[0]
            assert np.array_equal(np.sort(idx), want)
    moved = x + rng.normal(0.0, 0.05, x.size)
    r = 1
    mine = owner(x, b) == r
    out = migrants(moved[mine], r, b)
    assert all(np.all(owner(moved[mine][idx], b) == dest) for dest, idx in out.items())
    assert sum(len(i) for i in out.values()) == np.count_nonzero(owner(moved[mine], b) != r)


def test_the_first_slab_holds_the_inlet_zone_and_the_rest_share_the_others():
    """The inlet's buffer update reads up to its reach: the first bound lies one support
    (2h) beyond it, the other slabs share what lies beyond equally; the imbalance this
    forces does not trigger a rebalance every step."""
    rng = np.random.default_rng(2)
    x = rng.uniform(0.0, 10.0, 10000)
    b = slab_bounds(x, 4, h=0.01, first_beyond=4.0)
    assert b[1] == pytest.approx(4.02)
    counts = np.bincount(owner(x, b), minlength=4)
    assert counts[1:].max() - counts[1:].min() <= 2 and counts[0] > counts[1]
    assert counts.max() > 1.2 * counts.mean() and not needs_rebalance(counts, given=counts)
    assert needs_rebalance(counts + np.array([0, 600, 0, 0]), given=counts)  # 600 > 0.2 x the mean
    assert slab_bounds(x, 4, h=0.01, first_beyond=1.0)[1] == pytest.approx(np.quantile(x, 0.25))  # not binding
