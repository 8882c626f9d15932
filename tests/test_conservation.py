"""The interaction pass term by term: pair antisymmetry (an isolated fluid patch without
gravity or kernel correction has a zero total force to round-off, with every force term on),
and the continuity and momentum equations against linear velocity and pressure fields."""
import numpy as np
import pytest

from sphillway.solver.model import Model
from sphillway.physics.eos import TaitEOS
from sphillway.physics.viscosity import ArtificialViscosity
from sphillway.solver.scheme import Scheme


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


def _lattice(u=None, v=None, rho=None, dx=0.01, n=30):
    from sphillway.geometry import fill_rectangle
    from sphillway.core.state import FLUID, Particles
    x, y = fill_rectangle(0.0, 0.0, n * dx, n * dx, dx)
    eos = TaitEOS(c0=20.0)
    dens = np.full(x.size, eos.rho0) if rho is None else rho(y, eos)
    p = Particles.create(x, y, dens, eos.rho0 * dx * dx * np.ones(x.size), np.full(x.size, FLUID),
                         u=None if u is None else u(x), v=None if v is None else v(y))
    model = Model(p, Scheme(gravity=0.0, correction=None, artificial=None, sps=None, xsph=None), eos, dx=dx)
    model.prepare_step(1)
    inner = (p.x > 6 * dx) & (p.x < (n - 6) * dx) & (p.y > 6 * dx) & (p.y < (n - 6) * dx)
    return p, eos, model.rates(0.0), inner


def test_continuity_gives_the_divergence_of_a_linear_velocity_field():
    """u = a x, v = b y: d rho / dt = -rho div u = -rho (a + b) for interior particles of a
    regular lattice (Gu et al. 2017 eq. 2). Measured: 0.974 of it, the lattice sum of the
    Wendland gradient's first moment at h = 1.3 dx (no kernel correction); a sign error, a
    missing factor or a term of the wrong velocity fails."""
    a, b = 0.3, -0.7
    p, eos, r, inner = _lattice(u=lambda x: a * x, v=lambda y: b * y)
    ratio = r.drho[inner] / (-eos.rho0 * (a + b))
    assert np.all(np.abs(ratio - 1.0) < 0.04), (ratio.min(), ratio.max())
    assert np.ptp(ratio) < 1e-9  # the same at every interior particle of the lattice


def test_pressure_gradient_of_a_linear_pressure_field():
    """p = p0 + k y (densities from the Tait EOS): the acceleration is -grad p / rho
    = -k / rho along y and zero along x (Gu et al. 2017 eq. 3). Measured: 0.967-0.969 of it
    (the same lattice moment); the constant p0 adds nothing."""
    k, p0 = 2000.0, 500.0
    p, eos, r, inner = _lattice(rho=lambda y, eos: eos.rho0 * (1.0 + (p0 + k * y) / eos.b) ** (1.0 / 7.0))
    ratio = r.ay[inner] / (-k / p.rho[inner])
    assert np.all(np.abs(ratio - 1.0) < 0.04), (ratio.min(), ratio.max())
    assert np.max(np.abs(r.ax[inner])) < 1e-9 * k / eos.rho0
