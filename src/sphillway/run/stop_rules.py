"""When a run ends. A stop rule has ``check(sim)``, asked before every step: None to go on,
or a :class:`Stop` with the status the run ends with and the record ``summary.json`` keeps
under ``stop``. The first rule that answers ends the run. An instability is not a rule: the
step raises :class:`~sphillway.solver.checks.InstabilityError`.

Where a backend queues several steps between two looks (the CUDA backend), a rule's
``steps_ahead(step)`` says how many it may take before the rule is asked again
(:func:`sphillway.core.schedules.steps_ahead`; a rule without it is asked after every step):
the end time any number (the time step lands on it and the queue ends there), a step limit up
to its step, a signal or the steady-flow criterion any number (both answered after the queue:
the steady verdict, which reads the gauges sampled on times a queue lands on and the outlet
log, comes at most one queue of steps later than step by step).
"""
from __future__ import annotations

import logging
import math
import signal
import threading
from dataclasses import dataclass

log = logging.getLogger(__name__)


@dataclass
class Stop:
    status: str   # "finished", "paused" (a step limit) or "interrupted" (a signal)
    record: dict  # {"reason": ...} and what the rule found


class EndTime:
    """Finished at the run's end time (a relative 1e-12 short of it counts)."""

    def check(self, sim) -> Stop | None:
        if sim.t >= sim.t_end * (1.0 - 1e-12):
            return Stop("finished", {"reason": "t_end"})
        return None

    def steps_ahead(self, step: int) -> float:
        return math.inf


@dataclass
class StepLimit:
    """Paused (with a checkpoint) at step ``step``: :meth:`Simulation.run(stop_step=...)`."""

    step: int

    def check(self, sim) -> Stop | None:
        return Stop("paused", {"reason": "paused"}) if sim.step >= self.step else None

    def steps_ahead(self, step: int) -> int:
        return self.step - step


class SignalStop:
    """Ctrl-C (SIGINT) or SIGTERM stop the run after the step in progress. Installed for the
    run's duration (:meth:`catching`, main thread only); a further signal while the run writes
    its files is logged and waits for them (``finishing``)."""

    def __init__(self):
        self.requested = False
        self.finishing = False

    def _handle(self, signum, frame) -> None:
        if self.finishing or self.requested:
            log.warning("signal %d: already stopping; writing the checkpoint and results first", signum)
        else:
            log.warning("signal %d: stopping after this step", signum)
        self.requested = True

    def catching(self):
        """Install the handler; returns the function that restores the previous ones."""
        if threading.current_thread() is not threading.main_thread():
            return lambda: None
        old = {sig: signal.signal(sig, self._handle) for sig in (signal.SIGINT, signal.SIGTERM)}
        return lambda: [signal.signal(sig, h) for sig, h in old.items()]

    def check(self, sim) -> Stop | None:
        return Stop("interrupted", {"reason": "interrupted"}) if self.requested else None

    def steps_ahead(self, step: int) -> float:
        return math.inf


@dataclass
class SteadyFlow:
    """Finished once the discharge has settled: the criterion of
    :class:`~sphillway.analysis.steady_stop.SteadyStop` on the run's gauges and outlet log."""

    criterion: object  # SteadyStop

    def check(self, sim) -> Stop | None:
        outflow = sim.outflow_rows if sim.case.boundaries.outlet is not None else None  # no outlet: the gauge alone
        found = self.criterion.settled(sim.gauges.samples, sim.t, outflow, sim.case.eos.rho0)
        if found is None:
            return None
        log.info("steady flow from t = %.3g s: stopping at t = %.4g s", found["window"]["t0_s"], sim.t)
        return Stop("finished", found)

    def steps_ahead(self, step: int) -> float:
        return math.inf
