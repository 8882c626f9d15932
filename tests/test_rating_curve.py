"""The crest's rating curve from one run fed a rising hydrograph (issue 28 item 6): the weir
relation against a worked number, the curve read back from gauge records made with a known
law, and ``sphillway rating`` on a run."""
import json
import math

import numpy as np
import pytest

from sphillway.analysis.hydraulics import critical_depth
from sphillway.analysis.rating_curve import against_steady, head_at, rating_curve, total_head, weir_head

G = 9.81


def test_the_broad_crested_relation_is_critical_flow_over_the_crest():
    """At C_d = 1 the head over a broad crest is 1.5 d_c (critical depth 2/3 H): q = 0.06
    m^2/s, d_c = (0.06^2 / 9.81)^(1/3) = 0.071594 m, H = 0.10739 m."""
    assert math.isclose(weir_head(0.06), 1.5 * critical_depth(0.06), rel_tol=1e-12)
    assert math.isclose(weir_head(0.06), 0.10739, rel_tol=1e-4)
    assert math.isclose(weir_head(0.06, 0.9), weir_head(0.06) / 0.9 ** (2 / 3), rel_tol=1e-12)
    # the total head adds the approach velocity head: q = 0.06 over 0.5 m of water, 1 m above the floor
    assert math.isclose(total_head(1.0, 0.9, 0.5, 0.06), 0.1 + (0.06 / 0.5) ** 2 / (2 * G), rel_tol=1e-12)


def _records(c_d: float, crest: float, floor: float, rise: float, t_end: float = 30.0):
    """Gauge records of a weir obeying q = C_d (2/3)^1.5 sqrt(g) H_e^1.5 while q rises from 0.04
    at ``rise`` m^2/s per second: the level solved from the head (with its velocity head), the
    samples every 0.02 s as the gauges take them."""
    t = np.arange(0.0, t_end, 0.02)
    q = 0.04 + rise * t
    level = np.empty_like(q)
    for k, qk in enumerate(q):
        target = weir_head(qk, c_d)
        z = crest + target
        for _ in range(60):  # fixed point: H_e(z) = target
            z = crest + target - (qk / (z - floor)) ** 2 / (2 * G)
        level[k] = z
    return {"t": t, "q_mass": q}, {"t": t, "elevation": level[:, None]}


def test_the_curve_is_read_back_from_a_known_weir_law():
    """Records of a weir with C_d = 0.9, rising slowly (0.001 m^2/s per s, storing under 2 % of q
    over 0.4 m): every block quasi-steady, C_d = 0.9 to 1e-3, heads on the law; a steady point
    on the law is met within 0.1 %, one outside the curve's range has no curve head; a rise 5
    times faster (storing about 5 % of q) is flagged."""
    discharge, reservoir = _records(0.9, crest=0.6, floor=0.0, rise=0.001)
    curve = rating_curve(discharge, reservoir, crest=0.6, floor=0.0, storage_length=0.4)
    assert len(curve["blocks"]) >= 13 and all(r["quasi_steady"] for r in curve["blocks"])
    assert math.isclose(curve["fit"]["b"], 2 / 3, rel_tol=2e-3) and curve["fit"]["rms_residual_pct"] < 0.1
    assert math.isclose(curve["c_d_mean"], 0.9, rel_tol=1e-3)
    for r in curve["blocks"]:
        assert math.isclose(r["head_m"], weir_head(r["q_m2_per_s"], 0.9), rel_tol=1e-3)
    rows = against_steady(curve, [{"name": "on the law", "q_m2_per_s": 0.05, "head_m": weir_head(0.05, 0.9)},
                                  {"name": "beyond", "q_m2_per_s": 0.2, "head_m": weir_head(0.2, 0.9)}])
    assert abs(rows[0]["head_difference_pct"]) < 0.1 and rows[1]["curve_head_m"] is None
    assert head_at(curve, 0.2) is None
    fast = rating_curve(*_records(0.9, 0.6, 0.0, rise=0.005, t_end=12.0), crest=0.6, floor=0.0, storage_length=0.4)
    assert len(fast["blocks"]) == 5 and not any(r["quasi_steady"] for r in fast["blocks"])


def test_the_level_gauges_drop_outs_do_not_lower_the_head():
    """The reservoir gauge's level drops by rows for single samples where the surface row
    thins (10-40 mm at dx 0.01 m, measured on Meireles-Matos): one sample in 20 dropped by
    30 mm moves a block mean 1.5 mm (1.5 % of a 0.1 m head); the curve's heads stay on the
    law within 0.1 %, and the energy's reservoir level within 0.1 mm of the true one."""
    from sphillway.analysis.energy import energy_along_chute
    discharge, reservoir = _records(0.9, crest=0.6, floor=0.0, rise=0.001)
    true = reservoir["elevation"].copy()
    reservoir["elevation"][::20] -= 0.030
    curve = rating_curve(discharge, reservoir, crest=0.6, floor=0.0, storage_length=0.4)
    for r in curve["blocks"]:
        assert math.isclose(r["head_m"], weir_head(r["q_m2_per_s"], 0.9), rel_tol=1e-3)
    t = reservoir["t"]
    chute = {"t": t, **{k: np.full((t.size, 3), 0.05) for k in ("depth", "clear_depth", "velocity", "discharge")},
             "geometry": {"angle_rad": np.full(3, 0.5), "x": np.arange(3.0), "y": np.array([0.4, 0.2, 0.0]),
                          "distance_along": np.arange(3.0), "step": np.arange(3)}}
    e = energy_along_chute(chute, reservoir, 10.0, 12.0, 0.05, 0.0)
    window = (t >= 10.0) & (t <= 12.0)
    assert abs(e["reservoir_level_m"] - float(np.median(true[window]))) < 1e-4


@pytest.fixture(scope="module")
def hydrograph_run(tmp_path_factory):
    """The Meireles-Matos weir fed a rising hydrograph at the coarsest dx for 3 s."""
    from sphillway.cli import main
    d = tmp_path_factory.mktemp("rating")
    (d / "q.csv").write_text("t,q\n0,0.05\n1,0.05\n3,0.053\n")
    (d / "case.toml").write_text('[case]\npreset = "meireles-matos"\ninflow = "inlet"\nhydrograph = "q.csv"\n'
                                 'dx = 0.025\nt_end = 3.0\n')
    assert main(["run", str(d / "case.toml"), "--out", str(d / "run"), "--no-snapshots", "--threads", "1"]) == 0
    return d / "run"


def test_sphillway_rating_writes_the_curve_and_its_comparison(hydrograph_run, capsys):
    from sphillway.cli import main
    analysis = json.loads((hydrograph_run / "analysis.json").read_text())
    assert analysis["rating_curve"]["blocks"] and (hydrograph_run / "rating_curve.png").exists()
    assert main(["rating", str(hydrograph_run), "--steady", str(hydrograph_run)]) == 0
    out = json.loads((hydrograph_run / "rating_curve.json").read_text())
    assert out["against_steady"][0]["name"] == str(hydrograph_run)
    assert (hydrograph_run / "rating_curve_vs_steady.png").stat().st_size > 10_000
    assert "one-run curve" in capsys.readouterr().out


def test_sphillway_rating_refuses_a_run_without_a_hydrograph(tmp_path, capsys):
    from sphillway.cli import main
    assert main(["run", "meireles-matos", "--inflow", "inlet", "--dx", "0.025", "--t-end", "0.05", "--no-snapshots",
                 "--out", str(tmp_path / "run")]) == 0
    assert main(["rating", str(tmp_path / "run")]) == 2
    assert "no rating curve: the run was not fed a hydrograph" in capsys.readouterr().err
