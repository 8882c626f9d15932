import numpy as np

from sphillway.model import Model
from sphillway.physics.eos import TaitEOS
from sphillway.scheme import Scheme


def test_shepard_preserves_uniform_density(fluid_patch):
    p = fluid_patch()
    p.rho[:] = 1012.5
    p.m[:] = 1012.5 * 0.01 ** 2
    m = Model(p, Scheme(), TaitEOS(c0=20.0), dx=0.01)
    m.prepare_step(30)  # a Shepard step
    assert np.allclose(p.rho, 1012.5, rtol=1e-13)


def test_shepard_smooths_noise(fluid_patch):
    p = fluid_patch(seed=3)
    before = p.rho.std()
    Model(p, Scheme(), TaitEOS(c0=20.0), dx=0.01).prepare_step(30)
    interior = (p.x > 0.05) & (p.x < 0.15) & (p.y > 0.05) & (p.y < 0.15)
    assert p.rho[interior].std() < 0.5 * before
