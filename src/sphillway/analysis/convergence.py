"""Grid convergence of a result over three particle spacings: the observed order, the
Richardson-extrapolated value and its uncertainty, by the procedure of Celik et al. (2008),
"Procedure for estimation and reporting of uncertainty due to discretization in CFD
applications", J. Fluids Eng. 130(7):078001 (any refinement ratios).

With spacings h1 < h2 < h3 and results f1, f2, f3 (1 = finest), r21 = h2/h1, r32 = h3/h2,
e21 = f2 - f1, e32 = f3 - f2 and s = sign(e32 / e21), the observed order p solves

    p = | ln|e32 / e21| + ln((r21^p - s) / (r32^p - s)) | / ln r21

(fixed-point iteration); then f_ext = (r21^p f1 - f2) / (r21^p - 1), the approximate relative
error e_a = |(f1 - f2) / f1| and the fine-grid convergence index GCI = 1.25 e_a / (r21^p - 1)
(a 95 % band on f1). Oscillatory convergence (s < 0) is reported as such: the order then
bounds nothing and the extrapolation is not made.
"""
from __future__ import annotations

import math


def observed_order(h, f, iterations: int = 200) -> dict:
    """The three-grid study of the module docstring for spacings ``h`` and results ``f``
    (any order; sorted finest first)."""
    if len(h) != 3 or len(f) != 3:
        raise ValueError("three spacings and three results are needed")
    (h1, f1), (h2, f2), (h3, f3) = sorted(zip(h, f))
    if not (h1 < h2 < h3):
        raise ValueError(f"spacings must differ: {h}")
    r21, r32 = h2 / h1, h3 / h2
    e21, e32 = f2 - f1, f3 - f2
    out = {"h": [h1, h2, h3], "f": [f1, f2, f3], "r21": r21, "r32": r32,
           "source": "Celik et al. (2008) J. Fluids Eng. 130:078001"}
    if e21 == 0.0 or e32 == 0.0:
        return out | {"converged": "exactly (two equal results)", "p": None, "f_extrapolated": f1, "gci_fine": 0.0}
    s = math.copysign(1.0, e32 / e21)
    if s < 0:
        return out | {"converged": "oscillatory", "p": None, "f_extrapolated": None, "gci_fine": None}
    p = abs(math.log(abs(e32 / e21))) / math.log(r21)
    for _ in range(iterations):
        q = math.log((r21 ** p - s) / (r32 ** p - s))
        p_new = abs(math.log(abs(e32 / e21)) + q) / math.log(r21)
        if abs(p_new - p) < 1e-12:
            break
        p = p_new
    rp = r21 ** p
    f_ext = (rp * f1 - f2) / (rp - 1.0)
    e_a = abs((f1 - f2) / f1) if f1 else math.inf
    gci = 1.25 * e_a / (rp - 1.0)
    return out | {"converged": "monotonic", "p": p, "f_extrapolated": f_ext, "relative_error_fine": e_a,
                  "gci_fine": gci, "band": (f1 * (1 - gci), f1 * (1 + gci))}
