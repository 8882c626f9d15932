"""Numba's on-disk compile cache kept in step with the package's source.

Numba (``cache=True``) keys a cached function on its own source file's modification time and
size only. A function that inlines another module's (``inline="always"``, how the pair terms
and the wall density reach the loops of :mod:`sphillway.physics.rates` and
:mod:`sphillway.solver.integrators`) keeps the old machine code when only that other file changes:
measured here, after the wall-density clamp in ``boundaries/dynamic.py`` was edited, a run
reproduced the previous code's result bitwise until the ``integrators`` cache files were
removed. A ``git pull`` or an edit that touches one module would run stale physics silently.

:func:`purge_stale` (called by ``sphillway/__init__.py`` before anything is compiled) stamps
the package's source, the (path, size, mtime) of every ``.py`` file, into
``__pycache__/numba_source_stamp`` and deletes every numba cache file (``*.nbi``, ``*.nbc``)
under the package when the stamp differs from the one written last: after any change the
first import compiles afresh (tens of seconds), never with a stale inlined callee.
"""
from __future__ import annotations

import hashlib
import logging
import os
from pathlib import Path

log = logging.getLogger(__name__)

STAMP = "numba_source_stamp"
CACHE_SUFFIXES = (".nbi", ".nbc")


def source_stamp(root: Path) -> str:
    """SHA-256 of the sorted (relative path, size, mtime_ns) of the ``.py`` files under ``root``."""
    digest = hashlib.sha256()
    for path in sorted(root.rglob("*.py")):
        st = path.stat()
        digest.update(f"{path.relative_to(root)}\0{st.st_size}\0{st.st_mtime_ns}\n".encode())
    return digest.hexdigest()


def purge_stale(root: Path) -> int:
    """Delete the numba cache files under ``root`` if its source changed since the last call
    (or was never stamped); returns how many were deleted. Quiet where the tree is read-only
    (an installed package: numba then caches elsewhere or not at all)."""
    stamp_file = root / "__pycache__" / STAMP
    stamp = source_stamp(root)
    try:
        if stamp_file.exists() and stamp_file.read_text() == stamp:
            return 0
        removed = 0
        for path in root.rglob("*"):
            if path.suffix in CACHE_SUFFIXES:
                path.unlink(missing_ok=True)
                removed += 1
        stamp_file.parent.mkdir(exist_ok=True)
        tmp = stamp_file.with_name(f"{STAMP}.{os.getpid()}.tmp")
        tmp.write_text(stamp)
        os.replace(tmp, stamp_file)
    except OSError as e:  # read-only or racing another process: numba's own cache rules apply
        log.debug("numba cache not checked: %s", e)
        return 0
    if removed:
        log.info("source changed since the last compile: %d numba cache files removed", removed)
    return removed
