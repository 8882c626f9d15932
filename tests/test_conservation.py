"""Pair antisymmetry: an isolated fluid patch without gravity or kernel correction has a
zero total force (momentum change) to round-off, with every force term switched on."""
import numpy as np
import pytest

from sphillway.model import Model
from sphillway.physics.eos import TaitEOS
from sphillway.physics.viscosity import ArtificialViscosity
from sphillway.scheme import Scheme


@pytest.mark.parametrize("artificial", [None, ArtificialViscosity(0.1)])
def test_total_momentum_change_is_zero(fluid_patch, artificial):
    p = fluid_patch()
    scheme = Scheme(gravity=0.0, correction=None, artificial=artificial)
    m = Model(p, scheme, TaitEOS(c0=20.0), dx=0.01)
    m.prepare_step(1)
    m.rates(0.0)          # first pass sets the lagged SPS stress
    r = m.rates(0.0)
    mass = p.m
    scale = np.sum(mass * np.hypot(r.ax, r.ay))
    assert scale > 0
    assert abs(np.sum(mass * r.ax)) / scale < 1e-12
    assert abs(np.sum(mass * r.ay)) / scale < 1e-12
    # XSPH also only redistributes momentum between fluid particles
    assert abs(np.sum(mass * r.xu)) < 1e-12 * np.sum(mass * np.abs(r.xu))


def test_mass_rate_of_uniform_translation_is_zero(fluid_patch):
    p = fluid_patch()
    p.u[:] = 1.0
    p.v[:] = -0.5
    m = Model(p, Scheme(gravity=0.0), TaitEOS(c0=20.0), dx=0.01)
    m.prepare_step(1)
    r = m.rates(0.0)
    assert np.max(np.abs(r.drho)) < 1e-9
