"""Stepped-spillway cases: geometry, paddle, outflow, case files (issue 3)."""
import math
import re

import numpy as np
import pytest

from sphillway.boundaries import Outlet
from sphillway.cases import CaseError, build_preset
from sphillway.cases.case import Box, Case
from sphillway.cases.casefile import case_template, load_case_file
from sphillway.solver.checks import InstabilityError, check_state, floor_table, state_limits
from sphillway.geometry import fill_rectangle, wall_layers
from sphillway.physics.eos import TaitEOS
from sphillway.solver.scheme import Scheme
from sphillway.simulation import Simulation
from sphillway.core.state import FLUID, WALL, Particles


@pytest.fixture(scope="module")
def mm():
    return build_preset("meireles-matos", dx=0.025, t_end=0.05)


def test_meireles_matos_geometry(mm):
    p = mm.particles
    wall = p.kind == WALL
    fixed = wall & (p.group < 0)
    pts = np.column_stack([p.x[fixed], p.y[fixed]])
    d = np.hypot(pts[:, None, 0] - pts[None, :, 0], pts[:, None, 1] - pts[None, :, 1])
    np.fill_diagonal(d, np.inf)
    nearest = d.min(axis=1)
    # the staggered double layer along steps (convex edges, concave nooks): no gaps, no overlaps
    assert nearest.min() > 0.6 * mm.dx and nearest.max() < 0.8 * mm.dx
    fluid = p.kind == FLUID
    gap = np.hypot(p.x[fluid][:, None] - p.x[wall][None, :], p.y[fluid][:, None] - p.y[wall][None, :]).min()
    assert gap >= mm.dx - 1e-9  # fluid never overlaps walls
    assert p.x[fluid].min() > 3.5 and p.x[fluid].max() < 7.0
    # 10 steps of 0.05 x 0.10 m: the floor profile has the treads at the right heights
    xs, ys = mm.floor_profile()
    treads = sorted({round(y, 6) for y in ys if y < 0.5})
    assert treads == [round(0.5 - 0.05 * k, 6) for k in range(10, 0, -1)]


def test_paddle_speed_and_target_discharge(mm):
    q = math.sqrt(9.81 * 0.0716 ** 3)
    par = mm.parameters
    assert par["q_target_m2_per_s"] == pytest.approx(q) == pytest.approx(0.0601, abs=1e-4)
    # the paddle pushes q through the water column it holds, measured from the particles
    # themselves (its top layer + dx/2 above the reservoir floor, the wall line): the motion's
    # speed times that depth is q, within half a layer (before: the builder's two outputs
    # compared with each other)
    p, dx = mm.particles, mm.dx
    fluid = p.kind == FLUID
    x0 = par["x_paddle_m"]
    column = fluid & (p.x > x0) & (p.x < x0 + 5 * dx)
    xs, ys = mm.floor_profile()
    floor = float(np.interp(x0 + 2.5 * dx, xs, ys))
    depth = p.y[column].max() + 0.5 * dx - floor
    speed = mm.motions[0].velocity(10.0)[0]
    assert speed * depth == pytest.approx(q, rel=0.5 * dx / depth)
    assert mm.motions[0].velocity(0.25)[0] == pytest.approx(0.5 * speed)  # half-way up the 0.5 s ramp
    q_case = build_preset("meireles-matos", dx=0.025, q=0.05)
    assert q_case.parameters["hc_m"] == pytest.approx((0.05 ** 2 / 9.81) ** (1 / 3))


@pytest.mark.parametrize("kwargs, match", [
    ({"hc": 0.5}, r"hc = 0.5 m: allowed range 0.02 to 0.15 m"),
    ({"hc": 0.07, "q": 0.05}, "give either hc"),
    ({"dx": 0.04}, r"too coarse.*step height"),
    ({"weir_cd": 3.0}, r"weir_cd = 3.0: allowed range 0.3 to 1.2"),
])
def test_meireles_matos_bad_input(kwargs, match):
    with pytest.raises(CaseError, match=match):
        build_preset("meireles-matos", **kwargs)


def test_case_file_round_trip(tmp_path):
    path = tmp_path / "case.toml"
    path.write_text(case_template("meireles-matos").replace("paddle_ramp = 0.5", "paddle_ramp = 1.0"))
    case = load_case_file(path, dx=0.025)
    assert case.dx == 0.025 and case.parameters["paddle_ramp_s"] == 1.0
    assert case.scheme == build_preset("meireles-matos", dx=0.025).scheme
    path.write_text(case_template("meireles-matos").replace("paddle_ramp =", "paddle_rmp ="))
    with pytest.raises(CaseError, match=r"unknown key 'paddle_rmp'.*did you mean 'paddle_ramp'"):
        load_case_file(path)
    template = case_template("dam-break")
    assert re.search(r"^# cfl =$", template, re.M)  # automatic: the integrator's (scheme.STABLE_CFL)
    path.write_text(re.sub(r"^# cfl =$", "cfl = 0.9", template, flags=re.M))
    with pytest.raises(CaseError, match=r"cfl = 0.9: allowed range 0.01 to 0.5"):
        load_case_file(path)


def test_cli_new_and_run_case_file(tmp_path, capsys):
    from sphillway.cli import main
    assert main(["new", "hydrostatic-tank"]) == 0
    text = capsys.readouterr().out
    assert 'preset = "hydrostatic-tank"' in text and "# particle spacing (m)" in text
    path = tmp_path / "tank.toml"
    path.write_text(text)
    assert main(["run", str(path), "--dx", "0.05", "--t-end", "0.01", "--no-snapshots",
                 "--out", str(tmp_path / "o")]) == 0


def _stream(dx=0.02):
    """Water moving at 2 m/s towards an outlet region in the right half of a tank."""
    eos = TaitEOS(c0=40.0)
    wx, wy = wall_layers([(0.0, 0.4), (0.0, 0.0), (1.0, 0.0), (1.0, 0.4)], dx)
    fx, fy = fill_rectangle(0.0, 0.0, 0.4, 0.1, dx)
    x, y = np.concatenate([fx, wx]), np.concatenate([fy, wy])
    kind = np.concatenate([np.full(fx.size, FLUID), np.full(wx.size, WALL)])
    rho = np.full(x.size, 1000.0)
    p = Particles.create(x, y, rho, rho * dx * dx, kind, u=np.where(kind == FLUID, 2.0, 0.0))
    return Case("stream", "test", p, dx, eos, Scheme.standard(0.05), Box(-dx, 1.0 + dx, -dx),
                t_end=0.25, snapshot_interval=1.0, series_interval=1.0, outlet=Outlet(0.7),
                floor=[(-1.0, 0.0), (2.0, 0.0)])


def test_outflow_is_removed_and_counted(tmp_path):
    sim = Simulation(_stream(), out_dir=tmp_path, snapshots=False)
    s = sim.run()
    assert s["particles_out"] > 0 and s["mass_out_kg_per_m"] > 0
    assert s["mass_in_kg_per_m"] == pytest.approx(s["mass_present_kg_per_m"] + s["mass_out_kg_per_m"],
                                                   rel=1e-14, abs=1e-12)
    assert np.all(sim.model.particles.x[sim.model.particles.kind == FLUID] < 0.7)
    rows = (tmp_path / "outflow.csv").read_text().splitlines()
    assert rows[0] == "t,particles,mass_kg_per_m,cumulative_kg_per_m" and len(rows) > 2


def test_fluid_below_the_floor_profile_is_a_leak(mm):
    p = mm.particles.copy()
    i = int(np.flatnonzero(p.kind == FLUID)[0])
    p.x[i], p.y[i] = 8.05, 0.0  # under step 6's tread (y = 0.2), inside the chute body
    xs, ys = mm.floor_profile()
    floor = (xs, ys, floor_table(xs, ys, 0.25 * mm.dx))
    limits = state_limits(mm.eos)
    check_state(mm.particles, mm.domain, floor, mm.dx, 1.0, limits)  # the initial state is clean
    with pytest.raises(InstabilityError, match=r"escaped through a wall.*x=8.05"):
        check_state(p, mm.domain, floor, mm.dx, 1.0, limits)
    p.x[i], p.y[i] = 7.0 + 0.2 * mm.dx, 0.4  # pressed against the weir face: not a leak
    check_state(p, mm.domain, floor, mm.dx, 1.0, limits)


def test_meireles_matos_resumes_bitwise(tmp_path):
    import numba
    before = numba.get_num_threads()
    numba.set_num_threads(1)
    try:
        ref = Simulation(build_preset("meireles-matos", dx=0.025, t_end=0.02, hc=0.0635))
        ref.run()
        a = Simulation(build_preset("meireles-matos", dx=0.025, t_end=0.02, hc=0.0635), out_dir=tmp_path)
        a.run(stop_step=40)
        b = Simulation.resume(tmp_path)
        b.run()
    finally:
        numba.set_num_threads(before)
    pa, pb = ref.model.particles, b.model.particles
    oa, ob = np.argsort(pa.pid), np.argsort(pb.pid)
    for k in ("x", "y", "u", "v", "rho"):
        assert np.array_equal(getattr(pa, k)[oa], getattr(pb, k)[ob]), k
    assert b.case.parameters["hc_m"] == pytest.approx(0.0635)
    # every gauge continues exactly: same sample times and values as the uninterrupted run
    for name, samples in ref.gauges.samples.items():
        for q, values in samples.items():
            assert np.array_equal(np.asarray(values), np.asarray(b.gauges.samples[name][q]), equal_nan=True), (name, q)


@pytest.mark.parametrize("steps, riser", [(62, 0.06), (45, 0.0828), (31, 0.12)])
def test_dahua_geometry(steps, riser):
    case = build_preset(f"dahua-{steps}", dx=0.03)
    xs, ys = case.floor_profile()
    risers = [ys[k] - ys[k + 1] for k in range(len(ys) - 1) if abs(xs[k + 1] - xs[k]) < 1e-6]
    chute = [r for r in risers if abs(r - riser) < 1e-9]
    assert len(chute) == steps and sum(chute) == pytest.approx(3.72, abs=0.01)
    p = case.particles
    fixed = (p.kind == WALL) & (p.group < 0)
    pts = np.column_stack([p.x[fixed], p.y[fixed]])
    d = np.hypot(pts[:, None, 0] - pts[None, :, 0], pts[:, None, 1] - pts[None, :, 1])
    np.fill_diagonal(d, np.inf)
    assert d.min() > 0.4 * case.dx and d.min(axis=1).max() < 0.8 * case.dx
    assert case.parameters["paddle_speed_m_per_s"] == pytest.approx(0.181 / (0.6 + 0.22))
    # the paddle never reaches the gauge in 20 s
    assert case.parameters["x_paddle_m"] + 20 * case.parameters["paddle_speed_m_per_s"] < 7.9


def test_cli_spillway_run_writes_discharge_and_figures(tmp_path, capsys):
    import json

    from sphillway.cli import main
    out = tmp_path / "mm"
    assert main(["run", "meireles-matos", "--dx", "0.025", "--t-end", "0.1", "--hc", "0.0635",
                 "--out", str(out)]) == 0
    s = json.loads((out / "summary.json").read_text())
    assert s["parameters"]["hc_m"] == pytest.approx(0.0635)
    assert s["results"]["q_target_m2_per_s"] == pytest.approx(math.sqrt(9.81 * 0.0635 ** 3))
    assert "q_method" in s["results"] and "_geometry" not in s["parameters"]
    for png in ("discharge.png", "cavities.png", "snapshots.png", "velocity_profiles.png", "step_pressure.png",
                "energy_dissipation.png", "depth.png"):
        assert (out / png).exists(), png
    header = (out / "series.csv").read_text().splitlines()[0]
    assert header == "t,paddle_x"
    assert (out / "gauges.h5").exists() and (out / "report.html").exists()
    assert f"report: {(out / 'report.html').resolve()}" in capsys.readouterr().out


def test_dahua_with_any_step_count_and_angle_for_sweeps():
    case = build_preset("dahua", dx=0.03, steps=40, chute_angle=30.0)
    xs, ys = case.floor_profile()
    risers = [ys[k] - ys[k + 1] for k in range(len(ys) - 1) if abs(xs[k + 1] - xs[k]) < 1e-6]
    chute = [r for r in risers if abs(r - 3.72 / 40) < 1e-9]
    assert len(chute) == 40 and sum(chute) == pytest.approx(3.72)
    assert case.parameters["tread_m"] == pytest.approx(3.72 / 40 / math.tan(math.radians(30.0)))
    with pytest.raises(CaseError, match=r"steps = 40.5: must be a whole number"):
        build_preset("dahua", dx=0.03, steps=40.5)
    with pytest.raises(CaseError, match=r"chute_angle = 70 deg: allowed range 15 to 60 deg"):
        build_preset("dahua", dx=0.03, chute_angle=70)
    with pytest.raises(CaseError, match="too coarse"):
        build_preset("dahua", dx=0.03, steps=100)  # 3.7 cm risers need dx <= 1.86 cm
