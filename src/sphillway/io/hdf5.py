"""Particle snapshots in one HDF5 file.

Layout of ``snapshots.h5``::

    /snapshots/000000  attrs: t (s), step
        x, y (m), u, v (m/s), rho (kg/m^3), p (Pa), m (kg/m), kind (0 fluid, 1 wall), pid
    attrs on the root: case, dx (m), h (m), c0 (m/s), rho0 (kg/m^3)

Particles are stored in their original order (sorted by ``pid``), so a particle keeps its
row from snapshot to snapshot while none leave.
"""
from __future__ import annotations

import hashlib
import math
from pathlib import Path

import h5py
import numpy as np

from .atomic import atomic_path

FIELDS = ("x", "y", "u", "v", "rho", "m", "kind", "pid")


def state_arrays(p, eos) -> dict[str, np.ndarray]:
    """The particle arrays in pid order, with the pressure (Pa) added."""
    order = np.argsort(p.pid, kind="stable")
    out = {k: getattr(p, k)[order] for k in FIELDS}
    out["p"] = eos.pressure(out["rho"])
    return out


class SnapshotFile:
    """Appends snapshots; with ``keep`` (a resumed run) the file is kept and snapshots
    later than ``after`` (written by the interrupted run past its checkpoint) are dropped."""

    def __init__(self, path: Path, attrs: dict, keep: bool = False, after: float = 0.0):
        self.path = Path(path)
        if keep and self.path.exists():
            with h5py.File(self.path, "a") as f:
                for name in list(f["snapshots"]):
                    if f["snapshots"][name].attrs["t"] > after + 1e-12:
                        del f["snapshots"][name]
            return
        with h5py.File(self.path, "w") as f:
            for k, v in attrs.items():
                f.attrs[k] = v
            f.create_group("snapshots")

    def write(self, step: int, t: float, arrays: dict[str, np.ndarray]) -> str:
        name = f"{step:09d}"
        with h5py.File(self.path, "a") as f:
            g = f["snapshots"].require_group(name)
            g.attrs["t"] = t
            g.attrs["step"] = step
            for k, a in arrays.items():
                if k in g:
                    del g[k]
                g.create_dataset(k, data=a, compression="gzip", compression_opts=1, shuffle=True)
        return name


def snapshot_times(path) -> list[float]:
    """The times (s) of a file's snapshots, in order, reading no particle data."""
    with h5py.File(path, "r") as f:
        return [float(f["snapshots"][name].attrs["t"]) for name in sorted(f["snapshots"])]


def iter_snapshots(path, fields=None, t0: float = -math.inf, t1: float = math.inf, indices=None):
    """The snapshots as (t, arrays) one at a time, in time order: ``fields`` only these
    arrays; those with t0 <= t <= t1, or those at ``indices`` of the time-ordered list. A
    long series streams from the file, never all frames in memory."""
    with h5py.File(path, "r") as f:
        names = sorted(f["snapshots"])
        for name in names if indices is None else [names[k] for k in sorted(set(indices))]:
            g = f["snapshots"][name]
            t = float(g.attrs["t"])
            if t0 - 1e-9 <= t <= t1 + 1e-9:
                yield t, {k: g[k][()] for k in g if fields is None or k in fields}


def read_snapshots(path, t0: float = -math.inf, t1: float = math.inf,
                   indices=None) -> list[tuple[float, dict[str, np.ndarray]]]:
    """The snapshots of :func:`iter_snapshots` as a list (every array)."""
    return list(iter_snapshots(path, None, t0, t1, indices))


CHECKSUM = "sha256"  # root attribute of a state file: content_digest of the rest


def content_digest(f: h5py.File) -> str:
    """SHA-256 of an open HDF5 file's content: every dataset (name, dtype, shape, bytes, in
    name order) and every root attribute but the checksum itself. Computed from the file as
    read back, so a write and a later check see the same bytes."""
    sha = hashlib.sha256()
    names = []
    f.visititems(lambda name, obj: names.append(name) if isinstance(obj, h5py.Dataset) else None)
    for name in sorted(names):
        a = np.asarray(f[name][()])
        sha.update(f"{name}|{a.dtype.str}|{a.shape}|".encode())
        sha.update(np.ascontiguousarray(a).tobytes() if a.dtype != object else repr(a.tolist()).encode())
    for k in sorted(f.attrs):
        if k != CHECKSUM:
            sha.update(f"{k}={f.attrs[k]!r}|".encode())
    return sha.hexdigest()


def verify_checksum(f: h5py.File, path) -> bool:
    """True when the file's :data:`CHECKSUM` matches its content; False when it has none (a
    file from before checksums); ValueError naming the file when it does not match."""
    stored = f.attrs.get(CHECKSUM)
    if stored is None:
        return False
    stored = stored.decode() if isinstance(stored, bytes) else str(stored)
    if stored != content_digest(f):
        raise ValueError(f"{path}: its content does not match its checksum: the file is damaged")
    return True


def write_state(path, p, attrs: dict, datasets: dict | None = None) -> Path:
    """Write every particle array (current order) and ``datasets`` to ``path``, with
    ``attrs`` as attributes and the content's :func:`content_digest` (verified when read
    back, :func:`verify_checksum`), atomically: a temporary file, fsynced, renamed over
    ``path`` (a ``kill -9`` at any moment leaves the old or the new file, never a torn one)."""
    path = Path(path)
    with atomic_path(path) as tmp:
        with h5py.File(tmp, "w") as f:
            for k, v in attrs.items():
                f.attrs[k] = v
            for k, a in (p.arrays() | (datasets or {})).items():
                f.create_dataset(k, data=a)
        with h5py.File(tmp, "r+") as f:
            f.attrs[CHECKSUM] = content_digest(f)
    return path
