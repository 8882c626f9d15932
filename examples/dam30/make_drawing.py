"""Draw the made-up dam of the README's own-spillway example as a DXF, in prototype metres.

A 30 m high stepped chute at 1V:0.75H (25 steps, 1.2 m risers, 0.9 m treads) under a WES
ogee crest designed for H_d = 3 m (USACE standard shape: the upstream quadrant as the two
circular arcs R1 = 0.5 H_d and R2 = 0.2 H_d, drawn as polyline arcs; downstream
x^1.85 = 2 H_d^0.85 y to the tangent with the chute slope), 6 m above a horizontal approach
floor 40 m long, and a 40 m horizontal tailwater floor. The profile is one polyline on layer
SPILLWAY_PROFILE; a frame and a title on other layers make it a drawing as an engineer
would send it (so the case names the layer).

    .venv/bin/python examples/dam30/make_drawing.py        # writes examples/dam30/dam30.dxf
"""
from __future__ import annotations

import math
from pathlib import Path

import ezdxf

HD = 3.0              # m, design head
CREST = 6.0           # m above the approach floor
STEPS, RISER, TREAD = 25, 1.2, 0.9
SLOPE = RISER / TREAD  # 1V:0.75H
APPROACH, TAIL = 40.0, 40.0


def bulge(p, q, c) -> float:
    """The DXF bulge tan(theta / 4) of the arc from p to q about the centre c."""
    a0 = math.atan2(p[1] - c[1], p[0] - c[0])
    a1 = math.atan2(q[1] - c[1], q[0] - c[0])
    theta = (a1 - a0 + math.pi) % (2 * math.pi) - math.pi  # signed, |theta| < pi
    return math.tan(theta / 4.0)


def profile() -> list[tuple[float, float, float]]:
    """(x, y, bulge of the segment that starts here), running downstream."""
    x_face, apex = 0.0, (0.282 * HD, CREST)
    r1, r2 = 0.5 * HD, 0.2 * HD
    c1 = (apex[0], apex[1] - r1)
    xt = apex[0] - 0.175 * HD                       # where R2 meets R1
    t = (xt, c1[1] + math.sqrt(r1 ** 2 - (xt - c1[0]) ** 2))
    c2 = (t[0] + (c1[0] - t[0]) * r2 / r1, t[1] + (c1[1] - t[1]) * r2 / r1)  # r2 from t towards c1: tangent there
    p2 = (x_face, c2[1] + math.sqrt(r2 ** 2 - (x_face - c2[0]) ** 2))  # R2 meets the vertical face
    pts = [(-APPROACH, 0.0, 0.0), (x_face, 0.0, 0.0), (p2[0], p2[1], bulge(p2, t, c2)),
           (t[0], t[1], bulge(t, apex, c1))]
    x_tan = (2.0 * SLOPE * HD ** 0.85 / 1.85) ** (1.0 / 0.85)
    for k in range(41):  # the downstream crest, apex to tangent
        x = x_tan * k / 40
        pts.append((apex[0] + x, apex[1] - x ** 1.85 / (2.0 * HD ** 0.85), 0.0))
    x, y = pts[-1][:2]
    for _ in range(STEPS):
        pts += [(x, y - RISER, 0.0), (x + TREAD, y - RISER, 0.0)]
        x, y = x + TREAD, y - RISER
    pts.append((x + TAIL, y, 0.0))
    return pts


def main() -> Path:
    doc = ezdxf.new("R2010")
    doc.header["$INSUNITS"] = 6  # metres
    for name, colour in (("SPILLWAY_PROFILE", 5), ("FRAME", 8), ("ANNOTATION", 7)):
        doc.layers.add(name, color=colour)
    msp = doc.modelspace()
    pts = profile()
    msp.add_lwpolyline([(x, y, 0.0, 0.0, b) for x, y, b in pts], format="xyseb",
                       dxfattribs={"layer": "SPILLWAY_PROFILE"})
    xs, ys = [p[0] for p in pts], [p[1] for p in pts]
    msp.add_lwpolyline([(min(xs) - 5, min(ys) - 5), (max(xs) + 5, min(ys) - 5), (max(xs) + 5, max(ys) + 10),
                        (min(xs) - 5, max(ys) + 10)], close=True, dxfattribs={"layer": "FRAME"})
    msp.add_text("Made-up dam: 30 m stepped chute 1V:0.75H, 1.2 m steps, WES ogee H_d = 3 m (prototype m)",
                 dxfattribs={"layer": "ANNOTATION", "height": 1.0, "insert": (min(xs), max(ys) + 5)})
    path = Path(__file__).with_name("dam30.dxf")
    doc.saveas(path)
    return path


if __name__ == "__main__":
    print(main())
