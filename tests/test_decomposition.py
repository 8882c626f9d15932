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
    with pytest.raises(DecompositionError, match=r"takes at most 12 ranks \(mpirun -n 12\)"):
        slab_bounds(x, 40, h=0.01)  # slabs of 0.025 m < 4 x 0.02 m
    slab_bounds(x, 12, h=0.01)


def test_a_slab_narrower_than_its_halo_is_refused():
    """With mDBC the halo (~28 dx) is wider than the 4 supports (~10 dx) a slab needs: halos
    go to the adjacent ranks only, so every slab must be at least a halo wide, or a rank
    would miss particles two slabs away. 8 slabs of 0.125 m: allowed for a halo of 0.1 m,
    refused for 0.19 m with the most ranks that fit (5 slabs of 0.2 m)."""
    x = np.linspace(0.0, 1.0, 10001)
    slab_bounds(x, 8, h=0.01, halo=0.1)
    with pytest.raises(DecompositionError, match=r"8 ranks: a slab would be 0.125 m wide, under its halo \(0.19 m.*"
                                                 r"at most 5 ranks"):
        slab_bounds(x, 8, h=0.01, halo=0.19)
    slab_bounds(x, 5, h=0.01, halo=0.19)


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


def test_the_cluster_projection_model_on_a_uniform_line():
    """The projection's parts against hand arithmetic: the busiest slab and the one-sided
    halo of a uniform line, one rank = compute only, the slab rule's largest rank count."""
    from sphillway.parallel.projection import MeasuredCosts, most_ranks, project, slabs_of, step_seconds
    x = np.linspace(0.0, 10.0, 100001)[:-1]  # 10^4 particles a metre
    slabs = slabs_of(x, 4, h=0.01, halo_width=0.05)
    assert slabs.n_max == 25000 and abs(slabs.n_halo - 500) <= 1
    costs = MeasuredCosts(t_pp=5e-7, t_fixed=2e-3, c_copy=1e-7, bytes_per_particle=100.0, thread_efficiency=0.8)
    one = step_seconds(costs, slabs_of(x, 1, 0.01, 0.05), 1, latency=2e-6, bandwidth=1e10)
    assert one["total"] == pytest.approx(2e-3 + 5e-7 * 100000)
    four = step_seconds(costs, slabs, 1, latency=2e-6, bandwidth=1e10)
    assert four["own"] == pytest.approx(2e-3 + 5e-7 * 25000)
    assert four["halo"] == pytest.approx(5e-7 * 1000, rel=1e-2)  # the halo from both sides, stepped too
    assert four["copies"] == pytest.approx(1e-7 * 26000, rel=1e-3)
    assert four["latency"] == pytest.approx(3 * 2 * 2e-6) and four["transfer"] == pytest.approx(2 * 500 * 100 / 1e10, rel=1e-2)
    top = most_ranks(x, 0.01, 1000)
    slab_bounds(x, top, 0.01)
    with pytest.raises(DecompositionError):
        slab_bounds(x, top + 1, 0.01)
    hybrid = project(costs, x, 0.01, 0.05, steps=1e6, cores=4 * top, latency=2e-6, bandwidth=1e10)
    assert hybrid["ranks"] == top and hybrid["threads"] == 4  # cores beyond the slab rule go to threads
    assert project(costs, x, 0.01, 0.05, 1e6, 4 * top + 1, 2e-6, 1e10)["threads"] == 5
