"""Schedules for callbacks and outputs (after Oceananigans): every N steps, every T
simulated seconds, or every W wall-clock seconds."""
from __future__ import annotations

import time
from dataclasses import dataclass


@dataclass
class IterationInterval:
    steps: int

    def due(self, step: int, t: float) -> bool:
        return step % self.steps == 0

    def next_time(self, t: float) -> float:
        return float("inf")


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
