"""Wall-surface profiles of hydraulic structures as polylines [(x, y), ...] in m, running
downstream (fluid above, i.e. on the left of travel). Join them with :func:`join`.
"""
from __future__ import annotations

import math

import numpy as np


def join(*parts) -> list[tuple[float, float]]:
    """Concatenate polylines, dropping a repeated joint point."""
    out: list[tuple[float, float]] = []
    for part in parts:
        for pt in part:
            pt = (float(pt[0]), float(pt[1]))
            if not out or math.hypot(pt[0] - out[-1][0], pt[1] - out[-1][1]) > 1e-12:
                out.append(pt)
    return out


def broad_crested_weir(x_face: float, floor_y: float, crest_y: float, length: float):
    """Vertical upstream face at x_face from the floor to the crest, then a horizontal crest
    of ``length`` (m)."""
    return [(x_face, floor_y), (x_face, crest_y), (x_face + length, crest_y)]


def stepped_chute(x0: float, y0: float, steps: int, height: float, length: float):
    """``steps`` steps of riser ``height`` and tread ``length`` (m) down from the edge
    (x0, y0): each step a vertical riser then a horizontal tread. Slope = height / length."""
    pts = [(x0, y0)]
    x, y = x0, y0
    for _ in range(steps):
        y -= height
        pts.append((x, y))
        x += length
        pts.append((x, y))
    return pts


def wes_ogee(x_apex: float, y_apex: float, design_head: float, slope: float, points: int = 40):
    """WES standard ogee crest (USACE), apex at (x_apex, y_apex), design head H_d (m).

    Downstream: x^1.85 = 2 H_d^0.85 y (x, y from the apex, y downward) down to the tangent
    point where dy/dx = ``slope`` (the chute slope, vertical/horizontal). Upstream: the
    compound circular quadrant R1 = 0.5 H_d for -0.175 H_d <= x <= 0 and R2 = 0.2 H_d for
    -0.282 H_d <= x <= -0.175 H_d (refdata: upstream shape unverified), met by a vertical
    upstream face. Returns the profile from the top of the upstream face to the tangent point.
    """
    hd = design_head
    # upstream: circle R1 centred (0, -0.5 hd) below the apex (y upward here)
    r1, r2 = 0.5 * hd, 0.2 * hd
    xa = np.linspace(-0.175 * hd, 0.0, points // 4)
    ya1 = -r1 + np.sqrt(np.maximum(r1 ** 2 - xa ** 2, 0.0))
    # circle R2 tangent to R1 at x = -0.175 hd: centre on the line through R1's centre
    xt = -0.175 * hd
    yt = -r1 + math.sqrt(r1 ** 2 - xt ** 2)
    cx = xt * (1 - r2 / r1)
    cy = -r1 + (yt + r1) * (r2 / r1)
    xb = np.linspace(-0.282 * hd, xt, points // 4)
    yb = cy + np.sqrt(np.maximum(r2 ** 2 - (xb - cx) ** 2, 0.0))
    # downstream: y_down = x^1.85 / (2 hd^0.85)
    x_tan = (2.0 * slope * hd ** 0.85 / 1.85) ** (1.0 / 0.85)
    xd = np.linspace(0.0, x_tan, points)[1:]
    yd = -xd ** 1.85 / (2.0 * hd ** 0.85)
    xs = np.concatenate([xb, xa[1:], xd])
    ys = np.concatenate([yb, ya1[1:], yd])
    return [(x_apex + a, y_apex + b) for a, b in zip(xs, ys)]


def distance_to_polyline(x: np.ndarray, y: np.ndarray, points) -> np.ndarray:
    """Distance (m) from each point to the nearest segment of the polyline."""
    pts = np.asarray(points, float)
    best = np.full(x.shape, np.inf)
    for (ax, ay), (bx, by) in zip(pts[:-1], pts[1:]):
        ex, ey = bx - ax, by - ay
        ll = ex * ex + ey * ey
        s = np.clip(((x - ax) * ex + (y - ay) * ey) / ll, 0.0, 1.0) if ll > 0 else 0.0
        best = np.minimum(best, np.hypot(x - ax - s * ex, y - ay - s * ey))
    return best


def floor_height(x: np.ndarray, points) -> np.ndarray:
    """Height (m) of the profile above x (the highest surface at that x)."""
    pts = np.asarray(points, float)
    out = np.full(np.shape(x), -np.inf)
    for (ax, ay), (bx, by) in zip(pts[:-1], pts[1:]):
        if bx == ax:
            continue
        lo, hi = min(ax, bx), max(ax, bx)
        inside = (x >= lo) & (x <= hi)
        yy = ay + (x - ax) * (by - ay) / (bx - ax)
        out = np.where(inside, np.maximum(out, yy), out)
    return out


def fill_above(points, x0: float, x1: float, surface: float, dx: float, base: float | None = None):
    """Lattice points (spacing dx) with x0 < x < x1 between the profile and the level
    ``surface`` (m), at least dx/2 from every wall surface: the fluid never overlaps walls.
    Rows sit at base + (k + 1/2) dx (base: the profile's lowest point unless given)."""
    xs = x0 + (np.arange(int(math.floor((x1 - x0) / dx))) + 0.5) * dx
    lo = min(p[1] for p in points) if base is None else base
    ys = lo + (np.arange(int(math.floor((surface - lo) / dx))) + 0.5) * dx
    xx, yy = np.meshgrid(xs, ys)
    xx, yy = xx.ravel(), yy.ravel()
    keep = (yy > floor_height(xx, points)) & (distance_to_polyline(xx, yy, points) >= 0.5 * dx - 1e-9)
    return xx[keep], yy[keep]
