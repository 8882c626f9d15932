"""Shared construction of a paddle-driven spillway case (Gu et al. 2017 §4-5).

A reservoir of still water between a push-paddle and the weir, prefilled to the head the
weir needs, is pushed over the crest by the paddle moving at U_p = q / d (d = weir height +
head): the paddle displaces exactly the target unit discharge q. Fluid leaves through the
outlet at the downstream end; fluid anywhere else outside the walls is a leak.

Time series (``series.csv``): ``q_gauge`` = depth-integrated velocity at the gauge section,
sum over fluid particles within dx/2 of x_gauge of (m/rho) u / dx (m^2/s); ``head`` = water
level above the crest 0.3 m upstream of the weir face (m); ``paddle_x`` (m).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from functools import partial

import numpy as np

from ..boundaries import LinearMotion, Outlet
from ..geometry import fill_above, hydrostatic_density, wall_layers
from ..physics.eos import TaitEOS
from ..scheme import Scheme
from ..state import FLUID, WALL, Particles
from .case import Box, Case, check_memory, check_t_end


def weir_head(q: float, cd: float, g: float = 9.81) -> float:
    """H = (q / (C_d (2/3)^1.5 sqrt(g)))^(2/3): head (m) a broad crest needs to pass q
    (Bos 1989; refdata broad_crested_weir)."""
    return (q / (cd * (2.0 / 3.0) ** 1.5 * math.sqrt(g))) ** (2.0 / 3.0)


@dataclass(frozen=True)
class Spillway:
    """Geometry of a paddle-driven spillway (all m)."""

    profile: list          # wall surface from behind the paddle to past the outlet
    x_paddle: float        # paddle's initial position (the fluid starts here)
    x_weir: float          # upstream face of the weir (the fluid ends here)
    crest_y: float         # crest elevation above the reservoir floor (y = 0)
    x_gauge: float         # discharge gauge section
    x_outlet: float        # fluid beyond this x leaves the domain


def gauge_series(sp: Spillway, p, case) -> dict:
    dx = case.dx
    fluid = p.kind == FLUID
    slab = fluid & (np.abs(p.x - sp.x_gauge) < 0.5 * dx)
    q = float(np.sum(p.m[slab] / p.rho[slab] * p.u[slab]) / dx)
    up = fluid & (np.abs(p.x - (sp.x_weir - 0.3)) < dx)
    head = float(p.y[up].max() + 0.5 * dx - sp.crest_y) if up.any() else float("nan")
    return {"q_gauge": q, "head": head, "paddle_x": float(p.x[p.group == 0].max())}


def steady_discharge(sp: Spillway, sim) -> dict:
    """q over the last third of the run: the gauge's mean, and the outlet's mass rate / rho0."""
    rows = sim.series_rows
    q_target = sim.case.parameters["q_target_m2_per_s"]
    out = {"q_target_m2_per_s": q_target,
           "q_method": f"mean over the last third of the run of the depth-integrated velocity at "
                       f"x = {sp.x_gauge} m, and the outlet's mass rate / rho0 over the same window"}
    if len(rows) < 3:
        return out
    t_end = rows[-1]["t"]
    t0 = t_end * 2.0 / 3.0
    out["window_s"] = [t0, t_end]
    out["q_gauge_m2_per_s"] = float(np.mean([r["q_gauge"] for r in rows if r["t"] >= t0]))
    out["q_gauge_error_pct"] = 100.0 * (out["q_gauge_m2_per_s"] - q_target) / q_target
    o = [r for r in sim.outflow_rows if r["t"] >= t0]
    if len(o) > 1:
        dm = o[-1]["cumulative_kg_per_m"] - o[0]["cumulative_kg_per_m"] + o[0]["mass_kg_per_m"]
        out["q_outlet_m2_per_s"] = dm / sim.case.eos.rho0 / (t_end - t0)
        out["q_outlet_error_pct"] = 100.0 * (out["q_outlet_m2_per_s"] - q_target) / q_target
    return out


def spillway_figures(window, series: dict, case, out_dir) -> list:
    """The hydrograph at the gauge and the outlet against the target q, and a zoom on the
    cavities of the middle steps of the chute at the end of the run."""
    from ..io.hdf5 import state_arrays
    from ..io.series import read_series
    from ..plotting import cavity_figure, discharge_figure
    outflow = read_series(out_dir / "outflow.csv") if (out_dir / "outflow.csv").exists() else None
    files = [discharge_figure(series, outflow, case.parameters["q_target_m2_per_s"], case.dx,
                              out_dir / "discharge.png", case.eos.rho0)]
    x0, y0, x1, y1 = window
    t = series["t"][-1] if series.get("t") else 0.0
    files.append(cavity_figure(state_arrays(case.particles, case.eos), t, case.dx, (x0, x1), (y0, y1),
                               out_dir / "cavities.png", case.name))
    return files


def spillway_case(sp: Spillway, *, name: str, description: str, q: float, head: float, dx: float,
                  t_end: float, scheme: Scheme, c0: float | None, paddle_ramp: float,
                  snapshot_interval: float, parameters: dict) -> Case:
    """Build the particles (walls, paddle, prefilled reservoir) and the case."""
    check_t_end(t_end)
    depth = sp.crest_y + head
    check_memory((sp.x_weir - sp.x_paddle) * depth / dx ** 2 + 4 * (sp.x_outlet - sp.x_paddle) / dx, dx)
    drop = sp.crest_y - min(y for _, y in sp.profile)
    v_max = math.sqrt(2.0 * scheme.gravity * (head + drop))  # free fall from the reservoir level
    eos = TaitEOS(c0=c0) if c0 else TaitEOS.for_speed(v_max)
    wx, wy = wall_layers(sp.profile, dx)
    top = depth + 0.15
    # the paddle's foot reaches below the floor surface, overlapping the floor's wall layers
    # (wall particles do not interact), so no fluid can be squeezed under it (DESIGN §6)
    px, py = wall_layers([(sp.x_paddle, top), (sp.x_paddle, -dx)], dx)
    fx, fy = fill_above(sp.profile, sp.x_paddle, sp.x_weir, depth, dx)
    frho = hydrostatic_density(fy, depth, eos, scheme.gravity)
    x = np.concatenate([fx, wx, px])
    y = np.concatenate([fy, wy, py])
    rho = np.concatenate([frho, np.full(wx.size + px.size, eos.rho0)])
    kind = np.concatenate([np.full(fx.size, FLUID), np.full(wx.size + px.size, WALL)])
    group = np.concatenate([np.full(fx.size + wx.size, -1), np.zeros(px.size, int)])
    particles = Particles.create(x, y, rho, rho * dx * dx, kind, group=group)
    u_p = q / depth
    xs = [px_ for px_, _ in sp.profile]
    edges = [pt for pt in sp.profile if sp.x_weir < pt[0] < sp.x_outlet and pt[1] < sp.crest_y]
    mid = edges[len(edges) // 2] if edges else (sp.x_weir, sp.crest_y)
    span = max(0.3, 12 * dx)
    window = (mid[0] - span / 2, mid[1] - span / 3, mid[0] + span / 2, mid[1] + span / 3)
    return Case(
        name=name, description=description, particles=particles, dx=dx, eos=eos, scheme=scheme,
        domain=Box(min(xs), max(xs) + dx, min(y for _, y in sp.profile) - 2 * dx),
        t_end=t_end, snapshot_interval=snapshot_interval, series_interval=0.02,
        motions=[LinearMotion(u=u_p, ramp=paddle_ramp)], outlet=Outlet(sp.x_outlet), floor=sp.profile,
        series=partial(gauge_series, sp), results=partial(steady_discharge, sp),
        reference_figures=partial(spillway_figures, window),
        parameters=parameters | {"q_target_m2_per_s": q, "prefill_head_m": head, "upstream_depth_m": depth,
                                 "paddle_speed_m_per_s": u_p, "paddle_ramp_s": paddle_ramp,
                                 "x_paddle_m": sp.x_paddle, "x_weir_m": sp.x_weir,
                                 "x_gauge_m": sp.x_gauge, "x_outlet_m": sp.x_outlet},
    )
