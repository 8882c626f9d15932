"""Particle shifting (scheme key ``shifting``, :mod:`sphillway.physics.shifting`): the
operator against what Fick's law on the particle concentration must do (a disordered lattice
relaxes, the free surface stays where it is, masses are untouched), the displacement's
closed form, the still tank and the dam break with it against the experiment the presets are
validated on, and the key in case files; the backends: tests/test_cuda_backend.py (the CUDA
simulator = the CPU) and tests/test_mpi.py (2 ranks = 1 process)."""
import dataclasses
import math

import numpy as np
import pytest

from sphillway.cases import CaseError, build_preset
from sphillway.cases.casefile import load_case_file
from sphillway.cases.hydrostatic_tank import ALPHA
from sphillway.geometry import fill_rectangle
from sphillway.solver.model import Model
from sphillway.physics.eos import TaitEOS
from sphillway.physics.shifting import ParticleShifting, shift_displacement
from sphillway.solver.scheme import Scheme
from sphillway.simulation import Simulation
from sphillway.core.state import FLUID, Particles

from dam_break_bands import assert_front_in_the_experiments_bands

DX = 0.01
SIDE = 30  # particles along a side of the patch


def _patch(jitter: float, seed: int = 3):
    """A SIDE x SIDE fluid patch on a lattice disturbed by up to ``jitter`` dx, all moving at
    1 m/s along x (the shift is proportional to the speed), in a model with shifting."""
    rng = np.random.default_rng(seed)
    x, y = fill_rectangle(0.0, 0.0, SIDE * DX, SIDE * DX, DX)
    x = x + rng.uniform(-jitter, jitter, x.size) * DX
    y = y + rng.uniform(-jitter, jitter, y.size) * DX
    p = Particles.create(x, y, np.full(x.size, 1000.0), np.full(x.size, 1000.0 * DX * DX), np.full(x.size, FLUID),
                         u=np.ones(x.size), v=np.zeros(x.size))
    return Model(p, Scheme(shifting=ParticleShifting()), TaitEOS(c0=20.0), DX)


def _disorder(m: Model):
    """(rms of h |grad C| over the patch's inner half, the smallest distance from an inner
    particle to any other / dx): 0 and 1 on the undisturbed lattice."""
    m.prepare_step(1, 0.0)
    m.rates(0.0)
    p = m.particles
    lo, hi = 8 * DX, (SIDE - 8) * DX
    inner = (p.x > lo) & (p.x < hi) & (p.y > lo) & (p.y < hi)
    grad = m.h * np.hypot(m._shift_sums[:, 0], m._shift_sums[:, 1])[inner]
    d2 = (p.x[inner, None] - p.x[None, :]) ** 2 + (p.y[inner, None] - p.y[None, :]) ** 2
    d2[d2 == 0.0] = np.inf
    return math.sqrt(np.mean(grad ** 2)), math.sqrt(d2.min()) / DX


def test_a_disordered_lattice_relaxes_and_its_surface_stays():
    """Shifts alone (50 of them, |u| dt = 0.1 dx) on a lattice disturbed by up to 0.2 dx:
    the concentration gradient inside falls below a tenth of its start and the closest pair
    opens to more than 0.85 dx (measured: h |grad C| 0.19 -> 0.0036, closest 0.61 -> 0.93 dx);
    the outermost particles (div r < 1.5) are not moved and no particle's mass changes."""
    m = _patch(0.2)
    grad0, closest0 = _disorder(m)
    p = m.particles
    outer = (p.x.min(), p.x.max(), p.y.min(), p.y.max())
    masses = dict(zip(p.pid, p.m))
    dt = 0.1 * DX
    for step in range(50):
        m.prepare_step(step, dt)
        m.rates(0.0)
        m.shift(dt)
    grad, closest = _disorder(m)
    p = m.particles
    assert grad0 > 0.1 and grad < 0.1 * grad0, (grad0, grad)
    assert closest0 < 0.7 and closest > 0.85, (closest0, closest)
    assert (p.x.min(), p.x.max(), p.y.min(), p.y.max()) == outer
    assert all(masses[i] == mass for i, mass in zip(p.pid, p.m))


def test_an_ordered_lattice_is_not_shifted():
    """On the undisturbed lattice grad C vanishes inside by symmetry: no particle there moves."""
    m = _patch(0.0)
    p = m.particles
    x0, y0 = dict(zip(p.pid, p.x)), dict(zip(p.pid, p.y))
    m.prepare_step(1, 1e-3)
    m.rates(0.0)
    m.shift(1e-3)
    lo, hi = 4 * DX, (SIDE - 5) * DX
    inner = (p.x > lo) & (p.x < hi) & (p.y > lo) & (p.y < hi)
    moved = np.hypot(p.x - [x0[i] for i in p.pid], p.y - [y0[i] for i in p.pid])
    assert inner.sum() > 400 and moved[inner].max() < 1e-12 * DX


def test_the_displacement_is_ficks_law_ramped_at_the_surface_and_capped():
    """delta r = -A_fs A h |u| dt grad C with A_fs = (div r - 1.5) / 0.5 clipped to [0, 1],
    capped at |u| dt."""
    h, dt, a, fst = 0.013, 1e-4, 2.0, 1.5
    gx, gy, u, v = 3.0, -4.0, 1.2, 0.5  # |grad C| = 5 /m: A h |grad C| = 0.13 < 1, the cap does not bind
    speed = math.hypot(u, v)
    sx, sy = shift_displacement(gx, gy, 2.0, u, v, dt, h, a, fst)
    assert sx == pytest.approx(-a * h * speed * dt * gx, rel=1e-12)
    assert sy == pytest.approx(-a * h * speed * dt * gy, rel=1e-12)
    half = shift_displacement(gx, gy, 1.75, u, v, dt, h, a, fst)
    assert half[0] == pytest.approx(0.5 * sx, rel=1e-12)
    assert shift_displacement(gx, gy, 1.2, u, v, dt, h, a, fst) == (0.0, 0.0)  # at the free surface
    assert shift_displacement(gx, gy, 2.0, 0.0, 0.0, dt, h, a, fst) == (0.0, 0.0)  # at rest
    big = shift_displacement(300.0, -400.0, 2.0, u, v, dt, h, a, fst)  # A h |grad C| = 13: capped
    assert math.hypot(*big) == pytest.approx(speed * dt, rel=1e-12)
    assert big[0] / big[1] == pytest.approx(300.0 / -400.0)


def _still_tank(shifting):
    """The hydrostatic tank (dx 0.04 m, 3 s): (the columns' top particle heights, the fluid
    volume sum m / rho over its start's, the largest speed, sqrt(g H)), on the tank's
    artificial-viscosity scheme (alpha 0.1 damps the start-up's acoustic waves within the 3 s;
    the presets' delta-shifting scheme, without it, still moves at up to 3.6 % of sqrt(g H)
    then, 0.9 % at 10 s: measured 2026-12-23)."""
    case = build_preset("hydrostatic-tank", dx=0.04, t_end=3.0)
    scheme = Scheme.preset(ALPHA, "artificial-viscosity")  # shifting's own effect, on the tank's damped scheme
    case = dataclasses.replace(case, scheme=scheme.with_(shifting=shifting))
    sim = Simulation(case, progress_seconds=1e9, snapshots=False)
    p = sim.particles
    f = p.kind == FLUID
    volume0 = np.sum(p.m[f] / p.rho[f])
    sim.run()
    p = sim.particles
    f = p.kind == FLUID
    column = np.floor(p.x[f] / 0.04).astype(int)
    tops = np.array([p.y[f][column == c].max() for c in np.unique(column)])
    return (tops, np.sum(p.m[f] / p.rho[f]) / volume0, np.hypot(p.u[f], p.v[f]).max(),
            math.sqrt(9.81 * case.parameters["water_depth_m"]))


def test_a_still_tank_with_shifting_keeps_its_surface_and_volume():
    """The hydrostatic tank (dx 0.04 m, 3 s) with shifting against the same run without: the
    water stays at rest (under 2 % of sqrt(g H)), the free surface no less flat (the spread of
    the columns' top particles at most 0.05 dx more) and at the same level (means within
    0.1 dx), the fluid volume sum m / rho within 0.1 % of the start's. Measured 2026-12-18:
    spread 0.0065 m with shifting, 0.0112 m without (the columns at the walls sit lowest in
    both), volume +0.046 % / +0.023 %, speeds under 0.020 / 0.017 m/s."""
    tops, volume, speed, scale = _still_tank(ParticleShifting())
    plain_tops, plain_volume, _, _ = _still_tank(None)
    assert speed < 0.02 * scale
    spread, plain_spread = np.ptp(tops), np.ptp(plain_tops)
    assert spread <= plain_spread + 0.05 * 0.04, (spread, plain_spread)
    assert abs(tops.mean() - plain_tops.mean()) < 0.1 * 0.04
    assert abs(volume - 1.0) < 1e-3 and abs(plain_volume - 1.0) < 1e-3


def test_the_dam_break_front_with_shifting_stays_in_the_experiments_bands():
    """The dam break (dx 0.02 m) with shifting: the front against Koshizuka & Oka in the same
    bands as without (test_validation: |dev| <= 2 % at T = 0.38, 5-15 % ahead at T = 0.77-1.54,
    10-23 % at 1.94-2.72, never ahead of Ritter), the fluid density within 1 % of rho0, and
    the masses unchanged. Measured 2026-12-18: -0.6, 8.2, 11.7, 10.4, 14.6, 17.7, 21.6 %
    (without: ... 14.0, 17.6, 21.1), density 997.6-1003.8 kg/m^3."""
    case = build_preset("dam-break", dx=0.02, t_end=0.62)
    case = dataclasses.replace(case, scheme=case.scheme.with_(shifting=ParticleShifting()))
    sim = Simulation(case, progress_seconds=1e9, snapshots=False)
    masses = dict(zip(sim.particles.pid, sim.particles.m))
    sim.run()
    assert_front_in_the_experiments_bands(sim)
    p = sim.particles
    f = p.kind == FLUID
    assert np.abs(p.rho[f] / 1000.0 - 1.0).max() < 0.01
    assert all(masses[i] == mass for i, mass in zip(p.pid, p.m))


def test_the_case_file_key_and_its_bounds(tmp_path):
    """``shifting = 2`` in [scheme] turns it on (the run's description keeps it: a resumed run
    shifts too); a coefficient beyond Skillen et al.'s 1-6 is refused naming the key."""
    path = tmp_path / "case.toml"
    path.write_text('[case]\npreset = "dam-break"\ndx = 0.05\n[scheme]\nshifting = 2.0\nshifting_surface = 1.6\n')
    scheme = load_case_file(path).scheme
    assert scheme.shifting == ParticleShifting(2.0, 1.6)
    assert Scheme.from_dict(scheme.describe()).shifting == scheme.shifting
    assert Scheme.from_dict({k: v for k, v in scheme.describe().items() if k != "shifting"}).shifting is None
    path.write_text('[case]\npreset = "dam-break"\ndx = 0.05\n[scheme]\nshifting = 7.0\n')
    with pytest.raises(CaseError, match="shifting = 7.0: allowed range 0 to 6"):
        load_case_file(path)
