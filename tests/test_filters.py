import numpy as np
import pytest

from sphillway.solver.model import Model
from sphillway.physics.eos import TaitEOS
from sphillway.solver.scheme import Scheme


@pytest.mark.parametrize("kernel", ["wendland", "cubic"])
def test_shepard_is_the_formula_written_out(fluid_patch, kernel):
    """rho_a = sum_b m_b W_ab / sum_b (m_b / rho_b) W_ab (self term included, fluid only) on
    a jittered patch with a random density and masses, against the sum written out with the
    scheme's kernel, particle by particle; walls untouched. (Before: a uniform density, which
    any weights reproduce.)"""
    from sphillway.physics.kernels import KERNELS
    from sphillway.core.state import FLUID, WALL
    p = fluid_patch(seed=5)
    rng = np.random.default_rng(7)
    p.m[:] *= rng.uniform(0.9, 1.1, p.n)
    p.kind[:40] = WALL  # the bottom rows: walls are neither summed nor filtered
    before = p.copy()
    scheme = Scheme(kernel=KERNELS[kernel])
    m = Model(p, scheme, TaitEOS(c0=20.0), dx=0.01)
    m.prepare_step(30)  # a Shepard step (reorders the particles by cell)
    h, w = m.h, KERNELS[kernel].value
    got = dict(zip(p.pid.tolist(), p.rho))
    fluid = before.kind == FLUID
    for a in range(0, before.n, 7):
        if not fluid[a]:
            assert got[int(before.pid[a])] == before.rho[a]
            continue
        r = np.hypot(before.x[fluid] - before.x[a], before.y[fluid] - before.y[a])
        wab = np.array([w(ri / h, h) for ri in r])
        want = np.sum(before.m[fluid] * wab) / np.sum(before.m[fluid] / before.rho[fluid] * wab)
        assert got[int(before.pid[a])] == pytest.approx(want, rel=1e-12)


def test_shepard_smooths_noise(fluid_patch):
    p = fluid_patch(seed=3)
    before = p.rho.std()
    Model(p, Scheme(), TaitEOS(c0=20.0), dx=0.01).prepare_step(30)
    interior = (p.x > 0.05) & (p.x < 0.15) & (p.y > 0.05) & (p.y < 0.15)
    assert p.rho[interior].std() < 0.5 * before
