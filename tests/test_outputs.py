"""A run as a user makes it: the CLI writes summary.json, series.csv, HDF5 and VTK
snapshots with a ParaView index, and PNG figures."""
import json
import xml.etree.ElementTree as ET

import meshio
import numpy as np

from sphillway.cli import main
from sphillway.io.hdf5 import read_snapshots
from sphillway.io.series import read_series


def test_cli_run_writes_everything(tmp_path, capsys):
    out = tmp_path / "db"
    assert main(["run", "dam-break", "--dx", "0.05", "--t-end", "0.1", "--out", str(out)]) == 0
    assert "results and figures in" in capsys.readouterr().out
    s = json.loads((out / "summary.json").read_text())
    for key in ("particles", "steps", "simulated_time_s", "wall_s", "cpu_s", "cpu_us_per_particle_step",
                "dt_min_s", "dt_mean_s", "dt_max_s", "mass_in_kg_per_m", "mass_out_kg_per_m",
                "mass_present_kg_per_m", "threads", "peak_memory_mb"):
        assert key in s, key
    assert s["simulated_time_s"] == 0.1 and s["status"] == "finished"
    assert s["dt_min_s"] >= 0.25 * s["dt_max_s"]  # landing on output times never takes tiny steps
    series = read_series(out / "series.csv")
    assert series["t"][0] == 0.0 and series["front_x"][0] == 1.0 and series["wall_height"][0] == 2.0
    assert np.all(np.diff(series["front_x"]) >= -0.05)  # the surge moves forward
    snaps = read_snapshots(out / "snapshots.h5")
    assert [round(t, 9) for t, _ in snaps] == [0.0, 0.05, 0.1]
    assert snaps[-1][1]["p"].shape == snaps[-1][1]["x"].shape
    pvd = ET.parse(out / "particles.pvd").getroot()
    files = [d.get("file") for d in pvd.iter("DataSet")]
    assert len(files) == 3
    mesh = meshio.read(out / files[-1])
    assert mesh.points.shape[0] == s["particles"]
    assert np.allclose(mesh.points[:, 0], snaps[-1][1]["x"])
    assert np.allclose(np.ravel(mesh.point_data["rho"]), snaps[-1][1]["rho"])
    for png in ("snapshot_final.png", "snapshots.png", "front_vs_experiment.png"):
        assert (out / png).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
