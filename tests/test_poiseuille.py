"""The viscous term and the walls against a closed form: plane Poiseuille flow started from
rest (Morris, Fox & Zhu 1997, eq. 22), periodic along the plates, at three resolutions.

What was measured (t = 1.5 s, 98.7 % of the steady centreline speed; one thread):
error of the velocity profile / u_max against the closed form with the no-slip planes on the
drawn wall surfaces: 17.5 % (W/10), 9.8 % (W/20), 6.1 % (W/40); with the no-slip planes
dx/2 further out, on the front layer of wall particles: 3.3 %, 1.1 %, 1.5 %. The dynamic
boundary particles hold the fluid at their own position, not at the surface half a spacing
in front of them; the error against the drawn surface falls at first order in dx as the
offset does. A wrong viscosity (10 % off: ~7 % error), a missing no-slip (plug flow) or a
seam in the periodic domain fail these tests.
"""
import numba
import numpy as np
import pytest

from sphillway.analysis.convergence import observed_order
from sphillway.cases import build_preset, poiseuille as P
from sphillway.core.reference import poiseuille_start_up
from sphillway.simulation import Simulation


def _profile_errors(dx: float, times=(0.25, 1.5)) -> dict:
    """{t: (error with the no-slip plane on the drawn surface, on the front wall layer)}."""
    found = {}

    def measure(sim):
        p = sim.particles
        fluid = p.kind == 0
        x, speed = p.x[fluid], -p.v[fluid]
        drawn = poiseuille_start_up(x, sim.t, P.WIDTH, P.G, P.NU)
        behind = poiseuille_start_up(x + 0.5 * dx, sim.t, P.WIDTH + dx, P.G, P.NU)
        found[round(sim.t, 6)] = tuple(float(np.sqrt(np.mean((speed - e) ** 2)) / P.U_MAX) for e in (drawn, behind))
        y = p.y[fluid]  # no seam: the same mean speed in the upper and the lower half of the period
        upper = y > 0.5 * P.PERIOD
        assert speed[upper].mean() == pytest.approx(speed[~upper].mean(), rel=1e-3)
    sim = Simulation(build_preset("poiseuille", dx=dx, t_end=max(times)), snapshots=False)
    for t in times:
        sim.add_callback(_At(t), measure)
    sim.run()
    return found


class _At:
    """A schedule due once, at t (the time step lands on it)."""

    def __init__(self, t):
        self.t, self.done = t, False

    def due(self, step, t):
        if self.done or t < self.t * (1 - 1e-12):
            return False
        self.done = True
        return True

    def next_time(self, t):
        return float("inf") if self.done else self.t


@pytest.fixture(scope="module")
def errors():
    before = numba.get_num_threads()
    numba.set_num_threads(1)
    try:
        return {n: _profile_errors(P.WIDTH / n) for n in (10, 20, 40)}
    finally:
        numba.set_num_threads(before)


def test_poiseuille_profile_matches_the_closed_form_with_the_no_slip_plane_on_the_wall_particles(errors):
    for n, limit in ((10, 0.05), (20, 0.025), (40, 0.025)):
        assert errors[n][1.5][1] < limit, (n, errors[n])
    # during the start-up too: the viscous time scale W^2 / (pi^2 nu) is right
    assert errors[20][0.25][1] < 0.03, errors[20]


def test_poiseuille_error_against_the_drawn_walls_falls_at_first_order(errors):
    e = [errors[n][1.5][0] for n in (10, 20, 40)]
    assert e[0] > e[1] > e[2], e
    study = observed_order([P.WIDTH / n for n in (10, 20, 40)], e)
    assert 0.5 < study["p"] < 1.5, study


def test_poiseuille_refuses_a_spacing_that_does_not_tile_the_channel():
    from sphillway.cases.case import CaseError
    with pytest.raises(CaseError, match="must divide the width"):
        build_preset("poiseuille", dx=0.003)
    with pytest.raises(CaseError, match="viscous limit"):
        build_preset("poiseuille", dx=P.WIDTH / 80, c0=1.0)
    assert build_preset("poiseuille", dx=P.WIDTH / 80).eos.c0 > 1.0  # the default c0 keeps the limit


def test_a_periodic_case_is_refused_by_the_cuda_backend():
    from sphillway.backends import BackendError
    with pytest.raises(BackendError, match="periodic"):
        Simulation(build_preset("poiseuille"), backend="cuda")


def test_the_case_file_of_the_preset_carries_its_own_scheme(tmp_path):
    """`sphillway new poiseuille` writes the preset's viscosity and no SPS, and the file
    builds the preset's scheme (gravity G included), not the spillways' standard one."""
    from sphillway.cases.casefile import case_template, load_case_file
    path = tmp_path / "p.toml"
    path.write_text(case_template("poiseuille"))
    text = path.read_text()
    assert "nu0 = 0.001" in text and "sps = false" in text and "alpha = 0.0" in text
    case = load_case_file(path)
    assert case.scheme == build_preset("poiseuille").scheme
    assert case.scheme.gravity == P.G and case.scheme.laminar.nu0 == P.NU and case.scheme.sps is None


def test_free_slip_walls_let_the_column_fall_as_a_plug():
    """Between free-slip plates (``wall_slip = "free-slip"``: no viscous force from the walls)
    the body force G accelerates every particle alike, v = -G t with no shear to slow the
    fluid next to the plates; with no-slip walls the same run has the start-up profile of the
    closed form, the fluid next to a plate slower than the centre."""
    t_end = 0.2
    falls = {}
    for slip in ("free-slip", "no-slip"):
        case = build_preset("poiseuille", dx=P.WIDTH / 20, t_end=t_end, scheme=P.own_scheme().with_(wall_slip=slip))
        sim = Simulation(case, snapshots=False)
        sim.run()
        p = sim.particles
        fluid = p.kind == 0
        falls[slip] = (p.x[fluid], -p.v[fluid])
    x, fall = falls["free-slip"]
    np.testing.assert_allclose(fall, P.G * t_end, rtol=0.01)
    x, fall = falls["no-slip"]
    near_wall = np.abs(x - 0.5 * P.WIDTH) > 0.4 * P.WIDTH
    assert fall[near_wall].mean() < 0.8 * P.G * t_end
    np.testing.assert_allclose(fall, poiseuille_start_up(x, t_end, P.WIDTH, P.G, P.NU), atol=0.05 * P.U_MAX)
