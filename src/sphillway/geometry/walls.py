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


def wall_layers(points, dx: float, surface: bool = True) -> tuple[np.ndarray, np.ndarray]:
    """Return x, y of the wall particles for the polyline ``points`` [(x0, y0), ...].

    With ``surface`` (the default) the polyline is the wall surface the fluid touches: the
    front layer is put dx/2 behind it, so a fluid particle a dx/2 from the surface is a dx
    from the first wall particle, as on the fluid lattice.
    """
    pts = np.asarray(points, dtype=np.float64)
    if pts.ndim != 2 or pts.shape[0] < 2:
        raise ValueError("wall polyline needs at least two points")
    if surface:
        pts = offset_polyline(pts, 0.5 * dx)
    front, back = [], []
    normals = []
    for k in range(len(pts) - 1):
        a, b = pts[k], pts[k + 1]
        seg = b - a
        length = float(np.hypot(*seg))
        if length <= 0.0:
            continue
        t = seg / length
        nrm_back = np.array([t[1], -t[0]])  # right of travel = away from the fluid
        normals.append(nrm_back)
        n = max(1, int(round(length / dx)))
        s = np.arange(n) / n
        last = k == len(pts) - 2
        if last:
            s = np.append(s, 1.0)
        front.append(a + np.outer(s, seg))
        sb = (np.arange(n) + 0.5) / n
        back.append(a + np.outer(sb, seg) + 0.5 * dx * nrm_back)
    # corner fills for the back layer
    for k in range(1, len(normals)):
        n1, n2 = normals[k - 1], normals[k]
        cross = n1[0] * n2[1] - n1[1] * n2[0]
        t1 = np.array([-n1[1], n1[0]])
        opens = np.dot(t1, n2) > 1e-12  # next segment turns towards the fluid: back layer opens
        if opens and abs(cross) > 1e-12:
            corner = pts[k]
            bis = n1 + n2
            bis /= np.linalg.norm(bis)
            back.append((corner + 0.5 * dx * np.sqrt(2.0) * bis)[None, :])
    fx = np.concatenate(front)
    bx = np.concatenate(back)
    keep = []
    for i, q in enumerate(bx):
        near_front = np.min(np.hypot(*(fx - q).T)) < 0.45 * dx
        near_back = any(np.hypot(*(bx[j] - q)) < 0.45 * dx for j in keep)
        if not (near_front or near_back):
            keep.append(i)
    allp = np.concatenate([fx, bx[keep]])
    return allp[:, 0].copy(), allp[:, 1].copy()
