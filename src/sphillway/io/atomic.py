"""Files written whole or not at all: every file sphillway writes goes to a temporary name
beside its final one, is flushed to disk, and is renamed over the final name only once
complete (``os.replace``: atomic on one file system). An interrupted write (Ctrl-C, SIGTERM,
``kill -9``, a full disk, an exception) therefore leaves the old file whole, and the
temporary one is removed where the process can still do so.

    with atomic_path(run_dir / "report.html") as tmp:
        tmp.write_text(page)              # or any writer given the path: h5py, savefig, ffmpeg

    write_text_atomic(run_dir / "summary.json", text)
"""
from __future__ import annotations

import os
from contextlib import contextmanager
from pathlib import Path

TMP_SUFFIX = ".tmp"


def temporary_name(path: Path) -> Path:
    """``name.tmp<pid>.<ext>`` beside ``path``: the extension kept last, so writers that
    choose a format by it (matplotlib, ffmpeg, imageio) write the right one."""
    path = Path(path)
    return path.with_name(f"{path.stem}{TMP_SUFFIX}{os.getpid()}{path.suffix}")


@contextmanager
def atomic_path(path):
    """Yield a temporary path to write ``path``'s content to; on success it is fsynced and
    renamed over ``path``, on an exception (KeyboardInterrupt included) removed."""
    path = Path(path)
    tmp = temporary_name(path)
    try:
        yield tmp
        with open(tmp, "rb+") as fh:
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


def write_text_atomic(path, text: str, encoding: str = "utf-8") -> Path:
    """``path.write_text(text)``, atomically (:func:`atomic_path`)."""
    with atomic_path(path) as tmp:
        tmp.write_text(text, encoding=encoding)
    return Path(path)
