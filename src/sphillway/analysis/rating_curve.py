"""A weir's rating curve from one run: the head over the crest against the discharge passing
it, read while the inlet's hydrograph rises slowly (issue 28 item 6), beside steady runs and
the broad-crested weir relation.

In blocks of ``block`` seconds (default 2 s) of the run (after the hydrograph's first ``skip`` seconds):

* q: the crest gauge's discharge by net mass crossing (``discharge`` gauge, q_mass), the
  block's mean;
* the total head over the crest, H_e = (z_s - z_crest) + (q / (z_s - z_floor))^2 / (2 g), z_s
  the block's median reservoir level (``reservoir`` gauge, 0.3 m upstream of the weir), z_floor
  the approach floor. The median, not the mean: the gauge's level (the highest point where the
  kernel fill reaches 0.5) drops by one to four rows for single samples whenever the surface
  row thins; on the Meireles-Matos one-run curve at dx 0.01 m such drop-outs (10-40 mm, several
  a second in its hold at q = 0.045, where the approach's top 5 cm flowed at a quarter of the
  mean) set the block means 1.6 mm (1.7 % of the head) under the medians, and the curve read
  -2.7 % against the steady runs at their lowest q (with medians, within 0.5 %);
* quasi-steadiness: the water stored upstream of the gauge as the level rises,
  (x_gauge - x_inlet) dz_s/dt (the level's trend over RATE_WINDOW either side), as a
  fraction of q; a block above ``MAX_STORAGE`` is flagged
  (its q at the crest lags the inflow by that much);
* the discharge coefficient of the broad-crested weir relation q = C_d (2/3)^(3/2) sqrt(g)
  H_e^(3/2) (ideal critical flow over the crest, C_d = 1; Bos 1989, via shared/refdata:
  typical C_d 0.85-1.0, unverified).

:func:`against_steady` reads the one-run curve, its power-law fit H_e = a q^b over the
quasi-steady blocks (:func:`head_at`), at the discharges of steady runs of the same weir and
gives the difference in head (the acceptance: within 2 %).
"""
from __future__ import annotations

import math

import numpy as np

from .hydraulics import G

BLOCK_S = 2.0  # blocks of this many seconds: at 0.5 s the reservoir's sloshing left +-5 % in head (Meireles-Matos, dx 0.01 m)
MAX_STORAGE = 0.02  # blocks storing more than this fraction of q upstream of the gauge are not quasi-steady
#: dz/dt is the least-squares slope of the block levels within this many seconds either side:
#: the reservoir level sloshes by a few mm (measured on Meireles-Matos at dx 0.01 m), so the
#: difference of neighbouring 0.5 s blocks is noise (it flagged two thirds of the blocks)
RATE_WINDOW = 4.0  # two blocks either side: the first and last blocks still have three
IDEAL = (2.0 / 3.0) ** 1.5  # q = C_d IDEAL sqrt(g) H^1.5 over a broad crest (critical depth 2/3 H)
RELATION_SOURCE = "broad-crested weir, q = C_d (2/3)^1.5 sqrt(g) H^1.5 (Bos 1989; shared/refdata broad_crested_weir)"


def total_head(level: float, crest: float, floor: float, q: float, g: float = G) -> float:
    """H_e = (level - crest) + (q / (level - floor))^2 / (2 g) (m)."""
    u = q / (level - floor)
    return level - crest + u * u / (2.0 * g)


def weir_head(q: float, c_d: float = 1.0, g: float = G) -> float:
    """The head H_e (m) the broad-crested relation gives for q (m^2/s) at coefficient C_d."""
    return (q / (c_d * IDEAL * math.sqrt(g))) ** (2.0 / 3.0)


def rating_curve(discharge: dict, reservoir: dict, crest: float, floor: float, storage_length: float,
                 block: float = BLOCK_S, skip: float = 1.0, g: float = G) -> dict:
    """The curve's blocks (see the module docstring) from the ``discharge`` and ``reservoir``
    gauges' samples; ``crest``, ``floor`` (m) the crest and approach-floor elevations,
    ``storage_length`` (m) from the inlet line to the gauge."""
    t = np.asarray(discharge["t"], float)
    q = np.asarray(discharge["q_mass"], float)
    tr = np.asarray(reservoir["t"], float)
    level = np.asarray(reservoir["elevation"], float).reshape(tr.size, -1)[:, 0]
    edges = np.arange(skip, t[-1] + 1e-9, block) if t.size else np.zeros(0)
    rows = []
    for a, b in zip(edges[:-1], edges[1:]):
        qs = q[(t > a) & (t <= b)]
        zs = level[(tr > a) & (tr <= b)]
        qs, zs = qs[np.isfinite(qs)], zs[np.isfinite(zs)]
        if qs.size < 2 or zs.size < 2:
            continue
        qm, zm = float(qs.mean()), float(np.median(zs))
        if qm <= 0.0 or zm <= crest:
            continue
        head = total_head(zm, crest, floor, qm, g)
        rows.append({"t_s": 0.5 * (a + b), "q_m2_per_s": qm, "level_m": zm, "head_m": head,
                     "c_d": qm / (IDEAL * math.sqrt(g) * head ** 1.5)})
    tb = np.array([r["t_s"] for r in rows])
    zb = np.array([r["level_m"] for r in rows])
    for r in rows:  # dz/dt: the slope of the block levels within RATE_WINDOW of the block
        near = np.abs(tb - r["t_s"]) <= RATE_WINDOW + 1e-9
        rate = float(np.polyfit(tb[near], zb[near], 1)[0]) if near.sum() >= 3 else math.nan  # too few: unknown
        r["storage_fraction"] = storage_length * rate / r["q_m2_per_s"]
        r["quasi_steady"] = bool(abs(r["storage_fraction"]) <= MAX_STORAGE)  # NaN: False
    steady = [r for r in rows if r["quasi_steady"]]
    out = {"block_s": block, "skip_s": skip, "crest_m": crest, "floor_m": floor, "blocks": rows,
           "c_d_mean": float(np.mean([r["c_d"] for r in steady])) if steady else None,
           "relation": RELATION_SOURCE, "max_storage_fraction": MAX_STORAGE, "fit": None}
    if len(steady) >= 3:  # H_e = a q^b over the quasi-steady blocks (b = 2/3 for a constant C_d)
        lq = np.log([r["q_m2_per_s"] for r in steady])
        lh = np.log([r["head_m"] for r in steady])
        b, a = np.polyfit(lq, lh, 1)
        out["fit"] = {"a": float(math.exp(a)), "b": float(b), "q_min": float(math.exp(lq.min())),
                      "q_max": float(math.exp(lq.max())),
                      "rms_residual_pct": float(100 * np.sqrt(np.mean((lh - (a + b * lq)) ** 2)))}
    return out


def head_at(curve: dict, q: float) -> float | None:
    """The one-run curve's head at discharge q: its power-law fit H_e = a q^b over the
    quasi-steady blocks (None outside their range of q, or without a fit)."""
    fit = curve.get("fit")
    if not fit or not fit["q_min"] <= q <= fit["q_max"]:
        return None
    return fit["a"] * q ** fit["b"]


def against_steady(curve: dict, steady: list[dict]) -> list[dict]:
    """For each steady run {"name", "q_m2_per_s", "head_m"}: the one-run curve's head at its
    q and the difference in % of the steady head."""
    out = []
    for s in steady:
        h = head_at(curve, s["q_m2_per_s"])
        out.append(s | {"curve_head_m": h, "head_difference_pct": None if h is None
                        else 100.0 * (h - s["head_m"]) / s["head_m"]})
    return out
