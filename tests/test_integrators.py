"""The time integrators (scheme key ``integrator``): the predictor-corrector (two force
evaluations a step) and predict-evaluate-correct (one), against closed forms: a particle in
free fall, a still tank's equilibrium; both resume bitwise and run on MPI ranks."""
import math

import numpy as np
import pytest

from sphillway.cases import build_preset
from sphillway.integrators import INTEGRATORS, make_integrator
from sphillway.model import Model
from sphillway.physics.eos import TaitEOS
from sphillway.scheme import INTEGRATOR, Scheme
from sphillway.schedules import IterationInterval
from sphillway.simulation import Simulation
from sphillway.state import FLUID, Particles


def test_the_scheme_key_names_every_integrator():
    assert set(INTEGRATOR.choices) == set(INTEGRATORS)
    assert make_integrator("pec").evaluations_per_step == 1
    assert make_integrator("predictor-corrector").evaluations_per_step == 2
    with pytest.raises(ValueError, match="integrator = 'rk4'"):
        Scheme(integrator="rk4")


@pytest.mark.parametrize("name", sorted(INTEGRATORS))
def test_a_lone_particle_falls_as_the_closed_form(name):
    """One fluid particle, no neighbours: x = x0 + u0 t, y = y0 + v0 t - g t^2 / 2,
    v = v0 - g t, exactly (both schemes are exact for a constant acceleration), over 1,000
    steps of 1 ms."""
    p = Particles.create([0.3], [2.0], [1000.0], [0.1], [FLUID], u=[0.4], v=[1.5])
    model = Model(p, Scheme(), TaitEOS(c0=20.0), dx=0.01)
    stepper = make_integrator(name)
    dt, t = 1e-3, 0.0
    for k in range(1000):
        model.prepare_step(k)
        stepper.step(model, t, dt)
        t += dt
    g = 9.81
    assert model.particles.x[0] == pytest.approx(0.3 + 0.4 * t, rel=1e-12)
    assert model.particles.y[0] == pytest.approx(2.0 + 1.5 * t - 0.5 * g * t * t, rel=1e-11)
    assert model.particles.v[0] == pytest.approx(1.5 - g * t, rel=1e-11)
    assert model.particles.u[0] == pytest.approx(0.4, rel=1e-13)


def _tank_layers(name: str, dx: float, t_end: float):
    """The hydrostatic tank with integrator ``name``: (final fluid speeds, the layer pressures
    averaged over t = 1 s to t_end as in test_validation's tank, rho0 g (H - y) of the layers)."""
    from sphillway.cases.hydrostatic_tank import ALPHA
    from sphillway.schedules import TimeInterval
    case = build_preset("hydrostatic-tank", dx=dx, t_end=t_end, scheme=Scheme.standard(ALPHA).with_(integrator=name))
    sim = Simulation(case, progress_seconds=1e9, snapshots=False)
    depth, width = case.parameters["water_depth_m"], case.parameters["tank_width_m"]
    layers = int(round(depth / dx)) - 3  # the top three left out
    sums = np.zeros((3, layers))  # pressure, height, count per layer

    def sample(s):
        if s.t < 1.0:
            return
        p = s.particles
        k = np.floor(p.y / dx).astype(int)
        sel = (p.kind == FLUID) & (p.x > 2 * dx) & (p.x < width - 2 * dx) & (k >= 0) & (k < layers)
        for row, values in enumerate((case.eos.pressure(p.rho[sel]), p.y[sel], np.ones(sel.sum()))):
            np.add.at(sums[row], k[sel], values)
    sim.add_callback(TimeInterval(0.05), sample)
    sim.run()
    p = sim.particles
    fluid = p.kind == FLUID
    return (np.hypot(p.u[fluid], p.v[fluid]), sums[0] / sums[2],
            case.eos.rho0 * 9.81 * (depth - sums[1] / sums[2]), depth)


def test_pec_holds_a_still_tank_as_the_predictor_corrector_does():
    """The hydrostatic tank (dx 0.04 m, 4 s, ~7,000 steps): with one evaluation a step the water
    stays at rest (speeds under 2 % of sqrt(g H)) and every layer's time-averaged pressure is
    the predictor-corrector's within 0.5 % of rho0 g H, a sixth of the 3 % the closed form is
    held to (measured 2026-12-18: 0.34 %, while both stand 2-10 % below rho0 g (H - y) at
    this coarse dx; the closed form within 3 % is test_validation's at dx 0.02 m, run with
    both integrators)."""
    pc = _tank_layers("predictor-corrector", 0.04, 4.0)
    pec = _tank_layers("pec", 0.04, 4.0)
    depth = pec[3]
    assert pec[0].max() < 0.02 * math.sqrt(9.81 * depth)
    assert np.max(np.abs(pec[1] - pc[1])) < 0.005 * 1000.0 * 9.81 * depth, np.round(pec[1] - pc[1], 1)


def test_pec_resumes_bitwise(tmp_path, one_thread):
    scheme = Scheme.standard(0.02).with_(integrator="pec")
    ref = Simulation(build_preset("dam-break", dx=0.05, t_end=0.1, scheme=scheme))
    ref.run()
    a = Simulation(build_preset("dam-break", dx=0.05, t_end=0.1, scheme=scheme), out_dir=tmp_path,
                   checkpoint_every=IterationInterval(25))
    assert a.run(stop_step=137)["status"] == "paused"
    b = Simulation.resume(tmp_path)
    assert b.case.scheme.integrator == "pec"
    b.run()
    order_b, order_r = np.argsort(b.particles.pid), np.argsort(ref.particles.pid)
    for k, arr in ref.particles.arrays().items():
        assert np.array_equal(getattr(b.particles, k)[order_b], arr[order_r]), k


def test_pec_on_the_inlet_fed_spillway_is_within_the_schemes_own_time_step_error():
    """The inlet-fed Meireles-Matos case (dx 0.025 m, 1.5 s: the inlet adds and converts
    particles, the first water pours over the crest): one evaluation a step at CFL 0.2 lies
    closer to the predictor-corrector at half the step (CFL 0.1, the reference) than the
    predictor-corrector at CFL 0.2 does, in the fluid's centre of mass and its mean speed
    (measured 2026-12-18: centre 0.0093 m against 0.0148 m, mean speed 0.3 % against 7.8 %),
    and feeds the same particles but for one inlet column."""
    out = {}
    for name, cfl in (("predictor-corrector", 0.1), ("predictor-corrector", 0.2), ("pec", 0.2)):
        scheme = Scheme.standard(0.05).with_(integrator=name, cfl=cfl)
        sim = Simulation(build_preset("meireles-matos", dx=0.025, t_end=1.5, inflow="inlet", scheme=scheme),
                         progress_seconds=1e9, snapshots=False)
        sim.run()
        p = sim.particles
        fluid = p.kind == FLUID
        out[name, cfl] = np.array([p.n_fluid, p.x[fluid].mean(), p.y[fluid].mean(),
                                   np.hypot(p.u[fluid], p.v[fluid]).mean()])
        rows = sim.case.inlet.rows()
    ref, pc, pec = out["predictor-corrector", 0.1], out["predictor-corrector", 0.2], out["pec", 0.2]
    assert abs(pec[0] - ref[0]) <= rows  # at most one buffer column converted a step earlier or later
    centre = lambda a: math.hypot(a[1] - ref[1], a[2] - ref[2])
    assert centre(pec) < centre(pc)
    assert abs(pec[3] - ref[3]) < abs(pc[3] - ref[3])
