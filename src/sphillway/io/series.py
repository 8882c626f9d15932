"""Time series as CSV: one row per sample, first column ``t`` (s)."""
from __future__ import annotations

import csv
from pathlib import Path

from .atomic import atomic_path


def write_series(path: Path, rows: list[dict]) -> None:
    if not rows:
        return
    keys = list(rows[0])
    with atomic_path(path) as tmp, open(tmp, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=keys)
        w.writeheader()
        for r in rows:
            w.writerow({k: (f"{v:.9g}" if isinstance(v, float) else v) for k, v in r.items()})


def read_series(path: Path) -> dict[str, list[float]]:
    with open(path) as f:
        rows = list(csv.DictReader(f))
    return {k: [float(r[k]) for r in rows] for k in (rows[0] if rows else [])}
