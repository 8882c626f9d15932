"""Presets every user can run by name: ``PRESETS[name](dx=..., t_end=...)``."""
from __future__ import annotations

import difflib

from . import dam_break, hydrostatic_tank
from .case import Box, Case, CaseError

PRESETS = {
    "dam-break": dam_break.build,
    "hydrostatic-tank": hydrostatic_tank.build,
}

#: artificial viscosity of each preset's validated scheme (Scheme.validated)
PRESET_ALPHA = {"dam-break": dam_break.ALPHA, "hydrostatic-tank": hydrostatic_tank.ALPHA}

DESCRIPTIONS = {
    "dam-break": "1 m x 2 m water column collapsing in a 4 m wide tank (Koshizuka & Oka 1996)",
    "hydrostatic-tank": "still water 0.5 m deep in a 1 m wide tank (p = rho g (H - y))",
}


def build_preset(name: str, **kwargs) -> Case:
    """Build preset ``name``; an unknown name is rejected with the nearest valid one."""
    if name not in PRESETS:
        near = difflib.get_close_matches(name, PRESETS, n=1)
        hint = f" (did you mean {near[0]!r}?)" if near else ""
        raise CaseError(f"case = {name!r} is not a preset{hint}; allowed: {', '.join(sorted(PRESETS))}")
    options = {k: v for k, v in kwargs.items() if v is not None and k != "scheme"}
    case = PRESETS[name](**{k: v for k, v in kwargs.items() if v is not None})
    case.spec = {"preset": name, "options": options, "scheme": case.scheme.describe()}
    return case


def rebuild(spec: dict) -> Case:
    """The case a spec (``Case.spec``) describes: a preset with its options and scheme."""
    from ..scheme import Scheme
    return build_preset(spec["preset"], scheme=Scheme.from_dict(spec["scheme"]), **spec["options"])


__all__ = ["rebuild", "PRESETS", "PRESET_ALPHA", "DESCRIPTIONS", "build_preset", "Case", "CaseError", "Box"]
