"""What a run records, each on its schedule (:mod:`sphillway.core.schedules`).

An output is an object with

- ``schedule``: ``due(step, t)`` and ``next_time(t)`` (the time step shortens to land on it);
- ``record(sim)``: take the record when due;
- ``open(sim)``: once when the run (or its continuation) starts;
- ``state()`` / ``datasets()``: what a checkpoint keeps to continue it exactly (JSON-able
  values / arrays; for a time schedule, its next due time under a key of the output's own),
  and ``restore(state, checkpoint_path)`` the reverse;
- ``write(out_dir, stamp)``: its files, at the end of the run (and at each checkpoint when
  ``at_checkpoints``), stamped with the run folder's case digest.

:class:`Output` gives the do-nothing defaults. The outlet log is not scheduled: the
simulation adds to it after each step that removed particles.
"""
from __future__ import annotations

from pathlib import Path

from ..gauges import GaugeRecorder
from ..io.hdf5 import SnapshotFile, state_arrays
from ..io.series import write_series
from ..io.vtk import VTKSeries
from ..core.schedules import TimeInterval


class Output:
    """The defaults of the output protocol (see the module docstring)."""

    schedule = None
    at_checkpoints = False

    def open(self, sim) -> None:
        pass

    def record(self, sim) -> None:
        pass

    def state(self) -> dict:
        return {}

    def datasets(self) -> dict:
        return {}

    def restore(self, state: dict, checkpoint: Path) -> None:
        pass

    def write(self, out_dir: Path, stamp: dict) -> None:
        pass


class Snapshots(Output):
    """Particle snapshots every ``interval`` simulated seconds into ``snapshots.h5`` and a
    VTK series (:mod:`sphillway.io.hdf5`, :mod:`sphillway.io.vtk`); off with ``enabled``
    False or without an output folder."""

    def __init__(self, interval: float, enabled: bool = True):
        self.schedule = TimeInterval(interval)
        self.enabled = enabled
        self._h5 = self._vtk = None

    def open(self, sim) -> None:
        if not self.enabled or sim.out_dir is None or not sim.writer:
            return
        self._h5 = SnapshotFile(sim.out_dir / "snapshots.h5", sim.file_attrs(), keep=sim.resumed, after=sim.t)
        self._vtk = VTKSeries(sim.out_dir, keep_until=sim.t if sim.resumed else None)

    def record(self, sim) -> None:
        self.write_particles(sim.particles, sim.case.eos, sim.step, sim.t)

    def write_particles(self, particles, eos, step: int, t: float) -> None:
        """One snapshot of ``particles`` (also the last good state after an instability)."""
        if self._h5 is None:
            return
        arrays = state_arrays(particles, eos)
        self._h5.write(step, t, arrays)
        self._vtk.write(step, t, arrays)

    def state(self) -> dict:
        return {"snapshot_next": self.schedule.next_time(0.0), "snapshots": self.enabled}

    def restore(self, state: dict, checkpoint: Path) -> None:
        self.schedule.set_next(state["snapshot_next"])


class Series(Output):
    """The case's time series (``case.series(particles, case, t)`` -> a row of named values)
    every ``interval`` simulated seconds, written to ``series.csv``."""

    def __init__(self, case, interval: float):
        self.case = case
        self.schedule = TimeInterval(interval)
        self.rows: list[dict] = []

    def record(self, sim) -> None:
        if self.case.series is not None:
            self.rows.append({"t": sim.t} | self.case.series(sim.particles, self.case, sim.t))

    def state(self) -> dict:
        return {"series_rows": self.rows, "series_next": self.schedule.next_time(0.0)}

    def restore(self, state: dict, checkpoint: Path) -> None:
        self.rows = state["series_rows"]
        self.schedule.set_next(state["series_next"])

    def write(self, out_dir: Path, stamp: dict) -> None:
        if self.rows:
            write_series(out_dir / "series.csv", self.rows)


class Gauges(Output):
    """The case's gauges (:class:`~sphillway.gauges.GaugeRecorder`) into ``gauges.h5``,
    written at every checkpoint too, so a long run can be looked at while it goes."""

    at_checkpoints = True

    def __init__(self, gauges: list, interval: float):
        self.recorder = GaugeRecorder(gauges, interval)
        self.schedule = self.recorder.schedule

    def record(self, sim) -> None:
        if self.recorder:
            self.recorder.sample(sim.particles_with(self.recorder.FIELDS), sim.t)

    def datasets(self) -> dict:
        return self.recorder.datasets()

    def restore(self, state: dict, checkpoint: Path) -> None:
        self.recorder.restore(checkpoint)

    def write(self, out_dir: Path, stamp: dict) -> None:
        if self.recorder:
            self.recorder.write(out_dir / "gauges.h5", stamp)


class OutflowLog(Output):
    """The particles the outlet removed: one row per step that removed any (t, particles,
    mass_kg_per_m, cumulative_kg_per_m), written to ``outflow.csv``."""

    def __init__(self):
        self.rows: list[dict] = []
        self.mass = 0.0  # kg/m, through the outlet so far

    def add(self, t: float, count: int, mass: float) -> None:
        self.mass += mass
        self.rows.append({"t": t, "particles": count, "mass_kg_per_m": mass, "cumulative_kg_per_m": self.mass})

    @property
    def particles(self) -> int:
        return sum(r["particles"] for r in self.rows)

    def state(self) -> dict:
        return {"outflow_rows": self.rows, "mass_out": self.mass}

    def restore(self, state: dict, checkpoint: Path) -> None:
        self.rows = state["outflow_rows"]
        self.mass = state["mass_out"]

    def write(self, out_dir: Path, stamp: dict) -> None:
        if self.rows:
            write_series(out_dir / "outflow.csv", self.rows)


class Callback(Output):
    """A user's ``fn(sim)``, called whenever ``schedule`` is due."""

    def __init__(self, schedule, fn):
        self.schedule = schedule
        self.fn = fn

    def record(self, sim) -> None:
        self.fn(sim)
