"""Presets every user can run by name: ``PRESETS[name](dx=..., t_end=...)``."""
from __future__ import annotations

import difflib

from . import channel, dahua, dam_break, hydrostatic_tank, meireles_matos
from .case import Box, Case, CaseError
from .params import unknown_key

PRESETS = {
    "channel": channel.build,
    "dam-break": dam_break.build,
    "hydrostatic-tank": hydrostatic_tank.build,
    "meireles-matos": meireles_matos.build,
    **dahua.BUILDERS,
}

#: artificial viscosity of each preset's validated scheme (Scheme.standard)
PRESET_ALPHA = {"channel": channel.ALPHA, "dam-break": dam_break.ALPHA, "hydrostatic-tank": hydrostatic_tank.ALPHA,
                "meireles-matos": meireles_matos.ALPHA, **{k: dahua.ALPHA for k in dahua.BUILDERS}}

#: the parameters (meaning, unit, default, range) each preset accepts
PRESET_PARAMETERS = {"channel": channel.PARAMETERS, "dam-break": dam_break.PARAMETERS, "hydrostatic-tank": hydrostatic_tank.PARAMETERS,
                     "meireles-matos": meireles_matos.PARAMETERS,
                     **{f"dahua-{n}": dahua.PARAMETERS for n in dahua.STEPS}, "dahua": dahua.CUSTOM_PARAMETERS}

#: the coarsest dx (m) each preset accepts: 10 particles across the column/depth, 2 per step height
COARSEST_DX = {"channel": 0.025, "dam-break": 0.1, "hydrostatic-tank": 0.05, "meireles-matos": meireles_matos.STEP_HEIGHT / 2,
               **{f"dahua-{n}": riser / 2 for n, (_, riser) in dahua.STEPS.items()},
               "dahua": dahua.DROP / 45 / 2}  # at the default 45 steps: the riser is 3.72 m / steps

DESCRIPTIONS = {
    "channel": "open channel fed by an inlet buffer, flat or sloped bed, free overfall (tests the inlet)",
    "dam-break": "1 m x 2 m water column collapsing in a 4 m wide tank (Koshizuka & Oka 1996)",
    "hydrostatic-tank": "still water 0.5 m deep in a 1 m wide tank (p = rho g (H - y))",
    "meireles-matos": "stepped spillway, 10 steps 0.05 x 0.10 m, push-paddle or inlet inflow (Gu et al. 2017 §4)",
    "dahua-62": "Dahua 1:10 model, WES ogee, 62 steps 9 x 6 cm, q = 0.181 m^2/s (Gu et al. 2017 §5)",
    "dahua-45": "Dahua 1:10 model, WES ogee, 45 steps 12.4 x 8.28 cm, q = 0.181 m^2/s",
    "dahua-31": "Dahua 1:10 model, WES ogee, 31 steps 18 x 12 cm, q = 0.181 m^2/s",
    "dahua": "Dahua 1:10 model with any number of steps (steps) and chute angle (chute_angle), for sweeps",
}


def build_preset(name: str, **kwargs) -> Case:
    """Build preset ``name``; an unknown name or key is rejected with the nearest valid one
    (the builder checks the values)."""
    if not isinstance(name, str):
        raise CaseError(f"case = {name!r}: must be the name of a preset, one of {', '.join(sorted(PRESETS))}")
    if name not in PRESETS:
        near = difflib.get_close_matches(name, PRESETS, n=1)
        hint = f" (did you mean {near[0]!r}?)" if near else ""
        raise CaseError(f"case = {name!r} is not a preset{hint}; allowed: {', '.join(sorted(PRESETS))}")
    options = {k: v for k, v in kwargs.items() if v is not None and k != "scheme"}
    known = [p.name for p in PRESET_PARAMETERS[name]]
    for key in options:
        if key not in known:
            raise unknown_key(key, known, name)
    case = PRESETS[name](**options, scheme=kwargs.get("scheme"))
    case.spec = {"preset": name, "options": options, "scheme": case.scheme.describe()}
    return case


def rebuild(spec: dict) -> Case:
    """The case a spec (``Case.spec``) describes: a preset with its options and scheme."""
    from ..scheme import Scheme
    return build_preset(spec["preset"], scheme=Scheme.from_dict(spec["scheme"]), **spec["options"])


__all__ = ["rebuild", "COARSEST_DX", "PRESETS", "PRESET_PARAMETERS", "PRESET_ALPHA", "DESCRIPTIONS", "build_preset", "Case", "CaseError", "Box"]
from . import casefile  # noqa: E402  (after the registries it reads)
