"""Density diffusion (delta-SPH, issue 17): the pair term against its definition (a denser
particle loses density; the hydrostatic part subtracted vanishes on a still column, the plain
Molteni-Colagrossi term does not), the pass conserves sum V drho exactly in the plain form and
smooths a noisy field; the scheme key in case files."""
import numpy as np
import pytest

from sphillway.geometry import fill_rectangle
from sphillway.solver.model import Model
from sphillway.physics.diffusion import DensityDiffusion, diffusion_pair
from sphillway.physics.eos import TaitEOS
from sphillway.solver.scheme import Scheme
from sphillway.core.state import FLUID, WALL, Particles

EOS = TaitEOS(c0=20.0)
G = 9.81


def test_a_denser_particle_loses_density_and_a_surface_pair_of_a_still_column_is_left_alone():
    """Fourtakas et al.'s rho_ab^H = rho0 [(1 + rho0 g z_ab / B)^(1/7) - 1] is the still
    column's density difference exactly when a is at the free surface (rho_a = rho0)."""
    f = -50.0  # grad factor < 0 (the kernel decreases with r)
    r2, eta2 = 1e-4, 1e-6
    assert diffusion_pair(f, r2, eta2, 1001.0, 1000.0, 0.0, EOS.rho0, EOS.b, G, False) < 0  # a denser: loses
    dy = 0.01  # b a spacing below a
    rho_a, rho_b = EOS.rho0, EOS.density(EOS.rho0 * G * dy)
    plain = diffusion_pair(f, r2, eta2, rho_a, rho_b, dy, EOS.rho0, EOS.b, G, False)
    hydro = diffusion_pair(f, r2, eta2, rho_a, rho_b, dy, EOS.rho0, EOS.b, G, True)
    assert abs(plain) > 1e-3 and abs(hydro) < 1e-9 * abs(plain)


def _patch(rho, hydrostatic: bool, gravity: float = 0.0):
    dx = 0.01
    x, y = fill_rectangle(0.0, 0.0, 0.3, 0.3, dx)
    p = Particles.create(x, y, rho(x, y), EOS.rho0 * dx * dx * np.ones(x.size), np.full(x.size, FLUID))
    scheme = Scheme(gravity=gravity, correction=None, artificial=None, sps=None, xsph=None, laminar=None,
                    shepard=None, diffusion=DensityDiffusion(0.1, hydrostatic))
    model = Model(p, scheme, EOS, dx=dx)
    model.prepare_step(1)
    return p, model.rates(0.0)


def test_the_plain_term_conserves_and_smooths_a_noisy_field():
    """u = 0: the density rate is the diffusion alone; sum_a V_a drho_a = 0 (the pair term is
    antisymmetric), and the rate runs against the noise (sum (rho - mean) V drho < 0)."""
    noise = np.random.default_rng(3).normal(0.0, 1.0, 900)
    p, r = _patch(lambda x, y: EOS.rho0 + noise[:x.size], hydrostatic=False)
    vol = p.m / p.rho
    assert abs(np.sum(vol * r.drho)) < 1e-12 * np.sum(vol * np.abs(r.drho))
    assert np.sum((p.rho - p.rho.mean()) * vol * r.drho) < 0


def test_the_hydrostatic_form_leaves_what_its_formula_predicts_on_a_still_column():
    """A column at rest with the Tait profile rho_H(y) (c0 = 20 m/s: a strongly curved one).
    The plain term diffuses its curvature: delta h c0 rho_H''. The hydrostatic form subtracts
    the surface's profile, so what is left is rho_H''(y) - rho_H''(surface): over the plain
    term 1 - (1 + D)^(13/7), D = rho0 g (H - y) / B (7 % at 0.3 m here), from the Taylor
    expansion of (1 + D + X)^(1/7). Measured against it in the interior: within 14 % (the
    lattice sum is not an exact Laplacian: the plain term itself is 1.28 times the
    continuum's); asserted within 25 %."""
    top = 0.3
    rho = lambda x, y: EOS.density(EOS.rho0 * G * (top - y))
    p, plain = _patch(rho, hydrostatic=False, gravity=G)
    _, hydro = _patch(rho, hydrostatic=True, gravity=G)
    k = (p.x > 0.06) & (p.x < 0.24) & (p.y > 0.06) & (p.y < 0.24)
    curvature = -6.0 / 49.0 * EOS.rho0 * (EOS.rho0 * G / EOS.b) ** 2 * (1 + EOS.rho0 * G * (top - p.y[k]) / EOS.b) ** (
        1 / 7 - 2)
    # delta h c0 rho'': the lattice sum at h = 1.3 dx gives 1.28 times the continuum Laplacian (measured)
    ratio = plain.drho[k] / (0.1 * 1.3 * 0.01 * 20.0 * curvature)
    assert np.all((ratio > 1.0) & (ratio < 1.5))
    D = EOS.rho0 * G * (top - p.y[k]) / EOS.b
    np.testing.assert_allclose(hydro.drho[k] / plain.drho[k], 1.0 - (1.0 + D) ** (13.0 / 7.0), rtol=0.25)


def _wall_patch(delta: float, wall_rho: float):
    """Fluid at rest over two wall layers, no gravity, every particle at rho0 except the wall
    particles, at ``wall_rho``: the density rates (continuity is zero at rest)."""
    dx = 0.01
    fx, fy = fill_rectangle(0.0, 0.0, 0.3, 0.2, dx)
    wx, wy = fill_rectangle(0.0, -2 * dx, 0.3, 2 * dx, dx)
    kind = np.concatenate([np.full(fx.size, FLUID), np.full(wx.size, WALL)])
    rho = np.where(kind == WALL, wall_rho, EOS.rho0)
    p = Particles.create(np.concatenate([fx, wx]), np.concatenate([fy, wy]), rho, EOS.rho0 * dx * dx * np.ones(kind.size),
                         kind)
    scheme = Scheme(gravity=0.0, correction=None, artificial=None, sps=None, xsph=None, laminar=None, shepard=None,
                    diffusion=DensityDiffusion(delta, False) if delta else None)
    model = Model(p, scheme, EOS, dx=dx)
    model.prepare_step(1)
    return p, model.rates(0.0)


def test_walls_take_the_fluids_density_by_diffusion_and_give_none_back():
    """DBC walls hold their density by continuity alone, and the SPHysics clamp rho >= rho0 turns
    their noise into a ratchet (measured in a hydraulic jump at dx 0.01: the bed's wall
    particles at 1050-1070 kg/m^3 under 0.1-0.3 m of water). With delta-SPH they take the
    diffusion from their fluid neighbours: a wall denser than the fluid above loses density,
    and the fluid's rate gets nothing from the walls (its density is the fluid's own)."""
    p, r = _wall_patch(0.1, 1.05 * EOS.rho0)
    wall = p.kind == WALL
    top_wall = wall & (p.y > -0.01)
    assert np.all(r.drho[top_wall] < 0.0)
    assert np.all(r.drho[wall] <= 0.0)
    np.testing.assert_array_equal(r.drho[~wall], 0.0)
    _, off = _wall_patch(0.0, 1.05 * EOS.rho0)  # without delta the walls keep their density at rest
    np.testing.assert_array_equal(off.drho, 0.0)


def test_delta_is_a_scheme_key_of_case_files(tmp_path):
    from sphillway.cases.casefile import load_case_file
    path = tmp_path / "tank.toml"
    path.write_text('[case]\npreset = "hydrostatic-tank"\ndx = 0.05\n[scheme]\ndelta = 0.1\nshepard_every = 0\n')
    case = load_case_file(path)
    assert case.scheme.diffusion == DensityDiffusion(0.1, True) and case.scheme.shepard is None
    assert Scheme.from_dict(case.scheme.describe()) == case.scheme  # resume rebuilds it
    path.write_text('[case]\npreset = "hydrostatic-tank"\n[scheme]\ndelta = 2\n')
    with pytest.raises(Exception, match="delta = 2"):
        load_case_file(path)
