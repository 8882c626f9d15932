"""Dynamic boundary particles along a polyline, in a staggered double layer.

Layer 1 lies on the wall line at spacing ~dx; layer 2 lies dx/2 behind it (away from the
fluid) and is shifted by half a spacing along the wall (the SPHysics staggered layout).
The fluid is on the left of the direction of travel along the polyline.
At a corner where the back layer opens out (a convex corner seen from behind), one
particle fills the gap; where it closes in, back-layer particles closer than dx/2 to
another are dropped, so corners have neither gaps nor overlaps.
"""
from __future__ import annotations

import numpy as np


def offset_polyline(points, d: float) -> np.ndarray:
    """The polyline moved a distance d to the right of travel (away from the fluid).

    Each segment's line is shifted along its right normal; inner vertices are the
    intersections of neighbouring shifted lines.
    """
    pts = np.asarray(points, dtype=np.float64)
    seg = np.diff(pts, axis=0)
    t = seg / np.hypot(seg[:, 0], seg[:, 1])[:, None]
    nrm = np.stack([t[:, 1], -t[:, 0]], axis=1)
    out = pts.copy()
    out[0] = pts[0] + d * nrm[0]
    out[-1] = pts[-1] + d * nrm[-1]
    for k in range(1, len(pts) - 1):
        n1, n2 = nrm[k - 1], nrm[k]
        # point p with p.n1 = v.n1 + d and p.n2 = v.n2 + d
        a = np.array([n1, n2])
        rhs = np.array([pts[k] @ n1 + d, pts[k] @ n2 + d])
        if abs(np.linalg.det(a)) < 1e-12:
            out[k] = pts[k] + d * n1
        else:
            out[k] = np.linalg.solve(a, rhs)
    return out


SHARP_TURN_DEG = 25.0  # a vertex turning more than this is a corner; less is a smooth curve


def _turn_deg(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> float:
    u, v = b - a, c - b
    return abs(np.degrees(np.arctan2(u[0] * v[1] - u[1] * v[0], u @ v)))


def _simplify(pts: np.ndarray, min_len: float) -> np.ndarray:
    """Drop the smooth-curve vertices closer than ``min_len`` to the last kept one (sharp
    corners and the ends stay), so that offsetting a finely sampled curve by dx/2 cannot
    fold its short segments back."""
    kept = [pts[0]]
    for k in range(1, len(pts) - 1):
        sharp = _turn_deg(pts[k - 1], pts[k], pts[k + 1]) > SHARP_TURN_DEG
        if sharp or np.hypot(*(pts[k] - kept[-1])) >= min_len:
            kept.append(pts[k])
    if len(kept) > 1 and np.hypot(*(pts[-1] - kept[-1])) < min_len and \
            _turn_deg(pts[-3] if len(pts) > 2 else pts[0], pts[-2], pts[-1]) <= SHARP_TURN_DEG:
        kept[-1] = pts[-1]
    else:
        kept.append(pts[-1])
    return np.array(kept)


def _runs(pts: np.ndarray) -> list[np.ndarray]:
    """Split the polyline at its sharp corners into smooth runs (shared end vertices)."""
    seg = np.diff(pts, axis=0)
    ang = np.arctan2(seg[:, 1], seg[:, 0])
    runs, start = [], 0
    for k in range(1, len(seg)):
        turn = abs((ang[k] - ang[k - 1] + np.pi) % (2 * np.pi) - np.pi)
        if np.degrees(turn) > SHARP_TURN_DEG:
            runs.append(pts[start:k + 1])
            start = k
    runs.append(pts[start:])
    return runs


def _along(run: np.ndarray, s: np.ndarray):
    """Points at arc lengths ``s`` along ``run`` and the back normals (right of travel) there."""
    seg = np.diff(run, axis=0)
    length = np.hypot(seg[:, 0], seg[:, 1])
    cum = np.concatenate([[0.0], np.cumsum(length)])
    k = np.clip(np.searchsorted(cum, s, side="right") - 1, 0, len(seg) - 1)
    frac = (s - cum[k]) / length[k]
    pos = run[k] + frac[:, None] * seg[k]
    t = seg[k] / length[k][:, None]
    return pos, np.column_stack([t[:, 1], -t[:, 0]])


def _thin(points: np.ndarray, keep_first: int, min_dist: float) -> np.ndarray:
    """Drop points (after the first ``keep_first``, which are all kept) closer than
    ``min_dist`` to an earlier kept one; a spatial hash keeps it O(n)."""
    cell = min_dist
    grid: dict[tuple[int, int], list[int]] = {}
    kept = []
    for i, (x, y) in enumerate(points):
        cx, cy = int(np.floor(x / cell)), int(np.floor(y / cell))
        if i >= keep_first:
            close = any(np.hypot(*(points[j] - (x, y))) < min_dist
                        for ox in (-1, 0, 1) for oy in (-1, 0, 1) for j in grid.get((cx + ox, cy + oy), ()))
            if close:
                continue
        grid.setdefault((cx, cy), []).append(i)
        kept.append(i)
    return points[kept]


def _on_runs(pts: np.ndarray, dx: float) -> np.ndarray:
    """Points at arc lengths 0, dx, 2 dx, ... along each smooth run of ``pts``, counted from a
    corner (on a straight face the fluid's lattice goes on): from its start, except the first
    of several runs, counted back from its end; the polyline's ends where they lie more than
    dx/2 beyond the nearest point."""
    out = []
    runs = _runs(pts)
    for r, run in enumerate(runs):
        length = float(np.sum(np.hypot(*np.diff(run, axis=0).T)))
        s = np.arange(int(length / dx + 1e-9) + 1) * dx
        out.append(_along(run, length - s[::-1] if r == 0 and len(runs) > 1 else s)[0])
    for end, near in ((pts[0], out[0][0]), (pts[-1], out[-1][-1])):
        if np.hypot(*(end - near)) > 0.5 * dx:
            out.append(end[None, :])
    return np.concatenate(out)


def wall_layers(points, dx: float, surface: bool = True, layers: int | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Return x, y of the wall particles for the polyline ``points`` [(x0, y0), ...].

    With ``surface`` (the default) the polyline is the wall surface the fluid touches: the
    front layer is put dx/2 behind it, so a fluid particle a dx/2 from the surface is a dx
    from the first wall particle, as on the fluid lattice. Particles are spaced by arc
    length along each smooth run (curves such as an ogee crest), so short segments do not
    crowd them.

    ``layers`` None: the paper's staggered double layer (module docstring). ``layers`` = L:
    L layers at dx/2, 3 dx/2, ... behind the surface, each at spacing dx along its own
    offset line (the fluid's lattice continued into the wall where the faces are straight;
    its corners mitred, so a nook's corner square is filled ring by ring): what mDBC needs,
    wall particles over the whole kernel support of the fluid next to the wall (English et
    al. 2022: L >= 2h / dx).
    """
    pts = np.asarray(points, dtype=np.float64)
    if pts.ndim != 2 or pts.shape[0] < 2:
        raise ValueError("wall polyline needs at least two points")
    pts = _simplify(pts, 0.5 * dx)
    if layers is not None:
        if layers < 1:
            raise ValueError(f"layers = {layers}: allowed >= 1")
        base = 0.5 * dx if surface else 0.0
        allp = _thin(np.concatenate([_on_runs(offset_polyline(pts, base + k * dx), dx) for k in range(layers)]),
                     0, 0.45 * dx)
        return allp[:, 0].copy(), allp[:, 1].copy()
    if surface:
        pts = offset_polyline(pts, 0.5 * dx)
    runs = _runs(pts)
    front, back, ends = [], [], []
    for r, run in enumerate(runs):
        length = float(np.sum(np.hypot(*np.diff(run, axis=0).T)))
        n = max(1, int(round(length / dx)))
        s = np.arange(n + (1 if r == len(runs) - 1 else 0)) * (length / n)
        pos, _ = _along(run, np.minimum(s, length))
        front.append(pos)
        bpos, bn = _along(run, (np.arange(n) + 0.5) * (length / n))
        back.append(bpos + 0.5 * dx * bn)
        ends.append((_along(run, np.array([0.0]))[1][0], _along(run, np.array([length]))[1][0]))
    # corner fills for the back layer where it opens out (the next run turns towards the fluid)
    for r in range(1, len(runs)):
        n1, n2 = ends[r - 1][1], ends[r][0]
        t1 = np.array([-n1[1], n1[0]])
        if np.dot(t1, n2) > 1e-12 and np.dot(n1, n2) > -0.5:  # opens, by less than 120 deg
            bis = (n1 + n2) / np.linalg.norm(n1 + n2)
            half_angle = 0.5 * np.arccos(np.clip(np.dot(n1, n2), -1.0, 1.0))
            back.append((runs[r][0] + 0.5 * dx / np.cos(half_angle) * bis)[None, :])
    fx = np.concatenate(front)
    allp = _thin(np.concatenate([fx, np.concatenate(back)]), 0, 0.45 * dx)
    return allp[:, 0].copy(), allp[:, 1].copy()


def ghost_offsets(x, y, surfaces, chunk: int = 4096) -> tuple[np.ndarray, np.ndarray]:
    """The offset from each wall particle (x, y) to its ghost point, the particle mirrored
    through the nearest point s of the wall ``surfaces`` (polylines the fluid touches, as
    given to :func:`wall_layers`): x_g - x_b = 2 (s - x_b) (mDBC, English et al. 2022,
    Comput. Part. Mech. 9:1-15).

    Along a face s is the foot of the normal, so the ghost lies as far into the fluid as the
    particle lies behind the face; behind a convex corner (a step's edge) the nearest point is
    the corner itself and the ghost is mirrored through it, along the bisector; in a concave
    nook (tread meets riser) each particle takes its nearer face, whose mirror stays in the
    fluid's wedge. Ties go to the surface and segment listed first."""
    px = np.asarray(x, float)
    py = np.asarray(y, float)
    segs = [np.asarray(s, float) for s in surfaces]
    a = np.concatenate([s[:-1] for s in segs])
    ab = np.concatenate([np.diff(s, axis=0) for s in segs])
    ab2 = np.maximum(np.einsum("ij,ij->i", ab, ab), 1e-300)
    ox = np.empty(px.size)
    oy = np.empty(px.size)
    for lo in range(0, px.size, chunk):
        hi = min(lo + chunk, px.size)
        rx = px[lo:hi, None] - a[None, :, 0]
        ry = py[lo:hi, None] - a[None, :, 1]
        t = np.clip((rx * ab[None, :, 0] + ry * ab[None, :, 1]) / ab2[None, :], 0.0, 1.0)
        sx = a[None, :, 0] + t * ab[None, :, 0]
        sy = a[None, :, 1] + t * ab[None, :, 1]
        k = np.argmin((sx - px[lo:hi, None]) ** 2 + (sy - py[lo:hi, None]) ** 2, axis=1)
        rows = np.arange(hi - lo)
        ox[lo:hi] = 2.0 * (sx[rows, k] - px[lo:hi])
        oy[lo:hi] = 2.0 * (sy[rows, k] - py[lo:hi])
    return ox, oy


def wall_ghosts(x, y, is_wall, surfaces) -> tuple[np.ndarray, np.ndarray]:
    """:func:`ghost_offsets` of the particles where ``is_wall``, zeros elsewhere: the
    ``ghost`` argument of :meth:`sphillway.core.state.Particles.create`."""
    is_wall = np.asarray(is_wall, bool)
    gdx, gdy = np.zeros(is_wall.size), np.zeros(is_wall.size)
    if is_wall.any():
        gdx[is_wall], gdy[is_wall] = ghost_offsets(np.asarray(x)[is_wall], np.asarray(y)[is_wall], surfaces)
    return gdx, gdy
