"""Schedules for callbacks and outputs (after Oceananigans): every N steps, every T
simulated seconds, or every W wall-clock seconds.

Each says, with ``steps_ahead(step)``, how many steps a backend may take from step ``step``
before the schedule must be asked again (the CUDA backend queues several between two reads
of its status; :meth:`sphillway.simulation.Simulation.run`): an iteration schedule up to the
step it is due at; a time schedule any number (the time step lands on its times, and a queue
of steps ends at the step that lands); a wall-clock one any number (it is asked after them).
A schedule without the method is asked after every step."""
from __future__ import annotations

import math
import time
from dataclasses import dataclass


@dataclass
class IterationInterval:
    steps: int

    def due(self, step: int, t: float) -> bool:
        return step % self.steps == 0

    def next_time(self, t: float) -> float:
        return float("inf")

    def steps_ahead(self, step: int) -> int:
        return self.steps - step % self.steps


@dataclass
class TimeInterval:
    """Due at t = 0, T, 2T, ...; the time step shrinks to land on these times."""

    interval: float

    def __post_init__(self):
        self._next = 0.0

    def due(self, step: int, t: float) -> bool:
        if t >= self._next - 1e-9 * self.interval:
            while self._next <= t + 1e-9 * self.interval:
                self._next += self.interval
            return True
        return False

    def next_time(self, t: float) -> float:
        return self._next

    def steps_ahead(self, step: int) -> float:
        return math.inf

    def set_next(self, t_next: float) -> None:
        """Resume: the next due time, as saved in a checkpoint."""
        self._next = t_next


@dataclass
class WallTimeInterval:
    seconds: float

    def __post_init__(self):
        self._last = time.perf_counter()

    def due(self, step: int, t: float) -> bool:
        now = time.perf_counter()
        if now - self._last >= self.seconds:
            self._last = now
            return True
        return False

    def next_time(self, t: float) -> float:
        return float("inf")

    def steps_ahead(self, step: int) -> float:
        return math.inf


def steps_ahead(schedule_or_rule, step: int) -> float:
    """How many steps may be taken from ``step`` before ``schedule_or_rule`` (a schedule or a
    stop rule, :mod:`sphillway.run.stop_rules`) must be asked again: its ``steps_ahead``, 1
    where it has none (asked after every step, as a user's own rule or schedule expects)."""
    ahead = getattr(schedule_or_rule, "steps_ahead", None)
    return 1 if ahead is None else ahead(step)
