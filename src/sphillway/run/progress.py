"""The progress line a long run logs every few wall seconds: step, simulated time, dt, the
particles fed and removed, and the ETA from the simulated-time rate since the first step
(the one that includes the JIT compilation)."""
from __future__ import annotations

import logging
import math
import time

from ..core.schedules import WallTimeInterval
from .flow_watch import fluid_figures

log = logging.getLogger(__name__)


def format_duration(s: float) -> str:
    """``1h05m`` or ``3m07s``; ``?`` for an unknown (infinite) duration."""
    if not math.isfinite(s):
        return "?"
    s = int(s)
    return f"{s // 3600}h{s % 3600 // 60:02d}m" if s >= 3600 else f"{s // 60}m{s % 60:02d}s"


class Progress:
    """Logs the progress line every ``seconds`` of wall time."""

    def __init__(self, seconds: float, timing):
        self.schedule = WallTimeInterval(seconds)
        self.timing = timing  # sphillway.run.summary.StepTiming: where the rate is measured from

    def record(self, sim) -> None:
        elapsed = time.perf_counter() - self.timing.measure_wall0
        rate = (sim.t - self.timing.measure_t0) / elapsed if elapsed > 0 else 0.0
        eta = (sim.t_end - sim.t) / rate if rate > 0 else math.inf
        inlet = sim.case.inlet
        fed = "" if inlet is None else f"  in {inlet.count_in} ({inlet.mass_in:.4g} kg/m, level {inlet.level:.4g} m)"
        log.info("step %d  t = %.4f s / %g s (%.0f%%)  dt = %.3g s  fluid particles %d%s  out %d (%.4g kg/m)  ETA %s",
                 sim.step, sim.t, sim.t_end, 100 * sim.t / sim.t_end, sim.dt, fluid_figures(sim)[0], fed,
                 sim.outflow.particles, sim.outflow.mass, format_duration(eta))
