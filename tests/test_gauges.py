"""Gauges sampled during a run (issue 4): each checked on a particle field whose answer is
known in closed form."""
import math

import numpy as np
import pytest

from sphillway.gauges import (Chute, ChuteSectionsGauge, DischargeGauge, FreeSurfaceGauge, GaugeRecorder,
                              StepPressureGauge, VelocityProfileGauge, column_top, kernel_average, read_gauges)
from sphillway.geometry import hydrostatic_density
from sphillway.physics.eos import TaitEOS
from sphillway.core.state import FLUID, Particles

DX = 0.01
H = 1.3 * DX
RHO0 = 1000.0


def lattice(x0, x1, y0, y1, dx=DX):
    xs = x0 + (np.arange(int(round((x1 - x0) / dx))) + 0.5) * dx
    ys = y0 + (np.arange(int(round((y1 - y0) / dx))) + 0.5) * dx
    gx, gy = np.meshgrid(xs, ys)
    return gx.ravel(), gy.ravel()


def particles(x, y, u=None, v=None, rho=None, kind=None):
    rho = np.full(x.size, RHO0) if rho is None else rho
    kind = np.full(x.size, FLUID) if kind is None else kind
    return Particles.create(x, y, rho, RHO0 * DX * DX * np.ones(x.size), kind, u=u, v=v)


def test_kernel_average_reproduces_a_linear_field_and_marks_air():
    x, y = lattice(0.0, 0.4, 0.0, 0.2)
    p = particles(x, y)
    field = 3.0 + 2.0 * x - 5.0 * y
    qx = np.array([0.2, 0.123, 0.2, 0.2])
    qy = np.array([0.1, 0.077, 0.2, 0.3])  # inside, inside, on the free surface, in the air
    avg, fill = kernel_average(qx, qy, p, [field], H)
    exact = 3.0 + 2.0 * qx - 5.0 * qy
    assert avg[0, :2] == pytest.approx(exact[:2], abs=1e-3)
    assert fill[0] == pytest.approx(1.0, abs=0.01)         # the support is full of water
    assert 0.4 < fill[2] < 0.6                              # half of it at the surface
    assert math.isnan(avg[0, 3]) and fill[3] == 0.0          # nothing to average in the air
    none, fill = kernel_average(np.zeros(0), np.zeros(0), p, [field, field], H)  # no points: a run stopped at once
    assert none.shape == (2, 0) and fill.shape == (0,)


def test_column_top_ignores_a_detached_droplet():
    heights = np.array([0.005, 0.015, 0.025, 0.035, 0.2])
    assert column_top(heights, DX) == pytest.approx(0.04)
    assert math.isnan(column_top(np.zeros(0), DX))


def test_discharge_gauge_two_estimates_of_a_uniform_stream():
    depth, speed, dt = 0.1, 1.0, 0.02  # the stream moves two spacings between samples
    x, y = lattice(0.0, 1.0, 0.0, depth)
    p = particles(x, y, u=np.full(x.size, speed))
    g = DischargeGauge("q", 0.5, DX, RHO0)
    first = g.sample(p, 0.0)
    assert first["q_velocity"] == pytest.approx(speed * depth, rel=1e-9)
    assert math.isnan(first["q_mass"])  # no previous sample to count crossings against
    p.x += speed * dt
    second = g.sample(p, dt)
    assert second["q_mass"] == pytest.approx(speed * depth, rel=1e-9)
    p.x -= 0.5 * speed * dt  # part of the stream flows back: the net crossing counts
    third = g.sample(p, 2 * dt)
    assert third["q_mass"] == pytest.approx(-0.5 * speed * depth, rel=1e-9)


def test_discharge_gauge_state_survives_a_checkpoint():
    x, y = lattice(0.0, 1.0, 0.0, 0.1)
    p = particles(x, y, u=np.ones(x.size))
    a = DischargeGauge("q", 0.5, DX, RHO0)
    a.sample(p, 0.0)
    b = DischargeGauge("q", 0.5, DX, RHO0)
    b.restore(a.state())
    p.x += 0.02
    assert b.sample(p, 0.02) == a.sample(p, 0.02)


def chute_layer(chute: Chute, thickness: float, speed: float):
    """A layer of water ``thickness`` thick riding on the pseudo-bottom at ``speed``."""
    t, n = chute.tangent, chute.normal
    a, s = lattice(0.0, chute.steps * math.hypot(chute.riser, chute.tread), 0.0, thickness)
    x0, y0 = chute.edges[0]
    x = x0 + a * t[0] + s * n[0]
    y = y0 + a * t[1] + s * n[1]
    return particles(x, y, u=np.full(x.size, speed * t[0]), v=np.full(x.size, speed * t[1]))


def test_chute_sections_measure_depth_velocity_and_discharge_normal_to_the_pseudo_bottom():
    chute = Chute.from_start(1.0, 1.0, 8, 0.05, 0.10)
    p = chute_layer(chute, 0.06, 2.0)
    out = ChuteSectionsGauge("chute", chute, DX).sample(p, 0.0)
    inner = slice(1, -1)  # the two end sections see half a strip
    assert out["depth"][inner] == pytest.approx(0.06, abs=1e-9)
    assert out["clear_depth"][inner] == pytest.approx(0.06, rel=0.06)
    assert out["velocity"][inner] == pytest.approx(2.0, rel=1e-9)
    assert out["discharge"][inner] == pytest.approx(0.12, rel=0.06)


def test_velocity_profile_of_a_linear_shear_layer():
    chute = Chute.from_start(1.0, 1.0, 8, 0.05, 0.10)
    p = chute_layer(chute, 0.08, 0.0)
    t, n = chute.tangent, chute.normal
    s = (p.x - 1.0) * n[0] + (p.y - 1.0) * n[1]
    speed = 1.0 + 10.0 * s  # u along the pseudo-bottom grows linearly away from it
    p.u, p.v = speed * t[0], speed * t[1]
    g = VelocityProfileGauge("v", chute, 1.4, DX, H, reach=0.1, offset=DX)
    out = g.sample(p, 0.0)
    inside = (g.s > 2 * H) & (g.s < 0.08 - 2 * H)  # the kernel support is full of water
    assert out["u_t"][inside] == pytest.approx(1.0 + 10.0 * g.s[inside], abs=2e-3)
    assert np.allclose(out["u_n"][inside], 0.0, atol=1e-9)
    assert np.isnan(out["u_t"][g.s > 0.08 + 2 * H]).all()  # above the water


def test_step_pressure_in_still_water_is_hydrostatic():
    """Still water over four steps: the probes read p = rho0 g (H - y) to within the shift
    of a one-sided kernel (less than rho0 g h)."""
    chute = Chute.from_start(0.0, 0.2, 4, 0.05, 0.10)
    level = 0.3
    eos = TaitEOS(c0=20.0)
    x, y = lattice(0.0, 0.4, 0.0, level)
    floor = np.interp(x, [0.0, 0.1, 0.1 + 1e-9, 0.2, 0.2 + 1e-9, 0.3, 0.3 + 1e-9, 0.4],
                      [0.15, 0.15, 0.1, 0.1, 0.05, 0.05, 0.0, 0.0])
    keep = y > floor
    x, y = x[keep], y[keep]
    p = particles(x, y, rho=hydrostatic_density(y, level, eos))
    g = StepPressureGauge("p", chute, (2, 3), eos, H, offset=DX)
    out = g.sample(p, 0.0)
    exact = RHO0 * 9.81 * (level - g.py)
    assert np.all(np.isfinite(out["p"]))
    assert np.abs(out["p"] - exact).max() < RHO0 * 9.81 * H
    horizontal = g.face == 0
    assert np.allclose(g.py[horizontal & (g.step == 2)], chute.nook(2)[1] + DX)


def test_free_surface_elevation():
    x, y = lattice(0.0, 1.0, 0.0, 0.3)
    out = FreeSurfaceGauge("fs", [0.25, 0.5], DX).sample(particles(x, y), 0.0)
    assert out["elevation"] == pytest.approx([0.3, 0.3], abs=1e-9)


def test_recorder_writes_every_gauge_with_units_and_geometry(tmp_path):
    chute = Chute.from_start(1.0, 1.0, 8, 0.05, 0.10)
    p = chute_layer(chute, 0.06, 2.0)
    rec = GaugeRecorder([ChuteSectionsGauge("chute", chute, DX), DischargeGauge("q", 1.5, DX, RHO0)], 0.1)
    rec.sample(p, 0.0)
    p.x += 0.01
    rec.sample(p, 0.1)
    data = read_gauges(rec.write(tmp_path / "gauges.h5"))
    assert set(data) == {"chute", "q"}
    assert data["chute"]["depth"].shape == (2, 9)
    assert data["chute"]["units"]["velocity"] == "m/s"
    assert data["chute"]["geometry"]["x"] == pytest.approx([1.0 + 0.1 * k for k in range(9)])
    assert data["q"]["t"] == pytest.approx([0.0, 0.1])


@pytest.mark.parametrize("name", ["wendland", "cubic"])
def test_kernel_average_weighs_with_the_runs_kernel(name):
    """A curved field averaged with each kernel against the sum written out with that kernel's
    own W (sum V_b A_b W / sum V_b W): the averages of the two kernels differ by far more than
    the tolerance, so a gauge weighing with the wrong kernel fails here (before the fix every
    gauge used Wendland's)."""
    from sphillway.physics.kernels import KERNELS
    x, y = lattice(0.0, 0.2, 0.0, 0.2)
    x = x + 0.003 * np.sin(97.0 * y)  # off the lattice: no symmetry to hide a wrong weight
    p = particles(x, y)
    field = np.exp(40.0 * x) * (1.0 + 30.0 * y * y)
    qx, qy = np.array([0.1031, 0.0712]), np.array([0.0987, 0.1204])
    avg, fill = kernel_average(qx, qy, p, [field], H, name)
    w = KERNELS[name].value
    vol = p.m / p.rho
    for k in range(qx.size):
        wk = vol * np.array([w(math.hypot(qx[k] - a, qy[k] - b) / H, H) for a, b in zip(x, y)])
        assert fill[k] == pytest.approx(wk.sum(), rel=1e-12)
        assert avg[0, k] == pytest.approx(np.sum(wk * field) / wk.sum(), rel=1e-12)
    other = kernel_average(qx, qy, p, [field], H, "cubic" if name == "wendland" else "wendland")[0]
    assert np.all(np.abs(other[0] - avg[0]) > 1e-6 * np.abs(avg[0]))


def test_a_cubic_kernel_runs_gauges_weigh_with_the_cubic_kernel():
    from sphillway.cases import build_preset
    from sphillway.solver.scheme import Scheme
    case = build_preset("meireles-matos", dx=0.025, scheme=Scheme.standard(0.05).with_(kernel=Scheme.kernel_named("cubic")))
    kernels = {g.name: g.kernel for g in case.gauges if hasattr(g, "kernel")}
    assert kernels and set(kernels.values()) == {"cubic"}, kernels


def test_a_particle_view_holds_its_fields_and_names_them_when_asked_for_another():
    """What a GPU run hands its gauges (issue 29 item 2): the fields they read; any other field
    is an error naming the view's fields, never a silent zero. The CPU hands the whole state."""
    import numpy as np
    import pytest
    from sphillway.cases import build_preset
    from sphillway.core.state import ParticleView
    from sphillway.gauges.recorder import GaugeRecorder
    from sphillway.simulation import Simulation
    view = ParticleView(kind=np.zeros(3, np.int8), pid=np.arange(3), x=np.ones(3))
    assert view.n == 3 and view.x.sum() == 3.0
    with pytest.raises(AttributeError, match="holds kind, pid, x, not 'sxx'"):
        view.sxx
    sim = Simulation(build_preset("dam-break", dx=0.1, t_end=0.01), snapshots=False)
    assert sim.particles_with(GaugeRecorder.FIELDS) is sim.particles
