import numpy as np
import pytest

from sphillway.physics.neighbours import NeighbourList, chunk_bounds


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


def _pairs_within(p, radius):
    d = np.hypot(p.x[:, None] - p.x[None, :], p.y[:, None] - p.y[None, :])
    bi, bj = np.nonzero(np.triu(d < radius, k=1))
    return set(zip(bi.tolist(), bj.tolist()))


def test_a_kept_list_holds_every_pair_the_particles_now_form(fluid_patch):
    """Verlet's skin: after moves within the margin the list is kept (no rebuild, no reorder)
    and still holds every pair within the pair radius at the new positions; a move that
    may pass the margin in the coming step rebuilds it."""
    p = fluid_patch()
    h = 0.013
    nl = NeighbourList(h=h, margin=0.15 * h)
    assert nl.update(p, dt=1e-4)
    order = p.pid.copy()
    rng = np.random.default_rng(5)
    angle = rng.uniform(0.0, 2.0 * np.pi, p.n)
    p.x += 0.95 * nl.allowance * np.cos(angle)  # every particle moved almost the allowance
    p.y += 0.95 * nl.allowance * np.sin(angle)
    p.u[:] = 0.0
    p.v[:] = 0.0
    assert not nl.update(p, dt=1e-4)
    assert np.array_equal(p.pid, order) and nl.builds == 1
    i, j = nl.pairs()
    listed = set(zip(i.tolist(), j.tolist()))
    near = _pairs_within(p, nl.pair_radius)
    assert nl.pair_radius == 2.0 * h  # the kernels' support
    assert near <= listed and len(listed) > len(near)  # all of them, and the margin's extra ones
    # the coming step would carry a particle past the margin: rebuilt
    p.u[7] = 0.1 * nl.allowance / 1e-4
    assert nl.update(p, dt=1e-4) and nl.builds == 2
    assert np.isclose(p.list_x, p.x).all()


def test_a_changed_particle_set_rebuilds_the_list(fluid_patch):
    p = fluid_patch()
    nl = NeighbourList(h=0.013, margin=0.002)
    nl.update(p, dt=1e-5)
    p.select(np.arange(p.n) != 3)  # the outlet took one
    assert nl.update(p, dt=1e-5) and nl.builds == 2
    i, j = nl.pairs()
    assert set(zip(i.tolist(), j.tolist())) == _pairs_within(p, nl.radius)


def test_a_resumed_state_gets_its_list_back_exactly(fluid_patch):
    """A new list (a resumed run) given particles that carry the positions their list was
    built at rebuilds that list as it was, without reordering: the run continues bitwise."""
    p = fluid_patch()
    nl = NeighbourList(h=0.013, margin=0.002)
    nl.update(p, dt=1e-5)
    p.x += 0.001
    again = p.copy()
    assert not nl.update(p, dt=1e-5)
    fresh = NeighbourList(h=0.013, margin=0.002)
    assert fresh.update(again, dt=1e-5)
    assert np.array_equal(again.pid, p.pid)  # not reordered
    assert np.array_equal(fresh.nbc[:p.n], nl.nbc[:p.n])
    assert all(np.array_equal(fresh.nbl[i, :fresh.nbc[i]], nl.nbl[i, :nl.nbc[i]]) for i in range(p.n))
    # positions that are not the list's cell order (edited, or another code's) are not trusted
    shuffled = p.copy()
    shuffled.permute(np.random.default_rng(0).permutation(p.n))
    other = NeighbourList(h=0.013, margin=0.002)
    other.update(shuffled, dt=1e-5)
    i, j = other.pairs()
    assert set(zip(i.tolist(), j.tolist())) == _pairs_within(shuffled, other.radius)


def test_a_run_with_the_list_kept_equals_one_rebuilding_it_every_step(monkeypatch):
    """The kept list changes only the order of the sums: the dam break (inlet-free) and the
    inlet-fed channel over a few hundred steps, with the list kept (rebuilt far fewer times)
    against rebuilt every step, agree to rounding."""
    import sphillway.backends.cpu as cpu
    from sphillway.cases import build_preset
    from sphillway.simulation import Simulation

    def run(preset, margin, **kw):
        monkeypatch.setattr(cpu, "LIST_MARGIN", margin)
        sim = Simulation(build_preset(preset, **kw), progress_seconds=1e9, snapshots=False)
        sim.run(stop_step=300)
        p = sim.particles
        order = np.argsort(p.pid)
        return sim, p.x[order], p.y[order], p.rho[order]

    margin = cpu.LIST_MARGIN
    for preset, kw in (("dam-break", {"dx": 0.05}), ("channel", {"dx": 0.02})):
        kept, *a = run(preset, margin, **kw)
        every, *b = run(preset, 0.0, **kw)
        assert kept.stepper.model.neighbours.builds < 0.5 * every.stepper.model.neighbours.builds
        assert kept.t == pytest.approx(every.t, rel=1e-9)
        for u, w in zip(a, b):
            assert u.shape == w.shape and np.max(np.abs(u - w)) < 1e-8 * max(1.0, np.abs(w).max())
