"""The flow watch warns, with the time and the place, when fluid moves faster than weak
compressibility allows (Ma = |u| / c0 > 0.3), and keeps the episodes through a resume."""
import json
import logging
import math

import numpy as np

from sphillway.cases import build_preset
from sphillway.run.flow_watch import MACH_WARN, FlowWatch, fast_flow_in_snapshots, fastest_fluid
from sphillway.simulation import Simulation
from sphillway.core.state import FLUID, WALL


class _Sim:
    """What the watch reads of a simulation: the particles, the time, the writing rank."""

    def __init__(self, u, kind):
        n = len(u)
        self.particles = type("P", (), dict(u=np.array(u, float), v=np.zeros(n), kind=np.array(kind, np.int8),
                                            x=np.arange(n, dtype=float), y=np.full(n, 0.5),
                                            rho=np.full(n, 990.0)))()
        self.t, self.writer = 0.0, True


def test_fastest_fluid_ignores_walls():
    i, speed = fastest_fluid(np.array([3.0, -50.0, 4.0]), np.array([4.0, 0.0, 0.0]),
                             np.array([FLUID, WALL, FLUID], np.int8))
    assert (i, speed) == (0, 5.0)
    assert fastest_fluid(np.zeros(2), np.zeros(2), np.array([WALL, WALL], np.int8)) == (-1, 0.0)


def test_episodes_begin_once_and_end_after_a_quiet_second(caplog):
    watch = FlowWatch(c0=10.0)
    sim = _Sim([1.0, 4.0, 50.0], [FLUID, FLUID, WALL])  # fluid at Ma 0.4, a fast wall particle
    with caplog.at_level(logging.WARNING, logger="sphillway.run.flow_watch"):
        for t, fast in [(0.1, 4.0), (0.2, 5.0), (0.6, 0.5), (1.0, 4.5), (2.5, 0.5), (3.0, 3.5)]:
            sim.t, sim.particles.u[1] = t, fast
            watch.record(sim)
    first, second = watch.episodes
    assert (first["t_first_s"], first["t_last_s"], first["t_max_s"]) == (0.1, 1.0, 0.2)
    assert math.isclose(first["mach_max"], 0.5) and first["x_m"] == 1.0 and first["rho_kg_per_m3"] == 990.0
    assert second["t_first_s"] == 3.0  # 2 s after the last fast look: a new episode
    warnings = [r.getMessage() for r in caplog.records]
    assert len(warnings) == 2 and "t = 0.1 s" in warnings[0] and "(x=1 m, y=0.5 m)" in warnings[0]
    assert watch.summary()["checks"] == 6 and watch.summary()["checks_above"] == 4
    again = FlowWatch(c0=10.0)
    again.restore(json.loads(json.dumps(watch.state())), None)
    assert again.episodes == watch.episodes and again.summary() == watch.summary()


def test_dam_break_front_is_too_fast_for_a_low_c0(tmp_path, caplog):
    """The surge front runs at up to 2 sqrt(g H) (Ritter); the preset's c0 = 10 sqrt(2 g H) keeps
    it near Ma 0.1 and the watch quiet; c0 = 2 sqrt(2 g H) puts it above 0.3 c0 and the watch
    names the time and the place, in the log, summary.json and the report."""
    quiet = Simulation(build_preset("dam-break", dx=0.05, t_end=0.4), out_dir=tmp_path / "preset",
                       snapshots=False).run()
    assert quiet["fast_flow"]["episodes"] == [] and quiet["fast_flow"]["checks"] > 5
    c0 = 0.2 * build_preset("dam-break", dx=0.05).eos.c0
    with caplog.at_level(logging.WARNING, logger="sphillway.run.flow_watch"):
        loud = Simulation(build_preset("dam-break", dx=0.05, t_end=0.4, c0=c0), out_dir=tmp_path / "low_c0").run()
    (episode,) = loud["fast_flow"]["episodes"]
    assert episode["mach_max"] > MACH_WARN and 0.0 < episode["t_first_s"] < 0.4
    assert 0.0 <= episode["y_m"] < 0.5 and episode["x_m"] > 1.0  # the lower surge, beyond the column
    assert any("fast flow at t = " in r.getMessage() for r in caplog.records)
    peak = fast_flow_in_snapshots(tmp_path / "low_c0" / "snapshots.h5")
    assert peak["mach_max"] > MACH_WARN and peak["t_first_s"] is not None
