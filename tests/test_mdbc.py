"""mDBC walls (issue 17): the ghost points against the geometry (a face, a step's edge, a
nook), the layers on the lattice, the first-order fit exact for a linear density and
zeroth order at a free surface, the slip options' wall velocities, the DBC floor pushing back
water that arrives without pressure, the still tank's floor carrying the
column's weight, the scheme key, and a resumed mDBC run continuing bitwise."""
import numpy as np
import pytest

from sphillway.cases import PRESET_SCHEME, build_preset
from sphillway.cases.casefile import load_case_file, scheme_from_values
from sphillway.geometry import fill_rectangle, ghost_offsets, wall_ghosts, wall_layers
from sphillway.physics.kernels import WENDLAND
from sphillway.solver.model import Model
from sphillway.physics.eos import TaitEOS
from sphillway.core.schedules import TimeInterval
from sphillway.solver.scheme import Scheme
from sphillway.simulation import Simulation
from sphillway.core.state import FLUID, WALL, Particles

DX = 0.02
BOX = [(0.0, 0.6), (0.0, 0.0), (1.0, 0.0), (1.0, 0.6)]  # fluid inside (on the left of travel)
MDBC_DELTA = {"boundary": "mdbc", "delta": 0.1, "shepard_every": 0}


def test_a_ghost_mirrors_the_particle_through_the_nearest_face_or_corner():
    # a step: tread y = 0 for x < 0 (fluid above), riser x = 0 below (fluid to the right)
    step = [(-1.0, 0.0), (0.0, 0.0), (0.0, -1.0)]
    ox, oy = ghost_offsets([-0.5, -0.2, 0.3, 0.3], [-0.1, -0.3, -0.3, 0.1], [step])
    assert np.allclose([ox[0], oy[0]], [0.0, 0.2])  # under the tread: straight up through it
    assert np.allclose([ox[1], oy[1]], [0.4, 0.0])  # behind the riser: straight through it
    # in the fluid's wedge of the convex edge no particle lies; a point beyond both faces'
    # strips (here in the fluid, to show the rule) mirrors through the edge itself
    ox, oy = ghost_offsets([0.1], [0.1], [step])
    assert np.allclose([ox[0], oy[0]], [-0.2, -0.2])
    # a nook: tread y = 0 for x > 0, riser x = 0 above; the wall fills x < 0 or y < 0
    nook = [(0.0, 1.0), (0.0, 0.0), (1.0, 0.0)]
    ox, oy = ghost_offsets([-0.01, 0.03, -0.01], [-0.01, -0.01, 0.05], [nook])
    ghosts = np.column_stack([[-0.01, 0.03, -0.01] + ox, [-0.01, -0.01, 0.05] + oy])
    assert np.all(ghosts >= -1e-12)  # every ghost in the fluid's quarter
    assert np.allclose(ghosts[0], [0.01, 0.01])  # the corner particle through the corner


def test_mdbc_layers_continue_the_fluid_lattice_over_the_kernel_support():
    x, y = wall_layers(BOX, DX, layers=3)
    assert Scheme(boundary="mdbc").wall_layers == 3 == int(np.ceil(2 * 1.3))  # 2h = 2.6 dx
    # along the faces the wall is the lattice (x, y) = (k + 1/2) dx continued, 3 layers deep
    on_faces = y < 0.6 - DX
    assert np.allclose((x[on_faces] / DX - 0.5) % 1.0 * ((x[on_faces] / DX - 0.5) % 1.0 < 0.5), 0.0, atol=1e-9)
    assert np.allclose(np.round(y[on_faces] / DX - 0.5), y[on_faces] / DX - 0.5, atol=1e-9)
    floor = y < 0
    assert sorted(set(np.round(y[floor] / DX, 6))) == [-2.5, -1.5, -0.5]
    assert np.count_nonzero(floor) == 3 * (int(round(1.0 / DX)) + 6)  # the corner squares filled
    # the paper's staggered double layer stays the DBC default
    xs, ys = wall_layers(BOX, DX)
    assert sorted(set(np.round(ys[ys < 0] / DX, 6))) == [-1.0, -0.5]


def _tank(rho_of, velocity=(0.0, 0.0), **mdbc):
    """A 1 m x 0.4 m block of fluid in the box, densities rho_of(x, y), moving at
    ``velocity``, walls with ghosts; ``mdbc``: the Scheme's mdbc_slip / mdbc_floor."""
    eos = TaitEOS(c0=20.0)
    fx, fy = fill_rectangle(0.0, 0.0, 1.0, 0.4, DX)
    wx, wy = wall_layers(BOX, DX, layers=3)
    x, y = np.concatenate([fx, wx]), np.concatenate([fy, wy])
    kind = np.concatenate([np.full(fx.size, FLUID), np.full(wx.size, WALL)])
    rho = np.where(kind == FLUID, rho_of(x, y), eos.rho0)
    fluid = kind == FLUID
    p = Particles.create(x, y, rho, eos.rho0 * DX * DX * np.ones(x.size), kind,
                         u=np.where(fluid, velocity[0], 0.0), v=np.where(fluid, velocity[1], 0.0),
                         ghost=wall_ghosts(x, y, kind == WALL, [BOX]))
    model = Model(p, Scheme(boundary="mdbc", **mdbc), eos, DX)
    model.prepare_step(1)
    return model


def test_the_wall_takes_a_linear_density_exactly_as_published_or_at_least_its_dbc_density():
    linear = lambda x, y: 1003.0 - 4.0 * y + 1.5 * x  # kg/m^3, rising with depth
    for floor in ("none", "dbc"):
        model = _tank(linear, mdbc_floor=floor)  # prepare_step set the walls
        p = model.particles
        under = (p.kind == WALL) & (p.y < 0.0) & (p.x > 0.1) & (p.x < 0.9)  # ghosts with the full support
        assert np.max(np.abs(p.rho[under] - linear(p.x[under], p.y[under]))) < 1e-9 * 1000.0
        side = (p.kind == WALL) & (p.x < 0.0) & (p.y > 0.1) & (p.y < 0.3)
        assert np.max(np.abs(p.rho[side] - linear(p.x[side], p.y[side]))) < 1e-9 * 1000.0
        above = (p.kind == WALL) & (p.y > 0.4 + 2.6 * 1.3 * DX)  # no fluid within 2h of their ghosts
        assert above.any() and np.all(p.rho[above] == 1000.0)
    # lighter than rho0: as published the wall continues the fluid's density (it pulls until
    # the step's continuity update clamps it); with the DBC floor it never goes below its DBC density
    walls = lambda model: model.particles.rho[model.particles.kind == WALL]
    assert np.any(np.abs(walls(_tank(lambda x, y: 995.0 + 0.0 * x, mdbc_floor="none")) - 995.0) < 1e-9)
    assert np.all(walls(_tank(lambda x, y: 995.0 + 0.0 * x, mdbc_floor="dbc")) == 1000.0)
    assert np.all(walls(_tank(lambda x, y: 995.0 + 0.0 * x, mdbc_floor="rho0")) == 1000.0)
    assert Scheme(boundary="mdbc").mdbc_floor == "dbc"  # the default: the measured need (boundaries.mdbc)


def test_where_the_fluid_cannot_fix_a_gradient_the_fit_is_the_shepard_average():
    """Fluid on one row only (a thin sheet over the ghost): the first-order matrix is singular
    (its first and third columns proportional), and the fit returns the zeroth-order value
    sum m W / sum V W with no gradient; with the support full of a linear field it returns
    the field and its gradient."""
    import math
    from sphillway.physics.ghost_fit import FIT_SUMS, fit_add, fit_solve
    h = 1.3 * DX
    def fit(points, rho_of):
        s = np.zeros(FIT_SUMS)
        for ex, ey in points:
            q = math.hypot(ex, ey) / h
            if q < 2.0:
                rho = rho_of(ex, ey)
                fit_add(s, ex, ey, WENDLAND.value(q, h), WENDLAND.grad_factor(q, h), rho * DX * DX, rho, 0.3, 0.0, h)
        return s, fit_solve(s, h)
    row = [(k * DX, 1.2 * h) for k in range(-3, 4)]
    s, (rho, gx, gy, u, v) = fit(row, lambda ex, ey: 1000.0 + 50.0 * ex)
    assert gx == 0.0 and gy == 0.0 and rho == pytest.approx(s[9] / s[0], rel=1e-12)
    assert u == pytest.approx(0.3) and v == 0.0
    full = [(i * DX, j * DX) for i in range(-3, 4) for j in range(-3, 4)]
    _, (rho, gx, gy, _, _) = fit(full, lambda ex, ey: 1000.0 + 50.0 * ex - 20.0 * ey)
    assert (rho, gx, gy) == pytest.approx((1000.0, 50.0, -20.0), rel=1e-9)


def test_mdbc_slip_mirrors_the_fluids_velocity_through_the_wall():
    """A uniform stream (1, -0.2) m/s over the floor: no-slip gives the floor's walls
    2 u_w - u_g = (-1, 0.2) (zero velocity at the surface), free-slip (1, 0.2) (the
    tangential part kept, the normal part mirrored: no flow through it), none leaves them at
    rest; the side wall's (normal x) free-slip velocity is (-1, -0.2)."""
    stream = (1.0, -0.2)
    rho = lambda x, y: 1000.0 + 0.0 * x
    expected = {"none": (0.0, 0.0), "no-slip": (-1.0, 0.2), "free-slip": (1.0, 0.2)}
    for slip, (u, v) in expected.items():
        p = _tank(rho, velocity=stream, mdbc_slip=slip).particles
        floor = (p.kind == WALL) & (p.y < 0.0) & (p.x > 0.1) & (p.x < 0.9)
        assert np.allclose(p.u[floor], u, atol=1e-9) and np.allclose(p.v[floor], v, atol=1e-9), slip
    p = _tank(rho, velocity=stream, mdbc_slip="free-slip").particles
    side = (p.kind == WALL) & (p.x < 0.0) & (p.y > 0.1) & (p.y < 0.3)
    assert np.allclose(p.u[side], -1.0, atol=1e-9) and np.allclose(p.v[side], -0.2, atol=1e-9)
    with pytest.raises(Exception, match="mdbc_slip"):
        Scheme(boundary="dbc", mdbc_slip="no-slip")


def test_with_the_dbc_floor_water_falling_on_a_wall_at_rho0_makes_the_wall_push_back():
    """A block at rho0 (no pressure of its own) moving down at 1 m/s onto the floor: the
    extrapolation alone leaves the floor at rho0 and no force; the floor's DBC density rises
    by its continuity (a fraction of rho0 |u| dt / dx a step) and the walls take it, so the lowest
    water is pushed back up (boundaries.mdbc: the measured need)."""
    from sphillway.solver.integrators import PredictorCorrector
    model = _tank(lambda x, y: 1000.0 + 0.0 * x, mdbc_floor="dbc")
    p = model.particles
    p.v[p.kind == FLUID] = -1.0
    stepper, dt = PredictorCorrector(), 5e-5
    for step in range(1, 6):
        model.prepare_step(step)
        stepper.step(model, 0.0, dt)
    model.prepare_step(6)
    p = model.particles
    floor = (p.kind == WALL) & (np.abs(p.y + 0.5 * DX) < 1e-9) & (p.x > 0.1) & (p.x < 0.9)
    # measured 5.7 kg/m^3 after 5 steps: 0.45 rho0 |u| t / dx
    assert np.all(p.dbc_rho[floor] > 1000.0 + 0.25 * 1000.0 * 1.0 * 5 * dt / DX)
    assert np.all(p.rho[floor] >= p.dbc_rho[floor])
    r = model.rates(0.0)
    lowest = (p.kind == FLUID) & (p.y < DX) & (p.x > 0.1) & (p.x < 0.9)
    assert np.all(r.ay[lowest] > 0.0)  # pushed up, against gravity


def test_the_still_tanks_floor_carries_the_discrete_hydrostatic_pressure():
    """dx 0.05 m (10 rows), 2 s, averaged over 1-2 s: the floor's front layer with mDBC +
    delta carries p = rho0 g (H - y) / kappa, the pressure the SPH gradient (kappa = 0.974
    for the Wendland kernel at h = 1.3 dx: 2.6 % low) needs to hold the column, within 2 %
    (measured 0.9 %; 0.14 % with the presets' shifting); the DBC floor without delta-SPH (the
    artificial-viscosity scheme), clamped near rho0, does not (measured 0.71). (The presets'
    DBC floor, taking delta-SPH's term from the fluid: 0.986, 4 % under p / kappa.)"""
    dx, t_end = 0.05, 2.0
    ratios = {}
    for name, values in {"mdbc": MDBC_DELTA, "dbc": {"base": "artificial-viscosity"}}.items():
        case = build_preset("hydrostatic-tank", dx=dx, t_end=t_end,
                            scheme=scheme_from_values(values, PRESET_SCHEME["hydrostatic-tank"]))
        H, rho0, g = case.parameters["water_depth_m"], case.eos.rho0, case.scheme.gravity
        samples = []

        def sample(s):
            if s.t >= 1.0:
                p = s.particles
                floor = (p.kind == WALL) & (np.abs(p.y + 0.5 * dx) < 0.1 * dx) & (p.x > 0.2) & (p.x < 0.8)
                samples.append(np.mean(case.eos.pressure(p.rho[floor]) / (rho0 * g * (H - p.y[floor]))))
        sim = Simulation(case, snapshots=False, progress_seconds=1e9)
        sim.add_callback(TimeInterval(0.05), sample)
        sim.run()
        ratios[name] = float(np.mean(samples))
    kappa = WENDLAND.lattice_gradient_factor(1.3)
    assert 0.97 < kappa < 0.98
    assert abs(ratios["mdbc"] * kappa - 1.0) < 0.02, ratios
    assert ratios["dbc"] < 0.9, ratios


def test_boundary_is_a_scheme_key_of_case_files(tmp_path):
    f = tmp_path / "tank.toml"
    f.write_text('[case]\npreset = "hydrostatic-tank"\ndx = 0.05\nt_end = 0.1\n[scheme]\nboundary = "mdbc"\n')
    case = load_case_file(f)
    assert case.scheme.boundary == "mdbc" and case.scheme.describe()["boundary"] == "mdbc"
    assert Scheme.from_dict(case.scheme.describe()).boundary == "mdbc"
    walls = case.particles.kind == WALL
    assert np.all(np.hypot(case.particles.ghost_dx[walls], case.particles.ghost_dy[walls]) >= 0.05 - 1e-12)
    f.write_text('[case]\npreset = "hydrostatic-tank"\n[scheme]\nboundary = "ghost"\n')
    with pytest.raises(Exception, match="boundary.*dbc.*mdbc"):
        load_case_file(f)


def test_a_paused_mdbc_run_resumes_bitwise(tmp_path, one_thread):
    """The ghost offsets travel in the checkpoint: 40 steps in one go against 20, a
    checkpoint and 20 more after a resume (the paddle's walls moving, their ghosts with them)."""
    scheme = scheme_from_values(MDBC_DELTA, PRESET_SCHEME["meireles-matos"])
    whole = Simulation(build_preset("meireles-matos", dx=0.025, t_end=1.0, scheme=scheme), snapshots=False)
    whole.run(stop_step=40)
    first = Simulation(build_preset("meireles-matos", dx=0.025, t_end=1.0, scheme=scheme), out_dir=tmp_path,
                       snapshots=False)
    first.run(stop_step=20)
    again = Simulation.resume(tmp_path)
    assert again.case.scheme.boundary == "mdbc"
    again.run(stop_step=40)
    a, b = whole.particles, again.particles
    ia, ib = np.argsort(a.pid), np.argsort(b.pid)
    for k in Particles.FLOAT_FIELDS:
        assert np.array_equal(getattr(a, k)[ia], getattr(b, k)[ib]), k
    walls = b.kind[ib] == WALL
    assert np.any(np.abs(b.rho[ib][walls] - 1000.0) > 1.0)  # the walls took the water's density
