"""Checkpoints: everything a run needs to continue exactly where it stopped.

``checkpoint.h5`` holds every particle array in its current order, and as an attribute the
time, step, next dt, outflow tally, the times of all steps so far, the case's time-series
rows and outflow records (JSON), the next due times of the schedules, and the case spec
(JSON) from which :func:`sphillway.cases.rebuild` remakes the case. It is written by
:func:`sphillway.io.hdf5.write_state`, atomically, with a SHA-256 of its content that
:func:`read_checkpoint` verifies: a damaged checkpoint is refused, never resumed.
"""
from __future__ import annotations

import json
import logging
from dataclasses import fields
from pathlib import Path

import h5py
import numpy as np

from ..core.state import Particles
from .hdf5 import verify_checksum, write_state

log = logging.getLogger(__name__)
NAME = "checkpoint.h5"


def write_checkpoint(out_dir: Path, p: Particles, state: dict, datasets: dict | None = None) -> Path:
    """``state`` as JSON (its ``dts``, the step sizes, as a dataset) beside the particles,
    with further ``datasets`` (the gauges' samples and carried state)."""
    rest = {k: v for k, v in state.items() if k != "dts"}
    return write_state(Path(out_dir) / NAME, p, {"state": json.dumps(rest)},
                       {"dts": np.asarray(state["dts"], float)} | (datasets or {}))


def read_checkpoint(out_dir: Path) -> tuple[Particles, dict]:
    path = Path(out_dir) / NAME
    if not path.exists():
        raise FileNotFoundError(f"no {NAME} in {out_dir}: nothing to resume")
    with h5py.File(path, "r") as f:
        if not verify_checksum(f, path):
            log.warning("%s carries no checksum (written before sphillway checked them): read unchecked", path)
        arrays = {k.name: f[k.name][()] for k in fields(Particles) if k.name in f}
        for k in ("ghost_dx", "ghost_dy"):  # checkpoints before mDBC have no ghost offsets
            arrays.setdefault(k, np.zeros(arrays["x"].size))
        arrays.setdefault("dbc_rho", arrays["rho"].copy())
        state = json.loads(f.attrs["state"])
        state["dts"] = list(f["dts"][()])
    return Particles(**arrays), state
