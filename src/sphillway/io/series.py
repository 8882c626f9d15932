"""Time series as CSV: one row per sample, first column ``t`` (s)."""
from __future__ import annotations

import csv
from pathlib import Path

from .atomic import atomic_path
from .run_folder import RunFolderError


def write_series(path: Path, rows: list[dict]) -> None:
    if not rows:
        return
    keys = list(rows[0])
    with atomic_path(path) as tmp, open(tmp, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=keys)
        w.writeheader()
        for r in rows:
            w.writerow({k: (f"{v:.9g}" if isinstance(v, float) else v) for k, v in r.items()})


class SeriesError(RunFolderError):
    """A time-series file that is not sphillway's: a line that is not numbers."""


def read_series(path: Path) -> dict[str, list[float]]:
    """The columns of a series CSV written by :func:`write_series`; SeriesError naming the
    file and the line when one is not a row of numbers."""
    try:
        with open(path, newline="") as f:
            rows = list(csv.DictReader(f))
        keys = list(rows[0]) if rows else []
        out = {k: [] for k in keys}
        for line, r in enumerate(rows, start=2):
            for k in keys:
                try:
                    out[k].append(float(r[k]))
                except (TypeError, ValueError):
                    raise SeriesError(f"{path}: line {line} ({k} = {r[k]!r}) is not a number: the file is damaged or "
                                      f"not written by sphillway") from None
    except (OSError, UnicodeDecodeError, csv.Error) as e:
        raise SeriesError(f"{path} cannot be read: {e}") from None
    return out
