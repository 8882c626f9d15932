"""Specific energy along the chute and the energy dissipation efficiency (Gu et al. 2017
§5.4, Fig. 12), from the ``chute`` and ``reservoir`` gauges averaged over the steady window.

At each step edge k: E_k = z_b,k + d_k cos(theta) + U_k^2 / (2 g) above the datum (the chute
toe), with d_k the clear-water depth normal to the pseudo-bottom (the water volume over the
section, as Chanson (2002) uses for skimming flow; the depth to the highest particle of the
column overstates it where the particles spread) and U_k the mean velocity along it
(:class:`~sphillway.gauges.ChuteSectionsGauge`); a second estimate takes U from continuity,
U = q / d_k. The upstream head is
H_0 = (reservoir level - datum) + (q / reservoir depth)^2 / (2 g) (the level the window's median:
the level gauge drops out, :func:`~sphillway.analysis.steady.window_median`), and the efficiency
eta_k = (H_0 - E_k) / H_0.

The friction the chute exerts on the flow is read from the same sections: over the lower
half of the chute (step edges N/2 .. N-1) the friction slope S_f = -dH/ds is the
least-squares slope of the total head E_k against the distance along the pseudo-bottom,
and f = 8 g d S_f / U^2 with U the mean velocity there and d = q / U (continuity): the
Darcy friction factor that skimming flow has at 0.1-0.3 (Chanson, Yasuda & Ohtsu 2002).
A chute whose flow has a far smaller f than that dissipates too little, whatever the
resolution of the sections.

Two stations are reported: the end of the chute (the last step edge above the toe, k =
N - 1: the flow that leaves the steps, what Chanson's residual-energy relation describes)
and the toe (k = N, level with the stilling-basin floor: its section cuts the pool and the
hydraulic jump, so it includes the jump's dissipation).
"""
from __future__ import annotations

import math

import numpy as np

from .hydraulics import darcy_friction_factor, dissipation_efficiency, specific_energy, upstream_head
from .steady import window_mean, window_median


def energy_along_chute(chute: dict, reservoir: dict, t0: float, t1: float, q: float, datum: float,
                       reservoir_floor: float = 0.0) -> dict:
    geo = chute["geometry"]
    theta = float(geo["angle_rad"][0])
    d = window_mean(chute["t"], chute["depth"], t0, t1)
    d_w = window_mean(chute["t"], chute["clear_depth"], t0, t1)
    u = window_mean(chute["t"], chute["velocity"], t0, t1)
    q_sec = window_mean(chute["t"], chute["discharge"], t0, t1)
    z_b = np.asarray(geo["y"]) - datum
    energy = specific_energy(z_b, d_w, theta, u)
    with np.errstate(divide="ignore", invalid="ignore"):
        energy_q = specific_energy(z_b, d_w, theta, np.where(d_w > 0, q / d_w, np.nan))
    level = float(window_median(reservoir["t"], reservoir["elevation"], t0, t1)[0])  # robust to the gauge's drop-outs
    h0 = upstream_head(level, datum, q, level - reservoir_floor)
    eta = dissipation_efficiency(h0, energy)
    eta_q = dissipation_efficiency(h0, energy_q)
    n = eta.size - 1
    return {
        "x_m": np.asarray(geo["x"]).tolist(), "distance_along_m": np.asarray(geo["distance_along"]).tolist(),
        "step": np.asarray(geo["step"]).tolist(), "z_b_m": z_b.tolist(),
        "depth_m": d.tolist(), "clear_depth_m": d_w.tolist(), "velocity_m_per_s": u.tolist(),
        "section_discharge_m2_per_s": q_sec.tolist(),
        "specific_energy_m": energy.tolist(), "specific_energy_continuity_m": energy_q.tolist(),
        "efficiency": eta.tolist(), "efficiency_continuity": eta_q.tolist(),
        "reservoir_level_m": level, "upstream_head_m": h0, "datum_m": datum, "theta_rad": theta,
        "efficiency_chute_end": float(eta[n - 1]), "efficiency_chute_end_continuity": float(eta_q[n - 1]),
        "efficiency_toe": float(eta[n]), "efficiency_toe_continuity": float(eta_q[n]),
        "efficiency_max_on_chute": float(np.nanmax(eta[:n])) if np.isfinite(eta[:n]).any() else math.nan,
        "friction": chute_friction(energy[:n], np.asarray(geo["distance_along"])[:n], u[:n], q, theta),
    }


def chute_friction(head, distance, velocity, q: float, theta: float) -> dict:
    """The Darcy friction factor of the flow over the lower half of the chute: ``head`` E_k
    (m), ``distance`` s_k along the pseudo-bottom (m) and ``velocity`` U_k (m/s) at the step
    edges k = 0 .. N-1 above the toe (see the module docstring). For comparison, S_f equals
    the bed slope sin(theta) once the flow is uniform."""
    head, distance, velocity = (np.asarray(a, float) for a in (head, distance, velocity))
    lower = np.arange(head.size) >= head.size // 2
    ok = lower & np.isfinite(head) & np.isfinite(velocity)
    out = {"edges": [int(head.size // 2), int(head.size - 1)], "bed_slope": math.sin(theta)}
    if ok.sum() < 3:
        return out | {"friction_slope": math.nan, "velocity_m_per_s": math.nan, "depth_m": math.nan, "f": math.nan}
    slope = -float(np.polyfit(distance[ok], head[ok], 1)[0])
    u = float(np.mean(velocity[ok]))
    d = q / u
    return out | {"friction_slope": slope, "velocity_m_per_s": u, "depth_m": d,
                  "f": float(darcy_friction_factor(slope, d, u))}
