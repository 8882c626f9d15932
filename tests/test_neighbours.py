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
