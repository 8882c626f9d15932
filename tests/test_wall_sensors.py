"""Pressure sensors on the dam-break tank's walls (issue 27 item 6): the gauge on a field whose
pressure is known in closed form, the still tank's hydrostatic pressure through a run, the
front's arrival at a sensor between Ritter's bound and Koshizuka & Oka's measured front, and
the keys' checks."""
import json
import math

import numpy as np
import pytest

from sphillway.cases import build_preset
from sphillway.cases.tank import Tank
from sphillway.geometry import hydrostatic_density
from sphillway.gauges import WallPressureGauge
from sphillway.core.inputs import CaseError
from sphillway.physics.eos import TaitEOS
from sphillway.core.reference import KOSHIZUKA_OKA_T, KOSHIZUKA_OKA_Z
from sphillway.simulation import Simulation
from sphillway.core.state import FLUID

G, RHO0 = 9.81, 1000.0


def test_sensors_read_an_exact_hydrostatic_field():
    """The tank's own particles (walls included) at the hydrostatic density: a side-wall
    sensor averages particles at its own height, so it reads rho0 g (H - y) to 0.1 % of
    rho0 g H; a floor sensor averages the first layers above the floor, so it reads less, by
    under rho0 g h (h = 1.3 dx); walls do not enter the average."""
    dx, depth = 0.02, 0.5
    eos = TaitEOS(c0=20.0)
    tank = Tank(1.0, 0.8, 1.0, depth)
    p = tank.particles(dx, eos, G)
    fluid = p.kind == FLUID
    p.rho[fluid] = hydrostatic_density(p.y[fluid], depth, eos, G)
    p.rho[~fluid] = 2.0 * RHO0  # a wall pressure that would show if walls were averaged
    points = [(0.0, 0.1), (0.0, 0.3), (1.0, 0.2), (0.5, 0.0)]
    normals = [(1.0, 0.0), (1.0, 0.0), (-1.0, 0.0), (0.0, 1.0)]
    gauge = WallPressureGauge("wall_pressure", points, normals, eos, 1.3 * dx, 0.0)
    out = gauge.sample(p, 0.0)
    exact = RHO0 * G * (depth - np.array([pt[1] for pt in points]))
    side = slice(0, 3)
    assert np.all(np.abs(out["p"][side] - exact[side]) < 1e-3 * RHO0 * G * depth), out["p"] - exact
    assert 0.0 < exact[3] - out["p"][3] < RHO0 * G * 1.3 * dx
    assert np.allclose(out["fill"], 0.5, atol=0.05)  # half the support is wall
    inside = WallPressureGauge("off", [(1.0, 0.2)], [(-1.0, 0.0)], eos, 1.3 * dx, 2.0 * dx).sample(p, 0.0)
    assert abs(inside["p"][0] - exact[2]) < 1e-3 * RHO0 * G * depth and inside["fill"][0] > 0.9  # 2 dx into the water
    dry = WallPressureGauge("dry", [(0.0, 0.7)], [(1.0, 0.0)], eos, 1.3 * dx, 0.0).sample(p, 0.0)
    assert np.isnan(dry["p"][0])  # above the water: NaN, not zero


def test_still_tank_sensors_read_the_hydrostatic_pressure():
    """A column filling its tank (no break) through a run: the sensors' mean over t = 1-2 s
    is rho0 g (H - y) at their probes (dx off the wall, the default) within 3 % of rho0 g H,
    the bound the hydrostatic tank's own layers meet (tests/test_validation.py; a WCSPH tank
    oscillates by about +-5 % for seconds)."""
    case = build_preset("dam-break", dx=0.025, t_end=2.0, column_width=0.5, column_height=0.5, tank_length=0.5,
                        sensors=[[0.0, 0.125], [0.0, 0.25], [0.5, 0.375], [0.25, 0.0]], sensor_interval=0.005)
    sim = Simulation(case)
    sim.run()
    s = sim.gauges.samples["wall_pressure"]
    t, p = np.array(s["t"]), np.array(s["p"])
    assert t.size >= 399 and np.all(np.isfinite(p))
    exact = RHO0 * G * (0.5 - np.array([0.125, 0.25, 0.375, 0.025]))
    assert np.allclose(case.gauges[0].py, [0.125, 0.25, 0.375, 0.025])
    mean = p[t >= 1.0].mean(axis=0)
    assert np.all(np.abs(mean - exact) < 0.03 * RHO0 * G * 0.5), (mean - exact) / (RHO0 * G * 0.5)


def test_the_front_reaches_a_sensor_between_ritter_and_the_experiment(tmp_path, capsys):
    """Koshizuka & Oka's column (L x 2L, L = 1 m) in a tank 3 L long, a sensor low on the right
    wall (x = 3L): dry until Ritter's inviscid front, the fastest a dry-bed front runs
    (x - L = 2 sqrt(g H) t, at x = 3L: T = t sqrt(2g/L) = 1), could reach it, and wet before
    the measured front did (Z = 3 at T = 2.719); then loaded. The run's folder gets the
    sensors' table in analysis.json and report.html and their figure."""
    from sphillway.cli import main
    case_file = tmp_path / "db.toml"
    case_file.write_text('[case]\npreset = "dam-break"\ndx = 0.05\nt_end = 0.75\ntank_length = 3.0\n'
                         'sensors = [[3.0, 0.1], [3.0, 2.9]]\n')
    out = tmp_path / "run"
    assert main(["run", str(case_file), "--out", str(out), "--threads", "1"]) == 0
    analysis = json.loads((out / "analysis.json").read_text())
    low, high = analysis["wall_pressure"]["sensors"]
    T_wet = low["first_wet_s"] * math.sqrt(2.0 * G / 1.0)
    T_exp = float(np.interp(3.0, KOSHIZUKA_OKA_Z, KOSHIZUKA_OKA_T))
    assert 1.0 <= T_wet <= T_exp, (T_wet, T_exp)
    assert low["peak_pa"] > 0.0 and low["t_peak_s"] > low["first_wet_s"]
    assert high["first_wet_s"] is None and high["wet_fraction"] == 0.0  # 2.9 m up: the run-up does not get there by T = 3.3
    assert "front" in analysis  # K&O's shape: the front is compared
    report = (out / "report.html").read_text()
    assert "Pressure at the wall sensors" in report and (out / "wall_pressure.png").stat().st_size > 10_000


def test_the_front_is_compared_only_for_koshizuka_and_oka_s_column():
    from sphillway.analysis.run import dam_break_analysis

    class Run:
        case, series, gauges, summary = "dam-break", {"t": [0.0, 0.1], "front_x": [1.2, 1.3]}, {}, {}
        parameters = {"column_width_m": 1.2, "column_height_m": 0.6}
    out = dam_break_analysis(Run())
    assert "front" not in out and "H/L = 0.5" in out["front_note"]


@pytest.mark.parametrize("options, message", [
    ({"sensors": [[2.0, 0.5]]}, r"sensors\[0\] = \[2.0, 0.5\]: not on a wall of the tank"),
    ({"sensors": [[4.0, 0.5], [0.0, 3.5]]}, r"sensors\[1\] = \[0.0, 3.5\]: not on a wall"),
    ({"sensors": [[4.0, "a"]]}, r"sensors\[0\] = \[4.0, 'a'\]: must be two finite numbers"),
    ({"sensors": 4.0}, r"sensors = 4.0: must be a list of \[x, y\] points"),
    ({"tank_length": 0.5}, r"tank_length = 0.5 m: must be at least the column_width \(1.0 m\)"),
    ({"tank_height": 1.0}, r"tank_height = 1.0 m: must be at least the column_height \(2.0 m\)"),
    ({"sensor_interval": 0.0}, r"sensor_interval = 0.0 s: allowed range 1e-05 to 1 s"),
    ({"column_width": 0.05}, r"water column width and height"),
])
def test_bad_tank_keys_are_named_before_anything_is_built(options, message):
    with pytest.raises(CaseError, match=message):
        build_preset("dam-break", dx=0.02, **options)


def test_a_sensor_is_moved_onto_its_wall():
    """Within dx/2 of a wall a sensor is put on it, with the wall's inward normal."""
    case = build_preset("dam-break", dx=0.02, sensors=[[3.995, 0.3], [1.0, 0.004]])
    g = case.gauges[0]
    assert np.allclose(g.points, [[4.0, 0.3], [1.0, 0.0]]) and np.allclose(g.normals, [[-1.0, 0.0], [0.0, 1.0]])
    assert case.parameters["sensors_m"] == [[4.0, 0.3], [1.0, 0.0]]
