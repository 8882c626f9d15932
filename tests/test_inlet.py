"""The inlet buffer (sphillway.boundaries.inlet): exactly q enters whatever the depth, the
mass balance closes, the line neither piles particles up nor opens gaps, the state resumes
bitwise, and bad input is refused before compute."""
import math

import numba
import numpy as np
import pytest

from sphillway.boundaries.inlet import Hydrograph, InletError
from sphillway.cases import CaseError, build_preset
from sphillway.core.schedules import IterationInterval
from sphillway.simulation import Simulation
from sphillway.core.state import BUFFER, FLUID

DX = 0.02


@pytest.fixture(scope="module")
def channel_run():
    """The coarse channel, 8 s: flat bed, inlet, free overfall."""
    sim = Simulation(build_preset("channel", dx=DX, t_end=8.0))
    summary = sim.run()
    return sim, summary


def test_exactly_q_enters(channel_run):
    """The buffer carries u_in = q / (n dx) on its n rows: the volume that crossed the line,
    count x dx^2, is the integral of q(t) (ramp 0.5 s) to within the one column in transit."""
    sim, summary = channel_run
    inlet = sim.case.inlet
    q, ramp, t = 0.06, 0.5, summary["simulated_time_s"]
    volume = q * (t - 0.5 * ramp)
    column = inlet.rows() * DX * DX
    assert abs(inlet.count_in * DX * DX - volume) <= column + 1e-12
    assert summary["inlet"]["particles_back"] == 0


def test_mass_balance_closes_to_round_off(channel_run):
    _, s = channel_run
    assert s["status"] == "finished"
    assert s["mass_in_kg_per_m"] > s["mass_initial_kg_per_m"]
    assert abs(s["mass_balance_error_kg_per_m"]) < 1e-9 * s["mass_in_kg_per_m"]
    assert s["mass_out_kg_per_m"] > 0.0  # the water reached the overfall


def test_no_pile_up_or_gap_at_the_line(channel_run):
    """Fluid per unit area in the first 4 columns past the line, under the level, against
    the lattice's 1 / dx^2: within 10 %."""
    sim, _ = channel_run
    p, inlet = sim.particles, sim.case.inlet
    depth = inlet.level - inlet.bed
    strip = (p.kind == FLUID) & (p.x >= inlet.x_line) & (p.x < inlet.x_line + 4 * DX) & (p.y < inlet.level)
    density = np.count_nonzero(strip) / (4 * DX * depth) * DX * DX
    assert 0.9 < density < 1.1, density
    buffer = p.kind == BUFFER
    assert np.count_nonzero(buffer) == inlet.columns * inlet.rows()
    assert np.all(p.x[buffer] < inlet.x_line) and np.all(p.x[buffer] > inlet.x_line - inlet.width)


def test_discharge_downstream_follows_the_inlet(channel_run):
    """q through the mid-channel section over t = 5-8 s, from the mass crossings, against the
    imposed q: within 3 % (the channel has drained its initial storage by then: 1 s block
    means, the presets' delta-shifting scheme, 1.223, 1.109, 1.056 q over t = 2-5 s, then
    1.035, 1.022, 1.015 to 8 s; at this coarse dx the blocks scatter by +-3.5 %, so the window
    is 3 s long; with artificial viscosity alpha 0.02 the bed held more water back and the
    drain ended a second sooner: 1.142, 1.042, then 1.022, 1.035, 1.015, 1.002; the 1 %
    acceptance is the dx 0.01 run in docs/validation)."""
    sim, _ = channel_run
    g = sim.gauges.samples["discharge"]
    t, qm = np.asarray(g["t"]), np.asarray(g["q_mass"], float)
    late = (t > 5.0) & np.isfinite(qm)
    assert abs(qm[late].mean() / 0.06 - 1.0) < 0.03


def test_inlet_run_resumes_bitwise(tmp_path):
    before = numba.get_num_threads()
    numba.set_num_threads(1)
    try:
        ref = Simulation(build_preset("channel", dx=0.025, t_end=0.6))
        ref.run()
        a = Simulation(build_preset("channel", dx=0.025, t_end=0.6), out_dir=tmp_path,
                       snapshots=False, checkpoint_every=IterationInterval(500))
        pause = (7 * ref.step // 10) | 1  # past a checkpoint, between two (odd: not a multiple of 500)
        assert a.run(stop_step=pause)["status"] == "paused"
        b = Simulation.resume(tmp_path)
        b.run()
    finally:
        numba.set_num_threads(before)
    assert b.step == ref.step
    pa, pb = ref.particles, b.particles
    oa, ob = np.argsort(pa.pid), np.argsort(pb.pid)
    for k in ("x", "y", "u", "v", "rho", "m", "kind"):
        assert np.array_equal(getattr(pa, k)[oa], getattr(pb, k)[ob]), k
    assert ref.case.inlet.state() == b.case.inlet.state()


def test_mls_extrapolation_is_exact_for_a_linear_density():
    """First-order MLS reproduces a linear field: fluid on a lattice right of the line with
    rho = 1000 + 30 x + 50 y (x, y in m) gives exactly that density at buffer points left of
    the line (the mirrored ghost point, then the gradient back); with the moment matrix
    degenerate (one row of fluid) it falls back to the Shepard average."""
    from sphillway.boundaries.inlet import make_mls_density
    from sphillway.geometry import fill_rectangle
    from sphillway.physics.kernels import WENDLAND
    dx, h = 0.01, 0.013
    mls = make_mls_density(WENDLAND)
    x, y = fill_rectangle(0.0, 0.0, 0.2, 0.2, dx)
    rho = 1000.0 + 30.0 * x + 50.0 * y
    bx, by = np.array([-0.005, -0.015, -0.035]), np.array([0.1, 0.1, 0.1])
    got = mls(bx, by, 0.0, x, y, rho * dx * dx, rho, h, np.zeros(3))
    assert np.allclose(got, 1000.0 + 30.0 * bx + 50.0 * by, rtol=0, atol=1e-9)
    row = np.abs(y - 0.105) < 1e-9  # one row: no vertical moment, Shepard fallback
    got = mls(bx[:1], by[:1] + 0.005, 0.0, x[row], y[row], rho[row] * dx * dx, rho[row], h, np.zeros(1))
    near = row & (np.hypot(x - 0.005, y - 0.105) < 2 * h)
    assert rho[near].min() <= got[0] <= rho[near].max()


def test_mls_inlet_runs_with_its_mass_balance():
    case = build_preset("channel", dx=DX, t_end=0.5, inlet_density="mls")
    s = Simulation(case).run()
    assert s["status"] == "finished" and abs(s["mass_balance_error_kg_per_m"]) < 1e-9 * s["mass_in_kg_per_m"]
    assert case.inlet.count_in > 0


def test_hydrograph_table_and_ramp(tmp_path):
    f = tmp_path / "q.csv"
    f.write_text("t_s,q_m2_per_s\n0,0.02\n2,0.06\n4,0.06\n")
    hg = Hydrograph.from_csv(f, ramp=1.0)
    assert hg.q(0.0) == 0.0 and math.isclose(hg.q(0.5), 0.5 * 0.03)
    assert math.isclose(hg.q(1.0), 0.04) and hg.q(3.0) == 0.06 and hg.q(10.0) == 0.06
    case = build_preset("meireles-matos", dx=0.025, inflow="inlet", hydrograph=str(f), t_end=0.01)
    assert case.inlet.hydrograph.peak == 0.06
    from sphillway.cases.casefile import load_case_file
    (tmp_path / "case.toml").write_text('[case]\npreset = "channel"\nhydrograph = "q.csv"\n')
    assert load_case_file(tmp_path / "case.toml").inlet.hydrograph.values == (0.02, 0.06, 0.06)


@pytest.mark.parametrize("text", ["t_s,q_m2_per_s\n0,0.02\n2,0.06\n", "0,0.02\n2,0.06\n",
                                  "\ufefft_s,q\n0,0.02\n2,0.06\n", "\ufeff0,0.02\n2,0.06\n",
                                  "# a comment\n\n0,0.02\n\n2,0.06\n"])
def test_a_hydrograph_with_or_without_header_or_bom_keeps_every_row(tmp_path, text):
    """Header or none, a spreadsheet's byte-order mark or none: the same two rows (before, a
    file without a header lost its first row, and a BOM made a header of the first data row)."""
    f = tmp_path / "q.csv"
    f.write_text(text, encoding="utf-8")
    hg = Hydrograph.from_csv(f)
    assert hg.times == (0.0, 2.0) and hg.values == (0.02, 0.06)


def test_a_hydrograph_that_is_a_folder_says_so(tmp_path):
    with pytest.raises(ValueError, match="is a folder"):
        Hydrograph.from_csv(tmp_path)


@pytest.mark.parametrize("text, message", [
    ("t,q\n0,0.02\n0,0.03\n", "times must increase"),
    ("t,q\n0,-0.01\n", "allowed range 0 to"),
    ("t,q\n0,abc\n", "line 2 of q.csv .* is not 2 numbers"),
    ("t,q\n", "no rows"),
])
def test_bad_hydrograph_is_refused(tmp_path, text, message):
    f = tmp_path / "q.csv"
    f.write_text(text)
    with pytest.raises(CaseError, match=message):
        build_preset("meireles-matos", dx=0.025, inflow="inlet", hydrograph=str(f))


@pytest.mark.parametrize("preset, options, message", [
    ("meireles-matos", {"hydrograph": "/nonexistent.csv"}, "no such file"),
    ("meireles-matos", {"approach_depth": 0.6}, "approach floor cannot lie below"),
    ("meireles-matos", {"approach_length": 10.5}, "allowed range 0.1 to 10"),
    ("meireles-matos", {"approach_length": 6.95}, "outside the flume"),
    ("dahua-45", {"approach_length": 7.99}, "outside the flume"),
    ("meireles-matos", {"inlet_columns": 2}, "allowed range 3 to 12"),
    ("meireles-matos", {"inlet_density": "linear"}, "'hydrostatic' or 'mls'"),
    ("dahua", {"inflow": "pump"}, "'paddle' or 'inlet'"),
    ("channel", {"q": 0.9}, "allowed range 0.005 to 0.5"),
])
def test_bad_inlet_input_is_refused(preset, options, message):
    options = {"inflow": "inlet", **options} if preset != "channel" else options
    with pytest.raises(CaseError, match=message):
        build_preset(preset, dx=0.025, **options)


def test_buffer_narrower_than_the_kernel_support_is_refused():
    from sphillway.solver.scheme import Scheme
    wide = Scheme.standard(alpha=0.02).with_(h_factor=2.0)  # 2h = 4 dx > 3 columns
    with pytest.raises(CaseError, match="narrower than the kernel support"):
        build_preset("channel", dx=DX, inlet_columns=3, scheme=wide)


def test_discharge_gauge_follows_new_particles():
    """Particles the inlet creates get new ids, unique and above every earlier one, numbered
    up to next_pid; and the gauge counts their crossings: its net mass through the section,
    sum q_mass dt rho0 over the samples, equals the fluid mass found downstream of the
    section at the end minus at the start plus what the outlet removed (the balance closes to
    round-off only if the new particles' crossings are counted: by t = 4 s most of the water
    passing the mid-channel section was fed by the inlet). (Before: ``pid.max() >=
    next_pid - 1`` and a finite q.)"""
    case = build_preset("channel", dx=0.025, t_end=4.0)
    first = case.particles.pid.max()
    gauge = next(g for g in case.gauges if g.name == "discharge")
    sim = Simulation(case)
    start = sim.particles.copy()
    from sphillway.core.schedules import IterationInterval
    duplicated = []  # steps after which two particles shared an id
    sim.add_callback(IterationInterval(1), lambda s: np.unique(s.particles.pid).size == s.particles.n
                     or duplicated.append(s.step))
    sim.run()
    p = sim.particles
    assert not duplicated and p.pid.max() < sim.case.inlet.next_pid
    new = p.pid > first
    assert new.sum() > 0.3 * np.count_nonzero(p.kind == 0)
    downstream = lambda q: math.fsum(q.m[(q.kind == 0) & (q.x > gauge.x0)])
    rec = sim.gauges.samples["discharge"]
    t, qm = np.asarray(rec["t"], float), np.asarray(rec["q_mass"], float)
    assert t[0] == 0.0 and t[-1] == pytest.approx(4.0)
    crossed = math.fsum(qm[1:] * np.diff(t)) * case.eos.rho0
    removed = math.fsum(r["mass_kg_per_m"] for r in sim.outflow_rows)
    assert crossed == pytest.approx(downstream(p) - downstream(start) + removed, rel=1e-9)
    assert np.any(new & (p.kind == 0) & (p.x > gauge.x0))  # fed particles past the section


def test_an_inlet_input_error_is_one_line_on_the_command_line(tmp_path, capsys):
    """A bad hydrograph through ``sphillway run``: exit 2, one ``sphillway: error:`` line naming
    the key, nothing computed. (Before: a test of the exception's base class.)"""
    from sphillway.cli import main
    (tmp_path / "q.csv").write_text("t,q\n0,0.02\n0,0.03\n")
    rc = main(["run", "channel", "--hydrograph", str(tmp_path / "q.csv"), "--out", str(tmp_path / "run")])
    err = capsys.readouterr().err
    lines = [line for line in err.splitlines() if line.startswith("sphillway: error:")]
    assert rc == 2 and len(lines) == 1 and "hydrograph" in lines[0] and "times must increase" in lines[0]
    assert not (tmp_path / "run").exists()


def test_power_law_profile_carries_q_in_the_shape_of_open_channel_flow():
    """inlet_profile = "power": the rows move at u_k ~ (z_k / d)^(1/7) (z_k the row's height
    over the bed, d the depth), sum_k u_k dx = q exactly, and the lowest row is the slowest."""
    inlet = build_preset("channel", dx=DX, inlet_profile="power").inlet
    inlet.level = inlet.bed + 0.2
    n, q = inlet.rows(), inlet.hydrograph.q(10.0)
    u = inlet._speeds(10.0)[:n]
    z = inlet._row_y(np.arange(n)) - inlet.bed
    assert math.isclose(u.sum() * DX, q, rel_tol=1e-12)
    assert np.allclose(u / u[-1], (z / z[-1]) ** (1.0 / 7.0), rtol=1e-12)
    assert u[0] < q / (n * DX) < u[-1]


def test_power_law_inlet_feeds_q_in_a_run():
    """The channel fed with the power-law profile: the volume that crossed the line is the
    integral of q(t) to within the one column in transit, and the mass balance closes."""
    sim = Simulation(build_preset("channel", dx=DX, t_end=2.0, inlet_profile="power"))
    s = sim.run()
    inlet = sim.case.inlet
    volume = 0.06 * (s["simulated_time_s"] - 0.25)
    assert abs(inlet.count_in * DX * DX - volume) <= inlet.rows() * DX * DX + 1e-12
    assert abs(s["mass_balance_error_kg_per_m"]) < 1e-9 * s["mass_in_kg_per_m"]


def test_the_level_and_profile_are_probed_every_fiftieth_of_their_time_constant(monkeypatch):
    """The probe (level and profile, filtered with time constant level_tau) runs at the first
    step ending level_tau / 50 or more after the last one, not every step; its filter weight
    follows the time since the last probe, so a level relaxes as exp(-t / level_tau) whatever
    the interval; a state restored from a run that did not keep the probe's time probes at
    the next step."""
    from sphillway.boundaries.inlet import PROBES_PER_TAU, Inlet
    case = build_preset("channel", dx=DX, t_end=0.3)
    inlet = case.inlet
    calls = []
    probe = Inlet._probe
    monkeypatch.setattr(Inlet, "_probe", lambda self, *a: (calls.append(a[-2]), probe(self, *a)))
    sim = Simulation(case)
    sim.run()
    interval, dt = inlet.level_tau / PROBES_PER_TAU, max(sim.dts)
    gaps = np.diff(calls)
    assert np.all(gaps >= interval) and np.all(gaps < interval + dt)
    assert 0.3 / (interval + dt) - 1 <= len(calls) <= 0.3 / interval and len(calls) < sim.step / 3
    # a constant measured level M, probed at intervals of 0.2 tau, then of 0.01 tau: the level
    # follows M (1 - exp(-t / tau)) exactly at both
    monkeypatch.setattr(Inlet, "_probe", probe)
    monkeypatch.setattr(inlet, "_measure", lambda p, x, rows: (inlet.bed + 0.1, np.full(rows, np.nan)))
    for every in (0.2, 0.01):
        inlet.level, inlet.probed_at, tau = inlet.bed, 0.0, inlet.level_tau
        for k in range(1, round(2.0 / every) + 1):
            inlet._probe(sim.particles, inlet.x_line, k * every * tau, dt)
        assert math.isclose(inlet.level - inlet.bed, 0.1 * (1.0 - math.exp(-2.0)), rel_tol=1e-12)
    state = inlet.state()
    del state["probed_at"]
    inlet.probed_at = sim.t
    inlet.restore(state)
    assert math.isnan(inlet.probed_at) and inlet.probe_due(sim.t + 1e-9)


def test_near_bed_speed_compares_the_fluid_past_the_line_with_the_buffers_lowest_row():
    """The measure of issue 27 item 2 on a made-up snapshot: the buffer's lowest row at
    0.5 m/s (its upper row, faster, left out), the fluid in that band just past the line at
    0.55 m/s (a particle above the band and one beyond 4 dx left out): ratio 1.1."""
    from sphillway.analysis.channel import near_bed_speed
    from sphillway.core.state import BUFFER, FLUID
    dx = 0.01
    x = np.array([-0.015, -0.005, -0.015, 0.005, 0.015, 0.005, 0.2])
    y = np.array([0.005, 0.005, 0.015, 0.005, 0.006, 0.016, 0.005])
    u = np.array([0.5, 0.5, 0.9, 0.55, 0.55, 2.0, 3.0])
    kind = np.array([BUFFER, BUFFER, BUFFER, FLUID, FLUID, FLUID, FLUID])
    got = near_bed_speed([(1.0, {"x": x, "y": y, "u": u, "kind": kind})] * 2, 0.0, dx)
    assert got["snapshots"] == 2 and got["buffer_row_u_m_per_s"] == 0.5
    assert abs(got["ratio_mean"] - 1.1) < 1e-12 and got["ratio_min"] == got["ratio_max"]
    assert near_bed_speed([], 0.0, dx) == {"snapshots": 0}
