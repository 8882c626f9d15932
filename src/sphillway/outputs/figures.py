"""Every figure of a run folder, from its saved output (``sphillway plot DIR``).

Particle figures (model units): the final state coloured by speed and by pressure, a
sequence of snapshots, and for a spillway a zoom on the step cavities (Gu et al. 2017 Figs.
4, 8). Case figures: the dam-break front against Koshizuka & Oka (1996); for a spillway the
hydraulic figures of :mod:`sphillway.outputs.hydraulic_figures` (prototype units with ``scale``).
"""
from __future__ import annotations

import logging
from pathlib import Path

import numpy as np

from . import hydraulic_figures as hf
from ..analysis.run import RunOutput, analyse
from ..core.scaling import FroudeScale
from ..io.checkpoint import read_checkpoint
from ..io.hdf5 import read_snapshots, snapshot_times, state_arrays
from ..physics.eos import TaitEOS
from .plotting import (cavity_figure, dam_break_front_figure, snapshot_figure, snapshot_sequence_figure,
                       wall_pressure_figure)

log = logging.getLogger(__name__)


def final_particles(run: RunOutput, snapshots: list) -> tuple[float, dict] | None:
    """(t, arrays) of the last saved particle state: the last snapshot, else the checkpoint."""
    if snapshots:
        return snapshots[-1]
    if (run.dir / "checkpoint.h5").exists():
        p, state = read_checkpoint(run.dir)
        eos = TaitEOS(c0=run.summary["c0_m_per_s"], rho0=run.summary.get("rho0_kg_per_m3", 1000.0))
        return state["t"], state_arrays(p, eos)
    return None


def plot_run(run_dir, scale: float = 1.0, analysis: dict | None = None, run: RunOutput | None = None) -> list[Path]:
    """Write every figure of the run in ``run_dir`` (its output ``run`` if already read);
    returns their paths."""
    run_dir = Path(run_dir)
    run = run or RunOutput(run_dir)
    fs = FroudeScale(scale)
    res = analysis or analyse(run_dir, scale, run=run)
    suffix = "" if fs.ratio == 1.0 else f"_prototype{fs.ratio:g}"
    dx, name, par = run.summary["dx_m"], run.case, run.parameters
    files = []
    snaps = []
    if (run_dir / "snapshots.h5").exists():  # the four of the sequence figure (the last among them), no more
        n = len(snapshot_times(run_dir / "snapshots.h5"))
        snaps = read_snapshots(run_dir / "snapshots.h5", indices=np.linspace(0, n - 1, min(4, n)).round().astype(int)) \
            if n else []
    final = final_particles(run, snaps)
    if final is not None:
        t, arrays = final
        files.append(snapshot_figure(arrays, t, dx, run_dir / "snapshot_final.png", name))
        if "cavity_window_m" in par:
            x0, y0, x1, y1 = par["cavity_window_m"]
            files.append(cavity_figure(arrays, t, dx, (x0, x1), (y0, y1), run_dir / "cavities.png", name))
    if snaps:
        files.append(snapshot_sequence_figure(snaps, dx, run_dir / "snapshots.png", name))
    if "front_x" in run.series:
        files.append(dam_break_front_figure(run.series, par["column_width_m"], par["column_height_m"], dx,
                                            run_dir / "front_vs_experiment.png"))
    if "wall_pressure" in run.gauges:
        files.append(wall_pressure_figure(run.gauges["wall_pressure"], par["column_height_m"],
                                          run.summary.get("rho0_kg_per_m3", 1000.0), dx, run_dir / "wall_pressure.png"))
    if run.is_spillway:
        files += spillway_figures(run, res, fs, suffix)
    if res.get("hydraulic_jump", {}).get("x_m"):
        files.append(hf.hydraulic_jump_figure(res["hydraulic_jump"], par["profile_m"], run_dir / f"hydraulic_jump{suffix}.png", fs))
    log.info("figures: %s", ", ".join(str(f) for f in files))
    return files


def spillway_figures(run: RunOutput, res: dict, fs: FroudeScale, suffix: str) -> list[Path]:
    d, par, g = run.dir, run.parameters, run.gauges
    win = res["discharge"].get("steady_window", {"t0_s": 0.0, "t1_s": run.summary["simulated_time_s"]})
    files = [hf.hydrograph_figure(g["discharge"], run.outflow, res["discharge"], run.summary["dx_m"],
                                  d / f"discharge{suffix}.png", fs, run.summary.get("rho0_kg_per_m3", 1000.0))]
    if res["velocity_profiles"]:
        files.append(hf.velocity_profile_figure(res["velocity_profiles"], res["critical_depth_m"],
                                                d / f"velocity_profiles{suffix}.png", fs))
    files.append(hf.step_pressure_figure(res["step_pressures"], par["riser_m"], par["tread_m"],
                                         par["probe_offset_m"], d / f"step_pressure{suffix}.png", fs))
    files.append(hf.energy_figure(res["energy"], res["chanson_dissipation_toe"], run.case, par.get("steps"),
                                  d / f"energy_dissipation{suffix}.png", fs))
    uniform = next((r["value"] for r in res["design_relations"] if r["key"] == "uniform_depth_boes_hager"), None)
    files.append(hf.depth_figure(res["energy"], g.get("free_surface"), par.get("profile_m"), win["t0_s"], win["t1_s"],
                                 uniform, d / f"depth{suffix}.png", fs))
    if res.get("rating_curve"):
        files.append(hf.rating_curve_figure(res["rating_curve"], d / f"rating_curve{suffix}.png", fs))
    files.append(hf.design_figure(res, par["profile_m"], d / f"design{suffix}.png", fs))
    if res.get("boundary_layer"):
        files.append(hf.boundary_layer_figure(res["boundary_layer"], res["design_relations"],
                                              d / f"boundary_layer{suffix}.png", fs))
    return files
