"""Checkpoints: everything a run needs to continue exactly where it stopped.

``checkpoint.h5`` holds every particle array in its current order, and as attributes the
time, step, next dt, outflow tally, the times of all steps so far, the case's time-series
rows and outflow records (JSON), the next due times of the schedules, and the case spec
(JSON) from which :func:`sphillway.cases.rebuild` remakes the case. It is written to a
temporary file and renamed over the old one (atomic on POSIX), so a ``kill -9`` at any
moment leaves the previous or the new checkpoint, never a torn one.
"""
from __future__ import annotations

import json
import os
from pathlib import Path

import h5py
import numpy as np

from ..state import Particles

NAME = "checkpoint.h5"


def write_checkpoint(out_dir: Path, p: Particles, state: dict) -> Path:
    path = Path(out_dir) / NAME
    tmp = path.with_name(NAME + ".tmp")
    with h5py.File(tmp, "w") as f:
        for k, a in p.arrays().items():
            f.create_dataset(f"particles/{k}", data=a)
        f.create_dataset("dts", data=np.asarray(state.pop("dts"), float))
        f.attrs["state"] = json.dumps(state)
    with open(tmp, "rb+") as fh:
        os.fsync(fh.fileno())
    os.replace(tmp, path)
    return path


def read_checkpoint(out_dir: Path) -> tuple[Particles, dict]:
    path = Path(out_dir) / NAME
    if not path.exists():
        raise FileNotFoundError(f"no {NAME} in {out_dir}: nothing to resume")
    with h5py.File(path, "r") as f:
        arrays = {k: f[f"particles/{k}"][()] for k in f["particles"]}
        state = json.loads(f.attrs["state"])
        state["dts"] = list(f["dts"][()])
    return Particles(**arrays), state
