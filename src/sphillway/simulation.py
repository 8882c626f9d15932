"""Simulation: runs a case to its end time, with outputs and checks on schedules.

    sim = Simulation(case, out_dir="run1")
    summary = sim.run()

Every step runs on the backend (:mod:`sphillway.backends`: ``cpu`` by default, ``cuda`` for
one NVIDIA GPU): neighbour search (cells, reordering), integrator step, outflow removal,
instability check (NaN, fluid through a wall, dt below the floor). Scheduled: HDF5 + VTK
snapshots, the case's time series and gauges (``gauges.h5``, :mod:`sphillway.gauges`),
user callbacks (:meth:`Simulation.add_callback`), checkpoints, progress lines, and an
optional steady-state stop (:class:`~sphillway.analysis.steady_stop.SteadyStop`). The
library draws no figures: the command line (or the user) makes them from the saved output
afterwards (:func:`sphillway.figures.plot_run`, :func:`sphillway.report.write_report`). On
instability the last good state is written to
``last_good.h5`` (and as a final snapshot), the summary records the failure, and
:class:`~sphillway.checks.InstabilityError` is raised. Ctrl-C / SIGTERM stop cleanly after
the current step with a checkpoint; :meth:`Simulation.resume` continues from it.
"""
from __future__ import annotations

import json
import logging
import math
import resource
import time
from pathlib import Path

import numba
import numpy as np

from .backends import check_backend, make_stepper
from .cases.case import Case
from .checks import InstabilityError
from .gauges import GaugeRecorder
from .io.checkpoint import write_checkpoint
from .io.hdf5 import SnapshotFile, state_arrays, write_state
from .io.run_folder import RunFolder, RunFolderError
from .io.series import write_series
from .io.vtk import VTKSeries
from .schedules import TimeInterval, WallTimeInterval
from .state import WALL

log = logging.getLogger(__name__)

DT_FLOOR_FRACTION = 1e-3  # dt below this fraction of the initial acoustic dt = collapse
DEFAULT_CHECKPOINT_S = 120.0  # wall seconds between checkpoints


def _fmt_duration(s: float) -> str:
    if not math.isfinite(s):
        return "?"
    s = int(s)
    return f"{s // 3600}h{s % 3600 // 60:02d}m" if s >= 3600 else f"{s // 60}m{s % 60:02d}s"


class Simulation:
    def __init__(self, case: Case, out_dir: str | Path | None = None, t_end: float | None = None,
                 snapshots: bool = True, progress_seconds: float = 5.0,
                 checkpoint_every=None, steady_stop=None, backend: str | None = None,
                 overwrite: bool = False, folder: RunFolder | None = None):
        """``out_dir`` must be new or empty, or hold a run and ``overwrite`` be given (it is
        emptied; :mod:`sphillway.io.run_folder`); ``folder`` is the opened folder of a
        resumed run (:meth:`resume`)."""
        self.case = case
        self.t_end = case.t_end if t_end is None else t_end
        self.backend = check_backend(backend or case.backend)
        self.stepper = make_stepper(self.backend, case)
        self.folder = folder
        if folder is None and out_dir is not None:
            self.folder = RunFolder.create(out_dir, case.spec, overwrite)
        self.out_dir = Path(out_dir) if out_dir is not None else None
        self.t = 0.0
        self.step = 0
        self.dt = case.scheme.cfl * self.stepper.h / case.eos.c0
        self.dt_floor = DT_FLOOR_FRACTION * self.dt
        self.mass_initial = case.particles.fluid_mass()
        self.mass_out = 0.0  # through the outlet
        self.series_rows: list[dict] = []
        self.snapshots = snapshots
        self._snapshot_schedule = TimeInterval(case.snapshot_interval)
        self._series_schedule = TimeInterval(case.series_interval)
        self._progress = WallTimeInterval(progress_seconds)
        self._dts: list[float] = []
        self.status = "created"
        self.error: InstabilityError | None = None
        self._snap = None
        self._vtk = None
        self.callbacks: list[tuple[object, object]] = []
        self.gauges = GaugeRecorder(case.gauges, case.gauge_interval)
        self.outflow_rows: list[dict] = []
        self._checkpoints = checkpoint_every or WallTimeInterval(DEFAULT_CHECKPOINT_S)
        self._finishing = False
        self._stop_requested = False
        self._resumed = False
        self.steady_stop = steady_stop  # sphillway.analysis.steady_stop.SteadyStop or None
        self.stop_record: dict | None = None
        self.resumed_at: list[float] = []

    def add_callback(self, schedule, fn) -> None:
        """Call ``fn(sim)`` whenever ``schedule`` (see :mod:`sphillway.schedules`) is due."""
        self.callbacks.append((schedule, fn))

    def __repr__(self) -> str:
        return (f"Simulation({self.case.name!r}, t = {self.t:.6g} s / {self.t_end:g} s, step {self.step}, "
                f"{self.particles!r}, status {self.status!r})")

    # ----------------------------------------------------------------- outputs
    def _attrs(self) -> dict:
        return {"case": self.case.name, "dx": self.case.dx, "h": self.stepper.h,
                "c0": self.case.eos.c0, "rho0": self.case.eos.rho0, **self._stamp()}

    def _stamp(self) -> dict:
        """The run folder's case digest and the version, recorded in every results file."""
        stamp = self.folder.stamp() if self.folder is not None else {}
        return {k: v for k, v in stamp.items() if v is not None}

    def _open_outputs(self) -> None:
        if self.out_dir is None:
            return
        self.out_dir.mkdir(parents=True, exist_ok=True)
        if self.snapshots:
            self._snap = SnapshotFile(self.out_dir / "snapshots.h5", self._attrs(), keep=self._resumed,
                                      after=self.t)
            self._vtk = VTKSeries(self.out_dir, keep_until=self.t if self._resumed else None)

    def write_snapshot(self) -> None:
        if self._snap is None:
            return
        arrays = state_arrays(self.particles, self.case.eos)
        self._snap.write(self.step, self.t, arrays)
        self._vtk.write(self.step, self.t, arrays)

    def sample_series(self) -> None:
        if self.case.series is None:
            return
        row = {"t": self.t}
        row.update(self.case.series(self.particles, self.case))
        self.series_rows.append(row)

    def _scheduled(self) -> None:
        if self._series_schedule.due(self.step, self.t):
            self.sample_series()
        if self._snapshot_schedule.due(self.step, self.t):
            self.write_snapshot()
        if self.gauges and self.gauges.schedule.due(self.step, self.t):
            self.gauges.sample(self.particles, self.t)
        for schedule, fn in self.callbacks:
            if schedule.due(self.step, self.t):
                fn(self)

    # ----------------------------------------------------------------- stepping
    def _next_dt(self) -> tuple[float, float | None]:
        """The stable dt, shortened to land on t_end and on scheduled output times; a gap
        between dt and 2 dt is split in two, so no step is much shorter than dt / 2.
        Returns (dt, the time landed on or None)."""
        dt, land = self.dt, None
        schedules = [self._snapshot_schedule, self._series_schedule] + [s for s, _ in self.callbacks]
        if self.gauges:
            schedules.append(self.gauges.schedule)
        targets = [self.t_end] + [s.next_time(self.t) for s in schedules]
        for target in sorted(targets):
            gap = target - self.t
            if gap <= 1e-9 * dt:
                continue
            if gap <= dt:
                dt, land = gap, target
            elif gap < 2.0 * dt:
                dt = 0.5 * gap
            break
        return dt, land

    @property
    def mass_in(self) -> float:
        """Fluid mass so far put into the run (kg/m): the initial fluid plus what the inlet fed."""
        inlet = self.case.inlet
        return self.mass_initial + (inlet.mass_in if inlet is not None else 0.0)

    @property
    def mass_gone(self) -> float:
        """Fluid mass so far taken out (kg/m): the outlet plus back-flow through the inlet."""
        inlet = self.case.inlet
        return self.mass_out + (inlet.mass_back if inlet is not None else 0.0)

    @property
    def particles(self):
        """The particle state on the host (for the CUDA backend, copied from the GPU when
        read after a step)."""
        return self.stepper.particles

    @property
    def model(self):
        """The CPU backend's :class:`~sphillway.model.Model` (None on other backends)."""
        return getattr(self.stepper, "model", None)

    def advance(self) -> None:
        """One time step on the backend, with its checks. The step counts even when it
        fails (the last good state is then the one before it)."""
        dt, land = self._next_dt()
        t_new = land if land is not None else self.t + dt
        try:
            dt_next, count, mass = self.stepper.step(self.step, self.t, dt, t_new, self.dt_floor)
        finally:
            self.t = t_new
            self.step += 1
            self._dts.append(dt)
        if count:
            self.mass_out += mass
            self.outflow_rows.append({"t": self.t, "particles": count, "mass_kg_per_m": mass,
                                      "cumulative_kg_per_m": self.mass_out})
        self.dt = dt_next

    def run(self, stop_step: int | None = None) -> dict:
        """Run to t_end (or to step ``stop_step``, leaving a checkpoint); returns the summary
        (also written to ``summary.json``). Ctrl-C (SIGINT) or SIGTERM finishes the step in
        progress, writes a checkpoint and returns with status "interrupted"."""
        self._open_outputs()
        if not self._resumed:
            self._scheduled()
        log.info("%s: %d particles (%d fluid), dx = %g m, h = %.4g m, c0 = %.4g m/s, t = %g s -> %g s, %d threads",
                 self.case.name, self.particles.n, self.particles.n_fluid, self.case.dx,
                 self.stepper.h, self.case.eos.c0, self.t, self.t_end, numba.get_num_threads())
        wall0 = time.perf_counter()
        cpu_steps = 0.0
        wall_steps = 0.0
        particle_steps = 0
        startup = None
        measure_wall0, measure_t0 = wall0, self.t
        self.status = "running"
        restore = self._catch_signals()
        try:
            while self.t < self.t_end * (1.0 - 1e-12):
                if self._stop_requested or (stop_step is not None and self.step >= stop_step):
                    self.status = "interrupted" if self._stop_requested else "paused"
                    break
                c0, w0 = time.process_time(), time.perf_counter()
                self.advance()
                if startup is None:  # first step includes the JIT compilation
                    startup = time.perf_counter() - w0
                    measure_wall0, measure_t0 = time.perf_counter(), self.t
                else:
                    cpu_steps += time.process_time() - c0
                    wall_steps += time.perf_counter() - w0
                    particle_steps += self.stepper.count
                self._scheduled()
                if self.steady_stop is not None:
                    self.stop_record = self.steady_stop.settled(self.gauges.samples, self.t, self.outflow_rows,
                                                                self.case.eos.rho0)
                    if self.stop_record is not None:
                        log.info("steady flow from t = %.3g s: stopping at t = %.4g s",
                                 self.stop_record["window"]["t0_s"], self.t)
                        self.status = "finished"
                        break
                if self.out_dir is not None and self._checkpoints.due(self.step, self.t):
                    self.write_checkpoint()
                if self._progress.due(self.step, self.t):
                    self._log_progress(measure_wall0, measure_t0)
            else:
                self.status = "finished"
        except InstabilityError as e:
            self.status = "unstable"
            self.error = e
            log.error("instability: %s; writing the last good state", e)
            self._write_last_good()
        try:
            self._finishing = True  # a further Ctrl-C now waits for the files below
            if self.status in ("interrupted", "paused", "finished") and self.out_dir is not None:
                self.write_checkpoint()  # at the end of a finished run too: resume extends it from there
            if self.status in ("interrupted", "paused") and self.out_dir is not None:
                log.warning("%s at t = %.6g s (step %d); continue with: sphillway resume %s",
                            self.status, self.t, self.step, self.out_dir)
            wall = time.perf_counter() - wall0
            summary = self.summary(wall, startup or 0.0, cpu_steps, wall_steps, particle_steps)
            self._finish(summary)
        finally:
            restore()
            self._finishing = False
        if self.error is not None:
            raise self.error
        return summary

    def _catch_signals(self):
        """Turn SIGINT/SIGTERM into a clean stop after the current step (main thread only)."""
        import signal
        import threading
        if threading.current_thread() is not threading.main_thread():
            return lambda: None

        def request_stop(signum, frame):
            if self._finishing or self._stop_requested:
                log.warning("signal %d: already stopping; writing the checkpoint and results first", signum)
            else:
                log.warning("signal %d: stopping after this step", signum)
            self._stop_requested = True
        old = {sig: signal.signal(sig, request_stop) for sig in (signal.SIGINT, signal.SIGTERM)}
        return lambda: [signal.signal(sig, h) for sig, h in old.items()]

    # ----------------------------------------------------------------- checkpoints
    def write_checkpoint(self) -> Path:
        """Write ``checkpoint.h5`` atomically (see :mod:`sphillway.io.checkpoint`)."""
        state = {"t": self.t, "step": self.step, "dt": self.dt, "t_end": self.t_end,
                 "mass_initial": self.mass_initial, "mass_out": self.mass_out, "dts": list(self._dts),
                 "inlet": None if self.case.inlet is None else self.case.inlet.state(),
                 "series_rows": self.series_rows, "outflow_rows": self.outflow_rows,
                 "snapshot_next": self._snapshot_schedule.next_time(self.t),
                 "series_next": self._series_schedule.next_time(self.t),
                 "snapshots": self.snapshots, "spec": self.case.spec, "resumed_at": self.resumed_at,
                 "steady_stop": None if self.steady_stop is None else self.steady_stop.settings(),
                 "stop": self.stop_record, "status": self.status, "backend": self.backend,
                 "checkpoint_every_s": getattr(self._checkpoints, "seconds", None), **self._stamp()}
        path = write_checkpoint(self.out_dir, self.particles, state, self.gauges.datasets())
        if self.gauges:
            self.gauges.write(self.out_dir / "gauges.h5", self._stamp())
        log.debug("checkpoint at t = %.6g s: %s", self.t, path)
        return path

    @classmethod
    def resume(cls, out_dir: str | Path, t_end: float | None = None, **kwargs) -> "Simulation":
        """A simulation continuing from ``out_dir/checkpoint.h5`` to ``t_end`` (default: the
        run's); call :meth:`run`. A run is only ever extended: ``t_end`` must lie beyond where
        the run stands, and a finished run needs a later ``t_end`` (it continues from its end).
        The folder's files must agree (:meth:`RunFolder.open`); RunFolderError otherwise."""
        from .cases import rebuild
        folder = RunFolder.open(out_dir)
        particles, state = folder.checkpoint()
        if not state.get("spec"):
            raise RunFolderError(f"the checkpoint in {out_dir} has no case spec: it cannot be rebuilt")
        t_end = _resume_end(folder, state, t_end)
        case = rebuild(state["spec"])
        case.particles = particles
        kwargs.setdefault("backend", state.get("backend", "cpu"))
        if kwargs.get("checkpoint_every") is None and state.get("checkpoint_every_s"):
            kwargs["checkpoint_every"] = WallTimeInterval(state["checkpoint_every_s"])
        if state.get("stop") and kwargs.get("steady_stop") is None:
            log.info("the run was stopped as steady at t = %.4g s; extended to t = %g s without the steady stop",
                     state["t"], t_end)
            state["steady_stop"] = None
        sim = cls(case, out_dir=out_dir, t_end=t_end, snapshots=state["snapshots"], folder=folder, **kwargs)
        sim.t, sim.step, sim.dt = state["t"], state["step"], state["dt"]
        sim.mass_initial = state.get("mass_initial", state.get("mass_in"))  # older checkpoints: mass_in
        sim.mass_out = state["mass_out"]
        if case.inlet is not None:
            case.inlet.restore(state["inlet"])
        sim._dts = list(state["dts"])
        sim.series_rows = state["series_rows"]
        sim.outflow_rows = state["outflow_rows"]
        sim._snapshot_schedule.set_next(state["snapshot_next"])
        sim._series_schedule.set_next(state["series_next"])
        sim.gauges.restore(Path(out_dir) / "checkpoint.h5")
        sim._resumed = True
        sim.resumed_at = list(state.get("resumed_at", [])) + [sim.t]
        if state.get("steady_stop") and sim.steady_stop is None:
            from .analysis.steady_stop import SteadyStop
            sim.steady_stop = SteadyStop(**state["steady_stop"])
        log.info("resuming %s at t = %.6g s, step %d", case.name, sim.t, sim.step)
        return sim

    def _log_progress(self, wall0: float, t0: float) -> None:
        elapsed = time.perf_counter() - wall0
        rate = (self.t - t0) / elapsed if elapsed > 0 else 0.0
        eta = (self.t_end - self.t) / rate if rate > 0 else math.inf
        p = self.particles
        inlet = self.case.inlet
        fed = "" if inlet is None else f"  in {inlet.count_in} ({inlet.mass_in:.4g} kg/m, level {inlet.level:.4g} m)"
        log.info("step %d  t = %.4f s / %g s (%.0f%%)  dt = %.3g s  fluid particles %d%s  out %d (%.4g kg/m)  ETA %s",
                 self.step, self.t, self.t_end, 100 * self.t / self.t_end, self.dt, p.n_fluid, fed,
                 sum(r["particles"] for r in self.outflow_rows), self.mass_out, _fmt_duration(eta))

    def _write_last_good(self) -> None:
        good = self.stepper.last_good()
        t_good = self.t - (self._dts[-1] if self._dts else 0.0)
        if self.out_dir is not None:
            write_state(self.out_dir / "last_good.h5", good, {"t": t_good, "step": self.step - 1, **self._attrs()})
            if self._snap is not None:
                arrays = state_arrays(good, self.case.eos)
                self._snap.write(self.step - 1, t_good, arrays)
                self._vtk.write(self.step - 1, t_good, arrays)

    # ----------------------------------------------------------------- results
    def summary(self, wall: float, startup: float, cpu_steps: float, wall_steps: float,
                particle_steps: int) -> dict:
        p = self.particles
        dts = np.array(self._dts) if self._dts else np.array([math.nan])
        steps_measured = max(self.step - 1, 0)
        mass_present = p.fluid_mass()
        mean_particles = particle_steps / max(steps_measured, 1)
        t_measured = self.t - (self._dts[0] if self._dts else 0.0)  # time covered by the timed steps
        return {
            "case": self.case.name,
            "description": self.case.description,
            "status": self.status,
            "error": None if self.error is None else self.error.as_dict(),
            "particles": p.n,
            "fluid_particles": p.n_fluid,
            "wall_particles": int(np.count_nonzero(p.kind == WALL)),
            "dx_m": self.case.dx,
            "h_m": self.stepper.h,
            "c0_m_per_s": self.case.eos.c0,
            "rho0_kg_per_m3": self.case.eos.rho0,
            "steps": self.step,
            "simulated_time_s": self.t,
            "t_end_s": self.t_end,
            "wall_s": wall,
            "startup_wall_s": startup,
            "cpu_s": cpu_steps,
            "step_wall_s": wall_steps,
            "cpu_us_per_particle_step": 1e6 * cpu_steps / particle_steps if particle_steps else None,
            "cpu_ms_per_particle_per_simulated_s": 1e3 * cpu_steps / mean_particles / t_measured
            if particle_steps and t_measured > 0 else None,
            "wall_us_per_particle_step": 1e6 * wall_steps / particle_steps if particle_steps else None,
            "timing_note": "cpu_s and step_wall_s: the time steps after the first (which includes JIT "
                           "compilation); wall_s: the whole run with outputs",
            "dt_min_s": float(dts.min()), "dt_mean_s": float(dts.mean()), "dt_max_s": float(dts.max()),
            "mass_in_kg_per_m": self.mass_in,
            "mass_present_kg_per_m": mass_present,
            "mass_out_kg_per_m": self.mass_gone,
            "mass_balance_error_kg_per_m": self.mass_in - mass_present - self.mass_gone,
            "mass_initial_kg_per_m": self.mass_initial,
            "inlet": None if self.case.inlet is None else self.case.inlet.summary(),
            "particles_out": sum(r["particles"] for r in self.outflow_rows),
            "backend": self.backend,
            "device": self.stepper.device,
            "threads": numba.get_num_threads(),
            "threading_layer": _threading_layer(),
            "peak_memory_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0,
            "stop": self.stop_record or {"reason": "t_end" if self.status == "finished" else self.status},
            "resumed_at_s": self.resumed_at,
            "results": self.case.results(self) if self.case.results is not None else None,
            "scheme": self.case.scheme.describe(),
            "parameters": self.case.parameters,
            **self._stamp(),
        }

    def _finish(self, summary: dict) -> None:
        if self.out_dir is None:
            return
        if self.series_rows:
            write_series(self.out_dir / "series.csv", self.series_rows)
        if self.outflow_rows:
            write_series(self.out_dir / "outflow.csv", self.outflow_rows)
        if self.gauges:
            self.gauges.write(self.out_dir / "gauges.h5", self._stamp())
        (self.out_dir / "summary.json").write_text(json.dumps(summary, indent=2))
        log.info("results in %s", self.out_dir.resolve())


def _resume_end(folder: RunFolder, state: dict, t_end: float | None) -> float:
    """The end time of a resumed run, checked: beyond where the run stands (its checkpoint,
    and the end of a finished result, which must never be replaced by a shorter one)."""
    summary = folder.summary_or_none()
    reached = max(state["t"], summary["simulated_time_s"] if summary else 0.0)
    finished = state.get("status") == "finished" or (summary is not None and summary["status"] == "finished"
                                                     and summary["simulated_time_s"] >= state["t"])
    if t_end is None:
        if finished:
            raise RunFolderError(f"the run in {folder.path} finished at t = {reached:.6g} s: give --t-end above "
                                 f"{reached:.6g} s to extend it")
        return state["t_end"]
    if not (isinstance(t_end, (int, float)) and math.isfinite(t_end) and t_end > reached * (1 + 1e-12)):
        raise RunFolderError(f"t_end = {t_end!r} s: allowed above {reached:.6g} s, where the run in {folder.path} "
                             f"stands (a result is only ever extended)")
    if summary is not None and summary["simulated_time_s"] > state["t"] * (1 + 1e-12):
        log.warning("the last checkpoint is at t = %.6g s, before the result's end (%.6g s; written by sphillway "
                    "0.1): recomputing from the checkpoint", state["t"], summary["simulated_time_s"])
    return float(t_end)


def _threading_layer() -> str:
    try:
        return numba.threading_layer()
    except ValueError:
        return "not initialised"
