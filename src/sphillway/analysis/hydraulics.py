"""Open-channel hydraulics used to read a spillway run (SI units, g = 9.81 m/s^2).

Definitions (docs/analysis.md):

* critical depth d_c = (q^2 / g)^(1/3) (textbook);
* specific energy at a chute section, above the datum (the chute toe):
  E = z_b + d cos(theta) + U^2 / (2 g), with z_b the pseudo-bottom elevation, d the depth
  normal to it and U the depth-averaged velocity (kinetic-energy coefficient 1);
* upstream total head H_0 = (reservoir level - datum) + U_0^2 / (2 g), U_0 = q / depth of
  the reservoir;
* energy dissipation efficiency eta = (H_0 - E) / H_0 (Gu et al. 2017 Fig. 12);
* Darcy friction factor of the chute flow f = 8 g R_h S_f / U^2, with S_f = -dH/ds the
  friction slope (the fall of the total head along the pseudo-bottom) and R_h = d for a
  wide (two-dimensional) channel (Chanson 2002: skimming flow f = 0.1-0.3, typically 0.2);
* normalised average error between computed s_i and reference e_i:
  eps = (1/N) sum |s_i - e_i| / max_i |e_i|. Gu et al. (2017) quote such errors without
  defining them; normalising by the largest reference value keeps the measure finite for
  pressures that change sign on a vertical face.
"""
from __future__ import annotations

import math

import numpy as np

G = 9.81


def bisect_root(fn, target: float, lo: float, hi: float, iterations: int = 200, geometric: bool = False) -> float:
    """x in [lo, hi] where the increasing function ``fn`` reaches ``target``, by bisection
    (``geometric``: in log x, for a root spanning decades); the caller checks the bracket."""
    for _ in range(iterations):
        mid = math.sqrt(lo * hi) if geometric else 0.5 * (lo + hi)
        lo, hi = (mid, hi) if fn(mid) < target else (lo, mid)
    return math.sqrt(lo * hi) if geometric else 0.5 * (lo + hi)


from ..core.reference import critical_depth  # noqa: E402,F401  (d_c, written once; re-exported)


def specific_energy(z_b, depth, theta: float, velocity, g: float = G):
    """E = z_b + d cos(theta) + U^2 / (2 g) (m above the datum)."""
    return np.asarray(z_b) + np.asarray(depth) * math.cos(theta) + np.asarray(velocity) ** 2 / (2.0 * g)


def upstream_head(level: float, datum: float, q: float, reservoir_depth: float, g: float = G) -> float:
    """H_0 = (level - datum) + (q / depth)^2 / (2 g) (m)."""
    u0 = q / reservoir_depth
    return level - datum + u0 * u0 / (2.0 * g)


def dissipation_efficiency(h0: float, energy):
    """eta = (H_0 - E) / H_0 (-)."""
    return (h0 - np.asarray(energy)) / h0


def darcy_friction_factor(friction_slope, depth, velocity, g: float = G):
    """f = 8 g R_h S_f / U^2 (-), R_h = d for a wide channel (Darcy-Weisbach)."""
    return 8.0 * g * np.asarray(depth) * np.asarray(friction_slope) / np.asarray(velocity) ** 2


def normalised_average_error(computed, reference) -> float:
    """eps = mean |s_i - e_i| / max |e_i| (-), over the pairs where both are finite."""
    s, e = np.asarray(computed, float), np.asarray(reference, float)
    ok = np.isfinite(s) & np.isfinite(e)
    if not ok.any():
        return math.nan
    return float(np.mean(np.abs(s[ok] - e[ok])) / np.max(np.abs(e[ok])))


def froude_number(velocity, depth, theta: float = 0.0, g: float = G):
    """Fr = U / sqrt(g d cos(theta)) (-)."""
    return np.asarray(velocity) / np.sqrt(g * np.asarray(depth) * math.cos(theta))
