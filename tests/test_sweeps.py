"""Design sweeps on Dask distributed (issue 6): a tiny sweep on a LocalCluster, a failing
variant recorded while the others finish, a re-run that skips what is done, a killed
worker's run resumed from its checkpoint, and the steady-state stop."""
import csv
import json
import os
import signal
import time

import pytest

from sphillway.cases import CaseError, build_preset
from sphillway.cli import main
from sphillway.sweeps import SweepSpec, run_variant

TINY = """
[sweep]
base = "meireles-matos"
steady_stop = false
checkpoint_every = 5.0

[base_options]
dx = 0.025
t_end = 0.15

[vary]
hc = [0.0635, 0.0716]

[[variants]]
c0 = 1.0   # far too soft: the water is squeezed to 1.5 rho0 at the floor, the run stops as unstable
"""


def rows(path):
    with open(path) as f:
        return {r["variant"]: r for r in csv.DictReader(f)}


def test_tiny_sweep_records_a_failure_and_reruns_nothing(tmp_path, capsys):
    spec = tmp_path / "tiny.toml"
    spec.write_text(TINY)
    out = tmp_path / "out"
    assert main(["sweep", str(spec), "--out", str(out), "--workers", "2"]) == 1  # one run did not finish
    table = rows(out / "sweep.csv")
    assert set(table) == {"000_hc-0.0635", "001_hc-0.0716", "002_c0-1.0"}
    assert table["000_hc-0.0635"]["status"] == table["001_hc-0.0716"]["status"] == "finished"
    assert table["002_c0-1.0"]["status"] == "unstable" and "density outside" in table["002_c0-1.0"]["error"]
    # the designer's columns (issue 28), to rank variants by
    assert {"sidewall_height_m", "toe_froude", "basin_length_m", "cavitation_index_min",
            "efficiency_chute_end_aerated"} <= set(table["000_hc-0.0635"])
    for name in table:
        assert (out / name / "summary.json").exists()
    page = (out / "sweep.html").read_text()
    assert "<table>" in page and "<img" in page and "000_hc-0.0635" in page
    # 0.15 s is too short for water to reach the chute: no dissipation to rank by, and the page says so
    assert "No finished run to rank" in page
    printed = capsys.readouterr().out
    assert "2 of 3 runs finished; not finished: 002_c0-1.0" in printed
    stamps = {n: (out / n / "summary.json").stat().st_mtime_ns for n in table}
    t0 = time.perf_counter()
    assert main(["sweep", str(spec), "--out", str(out)]) == 1  # everything is done: no cluster, no run
    assert time.perf_counter() - t0 < 30
    assert stamps == {n: (out / n / "summary.json").stat().st_mtime_ns for n in table}


def test_sweep_file_errors_name_the_variant_and_the_range(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text(TINY.replace("hc = [0.0635, 0.0716]", "hc = [0.0635, 0.5]"))
    with pytest.raises(CaseError, match=r"variant 001_hc-0.5 .*hc = 0.5 m: allowed range 0.02 to 0.15"):
        SweepSpec.load(bad).variants()
    bad.write_text(TINY.replace("[vary]", "[vary]\nstepz = [1, 2]"))
    with pytest.raises(CaseError, match="unknown key 'stepz'"):
        SweepSpec.load(bad).variants()
    bad.write_text(TINY.replace("steady_stop", "steady_stopp"))
    with pytest.raises(CaseError, match="did you mean 'steady_stop'"):
        SweepSpec.load(bad)
    assert main(["sweep", str(bad), "--out", str(tmp_path / "o")]) == 2


def test_new_sweep_example_is_a_valid_sweep(tmp_path, capsys):
    assert main(["new-sweep", "dahua"]) == 0
    path = tmp_path / "sweep.toml"
    path.write_text(capsys.readouterr().out)
    variants = SweepSpec.load(path).variants()
    assert [v.options["preset"] for v in variants] == ["dahua-31", "dahua-45", "dahua-62"]


def test_a_killed_workers_run_is_resumed_on_another_worker(tmp_path):
    from dask.distributed import Client, LocalCluster
    out = tmp_path / "run"
    spec = build_preset("meireles-matos", dx=0.025, t_end=0.5).spec
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster, \
            Client(cluster) as client:
        fut = client.submit(run_variant, "v", spec, str(out), None, 1.0, pure=False)
        deadline = time.time() + 300
        while not (out / "checkpoint.h5").exists():
            assert time.time() < deadline and not fut.done(), "no checkpoint written"
            time.sleep(0.2)
        running = [w for w, keys in client.processing().items() if fut.key in keys]
        assert running, "the task is not on a worker"
        pid = client.run(os.getpid, workers=running)[running[0]]
        os.kill(pid, signal.SIGKILL)
        row = fut.result(timeout=600)
    assert row["status"] == "finished"
    summary = json.loads((out / "summary.json").read_text())
    assert summary["simulated_time_s"] == pytest.approx(0.5)
    assert len(summary["resumed_at_s"]) >= 1 and summary["resumed_at_s"][0] > 0.0  # it went on from the checkpoint


def test_steady_stop_ends_a_settled_run_and_records_why(tmp_path):
    from sphillway.analysis.steady_stop import SteadyStop
    from sphillway.simulation import Simulation
    case = build_preset("meireles-matos", dx=0.025, t_end=0.6)
    # settled by construction: a synthetic discharge record, constant since t = 0
    sim = Simulation(case, out_dir=tmp_path, snapshots=False,
                     steady_stop=SteadyStop(tolerance=0.05, window=2.0, check_every=0.1))
    rec = sim.gauges.samples["discharge"]
    stop = sim.steady_stop
    t = [0.02 * k for k in range(301)]
    record = {"t": t, "q_mass": [0.06] * len(t), "q_velocity": [0.06] * len(t)}
    assert stop.settled({}, 6.0) is None  # no discharge gauge: never stops
    found = stop.settled({"discharge": record}, 6.0)
    assert found["reason"] == "steady" and found["window"]["steady"]
    assert "within 5 %" in found["criterion"]
    assert rec["t"] == []  # the simulation's own record is untouched
    # the outlet still passing less than the crest (the chute filling): not steady yet
    filling = [{"t": 0.1 * k, "mass_kg_per_m": 0.1 * 0.06 * 1000.0 * 0.8} for k in range(61)]
    assert SteadyStop(window=2.0).settled({"discharge": record}, 6.0, filling) is None
    passing = [r | {"mass_kg_per_m": 0.1 * 0.06 * 1000.0} for r in filling]
    found = SteadyStop(window=2.0).settled({"discharge": record}, 6.0, passing)
    assert found["q_outlet_m2_per_s"] == pytest.approx(0.06, rel=0.03) and "outlet" in found["criterion"]
    # the outlet still rising through the crest's q (0.7 q to 1.3 q over the window: its mean
    # is q): the chute is still filling, not steady (a mean alone let it stop)
    rising = [{"t": 0.1 * k, "mass_kg_per_m": 0.1 * 0.06 * 1000.0 * (0.4 + 0.6 * 0.1 * k / 3.0)} for k in range(61)]
    w = found["window"]
    mean = sum(r["mass_kg_per_m"] for r in rising if w["t0_s"] < r["t"] <= w["t1_s"]) / 1000.0 / (w["t1_s"] - w["t0_s"])
    assert mean == pytest.approx(0.06, rel=0.05)  # what the old test compared
    assert SteadyStop(window=2.0).settled({"discharge": record}, 6.0, rising) is None
    with pytest.raises(ValueError, match="steady_tolerance"):
        SteadyStop(tolerance=2.0)


def test_best_variant_by_the_stated_criterion():
    from sphillway.sweeps import best_variant
    rows = {"a": {"status": "finished", "efficiency_chute_end": 0.70},
            "b": {"status": "finished", "efficiency_chute_end": 0.81},
            "c": {"status": "unstable", "efficiency_chute_end": 0.95},   # not a candidate
            "d": {"status": "finished", "efficiency_chute_end": None}}
    assert best_variant(rows, "efficiency_chute_end") == "b"


def test_a_run_with_a_steady_stop_ends_when_it_fires(tmp_path):
    from sphillway.analysis.steady_stop import SteadyStop
    from sphillway.simulation import Simulation

    class FiresAt(SteadyStop):
        def settled(self, samples, t, outflow=None, rho0=1000.0):
            return {"reason": "steady", "t_stop_s": t, "window": {"t0_s": 0.0}} if t >= 0.05 else None
    sim = Simulation(build_preset("meireles-matos", dx=0.025, t_end=0.6), out_dir=tmp_path,
                     snapshots=False, steady_stop=FiresAt())
    summary = sim.run()
    assert summary["status"] == "finished" and summary["stop"]["reason"] == "steady"
    assert 0.05 <= summary["simulated_time_s"] < 0.06
    assert json.loads((tmp_path / "summary.json").read_text())["stop"]["reason"] == "steady"


def test_steady_stop_on_the_command_line_checks_its_input(capsys):
    assert main(["run", "dam-break", "--dx", "0.1", "--steady-stop", "--out", "/nonexistent/x"]) == 2
    assert "--steady-stop needs a discharge gauge" in capsys.readouterr().err
    with pytest.raises(SystemExit) as stop:  # a usage error, found while parsing the command line
        main(["run", "meireles-matos", "--dx", "0.025", "--steady-stop", "--steady-window", "1",
              "--out", "/nonexistent/x"])
    assert stop.value.code == 2
    assert "sphillway: error: argument --steady-window: steady_window = 1.0 s: allowed range 2 to 1000 s" in \
        capsys.readouterr().err


def test_a_sweep_varies_the_inflow_and_the_inlet_keys(tmp_path):
    """Sweep files know the inlet's keys: paddle against inlet, two approach lengths."""
    spec = tmp_path / "inflow.toml"
    spec.write_text(TINY.replace("hc = [0.0635, 0.0716]", 'inflow = ["paddle", "inlet"]')
                    .replace("c0 = 1.0   # far too soft: the water is squeezed to 1.5 rho0 at the floor, the run stops as unstable",
                             'inflow = "inlet"\napproach_length = 0.8'))
    from sphillway.cases import rebuild
    cases = {v.name: rebuild(v.spec) for v in SweepSpec.load(spec).variants()}  # as a worker rebuilds them
    assert set(cases) == {"000_inflow-paddle", "001_inflow-inlet", "002_inflow-inlet-approach-length-0.8"}
    assert cases["000_inflow-paddle"].inlet is None and cases["001_inflow-inlet"].inlet is not None
    assert cases["002_inflow-inlet-approach-length-0.8"].inlet.x_line == pytest.approx(7.0 - 0.8)


def test_a_sweep_varies_scheme_keys_on_a_preset_or_a_case_file(tmp_path):
    """[scheme] keys in [vary]: DBC against mDBC + delta 0.05, each variant's scheme in its spec
    (what a worker rebuilds); on a case-file base the varied key wins over the file's."""
    from sphillway.cases import rebuild
    spec = tmp_path / "walls.toml"
    spec.write_text(TINY.replace("hc = [0.0635, 0.0716]", 'boundary = ["dbc", "mdbc"]')
                    .replace("c0 = 1.0   # far too soft: the water is squeezed to 1.5 rho0 at the floor, the run stops as unstable",
                             'boundary = "mdbc"\ndelta = 0.05'))
    cases = {v.name: rebuild(v.spec) for v in SweepSpec.load(spec).variants()}
    assert [c.scheme.boundary for c in cases.values()] == ["dbc", "mdbc", "mdbc"]
    assert cases["002_boundary-mdbc-delta-0.05"].scheme.diffusion.delta == 0.05
    assert cases["000_boundary-dbc"].scheme.wall_layers is None and cases["001_boundary-mdbc"].scheme.wall_layers == 3
    base = tmp_path / "mm.toml"
    base.write_text('[case]\npreset = "meireles-matos"\ndx = 0.025\nt_end = 0.1\n[scheme]\nboundary = "mdbc"\n')
    spec.write_text(f'[sweep]\nbase = "{base}"\n[vary]\nboundary = ["dbc"]\ndelta = [0.0, 0.1]\n')
    cases = [rebuild(v.spec) for v in SweepSpec.load(spec).variants()]
    assert [(c.scheme.boundary, c.scheme.diffusion is not None) for c in cases] == [("dbc", False), ("dbc", True)]
    spec.write_text(TINY.replace("hc = [0.0635, 0.0716]", 'boundary = ["dbc", "ghost"]'))
    with pytest.raises(CaseError, match="boundary.*dbc.*mdbc"):
        SweepSpec.load(spec).variants()
