"""Published reference data used to validate runs, with their sources.

Numbers are copied from ``shared/refdata/reference.json`` of the project, which records
where each comes from and how sure we are of it.
"""
from __future__ import annotations

import math

import numpy as np

#: Koshizuka & Oka (1996), Nucl. Sci. Eng. 123:421-434, dam-break surge front.
#: Secondary source: PySPH ``db_exp_data.py`` (ko_data). Z = x_front / L against
#: T = t sqrt(2 g / L), column L x 2L.
KOSHIZUKA_OKA_T = np.array([0.0, 0.381, 0.769, 1.153, 1.537, 1.935, 2.323, 2.719, 3.096])
KOSHIZUKA_OKA_Z = np.array([1.0, 1.111, 1.252, 1.505, 1.892, 2.241, 2.615, 3.003, 3.624])
KOSHIZUKA_OKA_SOURCE = ("Koshizuka, S. & Oka, Y. (1996) Nucl. Sci. Eng. 123:421-434 "
                        "(numbers via PySPH db_exp_data.py)")


def dam_break_nondimensional(t, front_x, column_width: float, g: float = 9.81):
    """T = t sqrt(2 g / L), Z = x / L (Koshizuka & Oka 1996 axes)."""
    t = np.asarray(t, float)
    return t * math.sqrt(2.0 * g / column_width), np.asarray(front_x, float) / column_width


def front_deviation(t, front_x, column_width: float, g: float = 9.81, t_max: float = 2.75):
    """Relative deviation (Z_sph - Z_exp) / Z_exp at the experiment's times T <= t_max,
    the simulated front interpolated linearly in time. Returns (T_exp, deviation)."""
    T, Z = dam_break_nondimensional(t, front_x, column_width, g)
    keep = (KOSHIZUKA_OKA_T > 0) & (KOSHIZUKA_OKA_T <= min(t_max, T.max()))
    Te = KOSHIZUKA_OKA_T[keep]
    Zs = np.interp(Te, T, Z)
    return Te, (Zs - KOSHIZUKA_OKA_Z[keep]) / KOSHIZUKA_OKA_Z[keep]


def ritter_front(t, h0: float, g: float = 9.81):
    """Ritter (1892) dry-bed front position x = 2 sqrt(g h0) t from the dam (inviscid
    shallow water; an upper bound the real front stays behind)."""
    return 2.0 * math.sqrt(g * h0) * np.asarray(t, float)


#: Gu et al. (2017) Table 1: Meireles & Matos stepped spillway, critical depth h_c (m),
#: measured and SPH (dx = 0.004 m) unit discharge (m^2/s). refdata: values from the brief
#: (the stored copy of the paper shows them; status unverified against the journal PDF).
GU_TABLE1 = [
    {"h_c_m": 0.07935, "q_exp_m2_per_s": 0.07, "q_sph_m2_per_s": 0.0683, "error_pct": -2.43},
    {"h_c_m": 0.0716, "q_exp_m2_per_s": 0.06, "q_sph_m2_per_s": 0.0578, "error_pct": -3.67},
    {"h_c_m": 0.0635, "q_exp_m2_per_s": 0.05, "q_sph_m2_per_s": 0.0523, "error_pct": 4.6},
]

#: Gu et al. (2017) §5.4: maximum energy dissipation efficiency of the Dahua chutes (%),
#: laboratory and SPH (dx = 0.004 m, 1:10 model), by number of steps.
GU_DAHUA_DISSIPATION_PCT = {62: {"exp": 75.17, "sph": 80.98}, 45: {"exp": 80.96, "sph": 84.98},
                            31: {"exp": 76.04, "sph": 81.77}}

#: Gu et al. (2017) §5.3: normalised average errors SPH vs laboratory pressures on the steps.
GU_PRESSURE_ERROR_PCT = {"horizontal": (0.8, 4.3), "vertical": (0.7, 4.7)}

#: our own convergence of the Dahua 45-step chute with dx (the presets' scheme, delta-shifting,
#: inlet-fed), measured in the campaign of 2026-12-24 (lanes H and K, docs/validation/README.md):
#: what the report's under-resolved warning quotes.
DAHUA_45_CONVERGENCE = ("our Dahua 45-step runs dissipate 63.8 % at dx = 0.02 m, 74.6 % at 0.015 m and 84.8 % at "
                        "0.01 m, still rising, against the 80.96 % measured (docs/validation/README.md, 2026-12-24)")

GU_SOURCE = "Gu et al. (2017) SPHysics Simulation of Experimental Spillway Hydraulics, Water 9(12):973"


def gu_table1_row(h_c: float, tol: float = 0.01):
    """The Table 1 row whose h_c is within ``tol`` (relative) of ``h_c``, or None."""
    for row in GU_TABLE1:
        if abs(row["h_c_m"] - h_c) <= tol * row["h_c_m"]:
            return row
    return None


def poiseuille_start_up(x, t: float, width: float, g: float, nu: float, terms: int = 200):
    """Plane Poiseuille flow started from rest between no-slip plates at x = 0 and x =
    ``width`` (m), driven by a body force g (m/s^2) along the plates, kinematic viscosity nu
    (m^2/s) (Morris, Fox & Zhu 1997, J. Comput. Phys. 136:214-226, eq. 22):

        u(x, t) = g / (2 nu) x (W - x)
                  - sum_n 4 g W^2 / (nu pi^3 (2n+1)^3) sin((2n+1) pi x / W) exp(-(2n+1)^2 pi^2 nu t / W^2)

    the velocity along the plates (m/s), in the direction of g; steady u_max = g W^2 / (8 nu)."""
    x = np.asarray(x, float)
    u = g / (2.0 * nu) * x * (width - x)
    for n in range(terms):
        k = 2 * n + 1
        u -= (4.0 * g * width ** 2 / (nu * math.pi ** 3 * k ** 3) * np.sin(k * math.pi * x / width)
              * math.exp(-k * k * math.pi ** 2 * nu * t / width ** 2))
    return u


def critical_depth(q: float, g: float = 9.81) -> float:
    """d_c = (q^2 / g)^(1/3) (m) for unit discharge q (m^2/s): the closed form the cases and
    the analysis share."""
    return (q * q / g) ** (1.0 / 3.0)


def conjugate_depth_ratio(froude: float) -> float:
    """Belanger (1828): y2 / y1 = (sqrt(1 + 8 Fr1^2) - 1) / 2, momentum across a hydraulic jump."""
    return 0.5 * (math.sqrt(1.0 + 8.0 * froude * froude) - 1.0)
