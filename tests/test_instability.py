"""NaN, a particle through a wall, or dt collapsing stop the run with the time, the
particle and the place, and keep the last good state."""
import h5py
import numpy as np
import pytest

from sphillway.cases import build_preset
from sphillway.solver.checks import InstabilityError
from sphillway.simulation import Simulation
from sphillway.core.state import FLUID


def _sim(tmp_path):
    return Simulation(build_preset("dam-break", dx=0.05, t_end=0.05), out_dir=tmp_path)


def _break_after(sim, steps, spoil):
    advance = sim.advance

    def spoiled():
        advance()
        if sim.step == steps:
            spoil(sim.model.particles)
    sim.advance = spoiled


def test_nan_stops_with_particle_and_last_good(tmp_path):
    sim = _sim(tmp_path)
    target = {}

    def spoil(p):
        i = int(np.flatnonzero(p.kind == FLUID)[7])
        target["pid"] = int(p.pid[i])
        p.u[i] = np.nan  # the next step spreads it; the check catches it there
    _break_after(sim, 5, spoil)
    with pytest.raises(InstabilityError, match=r"non-finite.*at t = .* s particle \d+ at \(x="):
        sim.run()
    with h5py.File(tmp_path / "last_good.h5") as f:
        assert f.attrs["step"] == sim.step - 1
        assert np.all(np.isfinite(f["x"][()])) and np.all(np.isfinite(f["rho"][()]))
    summary = (tmp_path / "summary.json").read_text()
    assert '"status": "unstable"' in summary and "non-finite" in summary


def test_escape_through_wall_is_reported(tmp_path):
    sim = _sim(tmp_path)

    def spoil(p):
        i = int(np.flatnonzero(p.kind == FLUID)[0])
        p.x[i] = -0.5  # behind the left wall
        p.u[i] = 0.0
        p.pid[i] = 123456
    _break_after(sim, 3, spoil)
    with pytest.raises(InstabilityError, match=r"escaped through a wall.*particle 123456"):
        sim.run()
    assert (tmp_path / "last_good.h5").exists()


def test_dt_collapse_is_reported(tmp_path):
    sim = _sim(tmp_path)
    sim.dt_floor = 1.0  # any dt is below this floor
    with pytest.raises(InstabilityError, match=r"time step collapsed to .* \(floor 1 s\) at t = "):
        sim.run()


def test_escape_means_behind_the_back_wall_layer():
    """A fluid particle among the wall's two layers (dx/2 and dx behind the wall line) is
    still held by them; half a spacing behind the back layer it has escaped."""
    from sphillway.solver.checks import ESCAPE_DEPTH, bad_code, floor_table
    dx = 0.01
    xs, ys = np.array([0.0, 1.0]), np.array([0.0, 0.0])
    x0, inv_bin, lowest = floor_table(xs, ys, 0.25 * dx)
    code = lambda y: bad_code(0.5, y, 0.0, 0.0, 1000.0, True, -1.0, 2.0, -1.0, 2.0, xs, ys, x0, inv_bin,
                              lowest, ESCAPE_DEPTH * dx, 500.0, 1500.0, 100.0)
    assert code(0.5 * dx) == 0 and code(-0.5 * dx) == 0 and code(-1.2 * dx) == 0
    assert code(-1.6 * dx) == 2


def test_a_fluid_state_no_water_has_is_an_instability():
    """A fluid density outside 0.5-1.5 rho0 or a speed above c0 (checks.DENSITY_BOUNDS) is a
    broken state, caught the step it appears; a wall particle's density is not checked."""
    from sphillway.solver.checks import bad_code, floor_table, state_limits
    from sphillway.physics.eos import TaitEOS
    xs, ys = np.array([0.0, 1.0]), np.array([0.0, 0.0])
    x0, inv_bin, lowest = floor_table(xs, ys, 0.0025)
    lo, hi, speed2 = state_limits(TaitEOS(c0=20.0))
    assert (lo, hi, speed2) == (500.0, 1500.0, 400.0)

    def code(rho, u=0.0, fluid=True):
        return bad_code(0.5, 0.5, u, 0.0, rho, fluid, -1.0, 2.0, -1.0, 2.0, xs, ys, x0, inv_bin, lowest, 0.015,
                        lo, hi, speed2)
    assert code(1000.0) == 0 and code(501.0) == 0 and code(1499.0) == 0 and code(1000.0, u=19.9) == 0
    assert code(499.0) == 3 and code(-34.0) == 3 and code(1501.0) == 3
    assert code(1000.0, u=20.1) == 4
    assert code(1600.0, fluid=False) == 0


def test_a_density_gone_wrong_stops_the_run_the_next_step(tmp_path):
    """One fluid particle's density spoiled (negative but finite, as the Zhou dam break's
    was): the next step's check stops the run, at the first particle out of bounds (the
    spoiled one, or a neighbour it flung faster than sound); before, nothing stopped it until
    the time step collapsed."""
    sim = _sim(tmp_path)

    def spoil(p):
        i = int(np.flatnonzero(p.kind == FLUID)[3])
        p.rho[i] = -34.0
        p.pid[i] = 654321
    _break_after(sim, 4, spoil)
    with pytest.raises(InstabilityError, match=r"(fluid density outside 0.5-1.5 rho0|fluid faster than the "
                                               r"sound speed c0) at t = .* particle \d+ at"):
        sim.run()
    assert sim.step == 5
    assert '"status": "unstable"' in (tmp_path / "summary.json").read_text()


def _fail_when_the_inlet_adds(sim, after_steps: int):
    """Spoil one fluid particle (NaN) right after the inlet's update of the first step past
    ``after_steps`` in which it added particles; returns what the test reads: the state
    before that step (by pid) and the ids it added."""
    inlet = sim.case.boundaries.inlet
    update, seen = inlet.update, {}

    def record_start():
        seen["before"] = sim.particles.copy()
    advance = sim.advance

    def advance_recorded():
        record_start()
        advance()
    sim.advance = advance_recorded

    def spoiled(p, t, dt):
        n = p.n
        update(p, t, dt)
        if sim.step >= after_steps and p.n > n and "added" not in seen:
            seen["added"] = set(p.pid[n:].tolist())
            p.u[int(np.flatnonzero(p.kind == FLUID)[0])] = np.nan
    inlet.update = spoiled
    return seen


def _by_pid(arrays: dict) -> dict:
    order = np.argsort(arrays["pid"])
    return {k: np.asarray(a)[order] for k, a in arrays.items()}


def test_last_good_of_an_inlet_step_is_the_state_before_it(tmp_path):
    """An instability in a step where the inlet added particles: ``last_good.h5`` holds the
    state before that step, every field matched by id, none of the new ids (before the fix it
    held the failed post-step state, or positions that no longer matched their ids)."""
    sim = Simulation(build_preset("channel", dx=0.025, t_end=2.0), out_dir=tmp_path)
    seen = _fail_when_the_inlet_adds(sim, 20)
    with pytest.raises(InstabilityError, match="non-finite"):
        sim.run()
    assert seen.get("added"), "the inlet added no particle in the run: the test did not test"
    before = seen["before"]
    with h5py.File(tmp_path / "last_good.h5") as f:
        good = _by_pid({k: f[k][()] for k in ("pid", "x", "y", "u", "v", "rho", "m", "kind")})
        assert f.attrs["step"] == sim.step - 1
    want = _by_pid({k: getattr(before, k) for k in ("pid", "x", "y", "u", "v", "rho", "m", "kind")})
    assert not seen["added"] & set(good["pid"].tolist())
    for k, a in want.items():
        np.testing.assert_array_equal(good[k], a, err_msg=k)
