import numpy as np

from sphillway.neighbours import NeighbourList, chunk_bounds


def test_half_list_matches_brute_force(fluid_patch):
    p = fluid_patch()
    p.kind[::3] = 1  # some wall particles: wall-wall pairs are left out
    nl = NeighbourList(h=0.013)
    before = dict(zip(p.pid, zip(p.x, p.y)))
    nl.update(p)
    # reordering keeps each particle's data together
    assert all(before[k] == (x, y) for k, x, y in zip(p.pid, p.x, p.y))
    i, j = nl.pairs()
    assert np.all(j > i)
    got = set(zip(i.tolist(), j.tolist()))
    d = np.hypot(p.x[:, None] - p.x[None, :], p.y[:, None] - p.y[None, :])
    both_walls = (p.kind[:, None] != 0) & (p.kind[None, :] != 0)
    bi, bj = np.nonzero(np.triu((d < nl.radius) & ~both_walls, k=1))
    assert got == set(zip(bi.tolist(), bj.tolist()))
    assert nl.span == max(j - i)


def test_chunks_longer_than_span():
    b = chunk_bounds(10000, 700, 2)
    assert len(b) == 5 and np.all(np.diff(b) > 700)
    assert len(chunk_bounds(1000, 700, 2)) == 2  # falls back to one chunk


def test_periodic_list_finds_the_pairs_across_the_seam(fluid_patch):
    """Periodic in y: every pair closer than the radius by the minimum-image distance is
    listed once (j > i), the ones across the seam included, and positions are wrapped."""
    p = fluid_patch()
    rng = np.random.default_rng(3)
    period = float(p.y.max() - p.y.min()) + 0.01
    y0 = float(p.y.min()) - 0.005
    p.y += rng.uniform(-0.002, 0.002, p.n)
    p.y[:5] += period  # outside [y0, y0 + L): wrapped by the update
    nl = NeighbourList(h=0.013, period_y=(y0, period))
    nl.update(p)
    assert p.y.min() >= y0 and p.y.max() < y0 + period
    i, j = nl.pairs()
    assert np.all(j > i)
    dy = p.y[:, None] - p.y[None, :]
    dy -= period * np.round(dy / period)
    d = np.hypot(p.x[:, None] - p.x[None, :], dy)
    bi, bj = np.nonzero(np.triu(d < nl.radius, k=1))
    want = set(zip(bi.tolist(), bj.tolist()))
    assert set(zip(i.tolist(), j.tolist())) == want and len(i) == len(want)
    seam = np.abs(p.y[bi] - p.y[bj]) > 0.5 * period
    assert seam.sum() > 10  # the test does cross the seam


def test_periodic_length_shorter_than_three_radii_is_refused():
    import pytest
    with pytest.raises(ValueError, match="periodic length"):
        NeighbourList(h=0.013, period_y=(0.0, 0.05))
