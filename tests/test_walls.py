"""Dynamic boundary particles: the staggered double layer has no gaps or overlaps at
corners, and walls with a prescribed motion move exactly with it and push the fluid."""
import numpy as np
import pytest

from sphillway.boundaries import LinearMotion
from sphillway.cases.case import Box, Case
from sphillway.geometry import fill_rectangle, wall_layers
from sphillway.physics.eos import TaitEOS
from sphillway.solver.scheme import Scheme
from sphillway.simulation import Simulation
from sphillway.core.state import FLUID, WALL, Particles


def test_tank_walls_have_no_gaps_or_overlaps():
    dx = 0.02
    x, y = wall_layers([(0.0, 0.4), (0.0, 0.0), (0.6, 0.0), (0.6, 0.4)], dx)
    pts = np.column_stack([x, y])
    d = np.hypot(*(pts[:, None, :] - pts[None, :, :]).transpose(2, 0, 1))
    np.fill_diagonal(d, np.inf)
    nearest = d.min(axis=1)
    assert nearest.min() > 0.45 * dx            # no overlaps
    assert nearest.max() < 0.75 * dx            # every particle has a close neighbour
    # front layer dx/2 behind the wall surface, back layer dx behind it
    left = x < 0.0
    assert set(np.round(x[left] / dx, 6)) == {-0.5, -1.0}
    # the corner of the back layer is filled: a particle at (-dx, -dx)
    assert np.min(np.hypot(x + dx, y + dx)) < 1e-12
    # the fluid lattice (centres dx/2 inside the surface) is a dx from the front layer
    fx, fy = fill_rectangle(0.0, 0.0, 0.6, 0.4, dx)
    gap = np.hypot(fx[:, None] - x[None, :], fy[:, None] - y[None, :]).min()
    assert gap == pytest.approx(dx)


def _paddle_case(ramp):
    dx = 0.02
    eos = TaitEOS(c0=20.0)
    wx, wy = wall_layers([(0.0, 0.4), (0.0, 0.0), (1.0, 0.0), (1.0, 0.4)], dx)
    px, py = wall_layers([(0.1, 0.0), (0.1, 0.4)][::-1], dx, surface=False)
    fx, fy = fill_rectangle(0.14, 0.0, 0.84, 0.2, dx)
    x = np.concatenate([fx, wx, px])
    y = np.concatenate([fy, wy, py])
    kind = np.concatenate([np.full(fx.size, FLUID), np.full(wx.size + px.size, WALL)])
    group = np.concatenate([np.full(fx.size + wx.size, -1), np.zeros(px.size, int)])
    rho = np.full(x.size, eos.rho0)
    p = Particles.create(x, y, rho, rho * dx * dx, kind, group=group)
    return Case("paddle", "test", p, dx, eos, Scheme.standard(0.05), Box(-dx, 1.0 + dx, -dx),
                t_end=0.2, snapshot_interval=1.0, series_interval=1.0,
                motions=[LinearMotion(u=0.5, ramp=ramp)])


@pytest.mark.parametrize("ramp", [0.0, 0.1])
def test_moving_wall_follows_its_motion(ramp):
    case = _paddle_case(ramp)
    p0 = case.particles.copy()
    sim = Simulation(case)
    sim.run()
    p = sim.model.particles
    order = np.argsort(p.pid)
    moved = p0.group >= 0
    dist = 0.5 * (0.2 - 0.5 * ramp)  # integral of u(t) = 0.5 min(1, t/ramp)
    assert np.allclose(p.x[order][moved] - p0.x[moved], dist, atol=1e-9)
    assert np.allclose(p.y[order][moved], p0.y[moved])
    assert np.allclose(p.u[order][moved], 0.5)
    fixed = (p0.kind == WALL) & ~moved
    assert np.array_equal(p.x[order][fixed], p0.x[fixed])
    # the fluid in front of the paddle is pushed: mean velocity forward, none behind it
    fluid = p.kind == FLUID
    assert p.u[fluid].mean() > 0.02
    assert p.x[fluid].min() > p.x[(p.group >= 0)].max()


def test_walls_inside_the_outlet_rest_at_rho0():
    """The outlet deletes the fluid that compressed its walls before that fluid moves away, so
    their DBC density would only ever climb (measured: 1.37 rho0 after 12 s on Meireles-Matos
    at dx 0.01 m): walls inside the outlet region are put back to rho0 each step, walls outside
    it keep theirs, the fluid inside is removed and counted."""
    from sphillway.boundaries.outflow import Outlet
    from sphillway.core.state import FLUID, WALL, Particles
    x = np.array([0.95, 0.5, 0.97, 0.5])
    y = np.array([0.0, 0.0, 0.05, 0.05])
    kind = np.array([WALL, WALL, FLUID, FLUID])
    p = Particles.create(x, y, np.array([1300.0, 1300.0, 1001.0, 1001.0]), np.full(4, 0.1), kind)
    p.dbc_rho[:] = 1300.0
    count, mass = Outlet(0.9).remove(p, 1000.0)
    assert (count, mass) == (1, 0.1)
    assert p.n == 3 and list(p.rho) == [1000.0, 1300.0, 1001.0] and list(p.dbc_rho[:2]) == [1000.0, 1300.0]
