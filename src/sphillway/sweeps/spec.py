"""A sweep file: a base case and the keys to vary, as a grid or an explicit list.

::

    [sweep]
    base = "dahua-45"               # a preset name or a TOML case file
    rank_by = "efficiency_chute_end"
    steady_stop = true              # stop each run once its hydrograph has settled
    steady_tolerance = 0.05
    steady_window = 3.0             # s
    checkpoint_every = 60.0         # wall s

    [base_options]                  # keys of the base case every run gets
    dx = 0.03
    t_end = 20.0

    [vary]                          # a grid: every combination of these lists
    preset = ["dahua-31", "dahua-45", "dahua-62"]
    # boundary = ["dbc", "mdbc"]    # [scheme] keys vary too (delta, boundary, alpha, ...)

    # or an explicit list instead of (or besides) the grid:
    # [[variants]]
    # q = 0.15

Every variant is built (so validated) before any run starts: an unknown key or a value out
of range names the variant, the key and its allowed range.
"""
from __future__ import annotations

import itertools
import re
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

from ..cases import PRESET_SCHEME, CaseError, PRESETS, build_preset
from ..cases.casefile import SCHEME_KEYS, load_case_file, scheme_from_values
from ..cases.params import CHECKPOINT_EVERY, STEADY_TOLERANCE, STEADY_WINDOW, Param, check_params, unknown_key
from ..io.run_folder import case_digest

RANKINGS = {
    "efficiency_chute_end": "highest energy dissipation efficiency at the end of the chute",
    "efficiency_toe": "highest energy dissipation efficiency at the toe (including the jump)",
    "min_vertical_pressure_pa": "highest (least negative) minimum pressure on the vertical step faces",
}
SWEEP_PARAMETERS = [
    Param("base", "", "-", "the base case: a preset name or a TOML case file", allowed_text="a preset or a case file"),
    Param("rank_by", "efficiency_chute_end", "-", "the criterion the variants are ranked by",
          choices=tuple(RANKINGS)),
    Param("steady_stop", True, "-", "stop each run once its discharge hydrograph has settled"),
    STEADY_TOLERANCE,
    STEADY_WINDOW,
    Param(CHECKPOINT_EVERY.name, 60.0, CHECKPOINT_EVERY.unit, CHECKPOINT_EVERY.meaning, CHECKPOINT_EVERY.lo,
          CHECKPOINT_EVERY.hi),
]
SWEEP_KEYS = tuple(p.name for p in SWEEP_PARAMETERS)
SECTIONS = {"sweep": dict, "base_options": dict, "vary": dict, "variants": list}


@dataclass
class Variant:
    name: str            # folder name under the sweep's output directory
    options: dict        # the varied keys and their values
    spec: dict           # the case spec (how a worker rebuilds the case)


@dataclass
class SweepSpec:
    base: str
    base_options: dict = field(default_factory=dict)
    grid: dict = field(default_factory=dict)
    listed: list = field(default_factory=list)
    rank_by: str = "efficiency_chute_end"
    steady_stop: bool = True
    steady_tolerance: float = 0.05
    steady_window: float = 3.0
    checkpoint_every: float = 60.0
    source: Path | None = None

    @classmethod
    def load(cls, path) -> "SweepSpec":
        path = Path(path)
        try:
            data = tomllib.loads(path.read_text(encoding="utf-8-sig"))
        except (OSError, UnicodeDecodeError, tomllib.TOMLDecodeError) as e:
            raise CaseError(f"{path}: cannot read the sweep file: {e}") from None
        for section, table in data.items():
            if section not in SECTIONS:
                raise unknown_key(section, list(SECTIONS), f"{path} (sections)")
            if not isinstance(table, SECTIONS[section]) or (section == "variants"
                                                            and not all(isinstance(v, dict) for v in table)):
                form = "[[variants]] tables" if section == "variants" else f"a [{section}] table"
                raise CaseError(f"{path}: {section} must be {form}")
        sweep = data.get("sweep", {})
        check_params(SWEEP_PARAMETERS, sweep, f"{path} [sweep]")
        if "base" not in sweep:
            raise CaseError(f"{path}: [sweep] needs base = a preset ({', '.join(sorted(PRESETS))}) or a case file")
        for key, values in data.get("vary", {}).items():
            if not isinstance(values, list) or not values:
                raise CaseError(f"{path} [vary] {key} = {values!r}: must be a non-empty list of values")
        if not data.get("vary") and not data.get("variants"):
            raise CaseError(f"{path}: nothing to vary: give [vary] lists (a grid) or [[variants]] tables "
                            f"(to run the base alone, use sphillway run)")
        return cls(base=sweep["base"], base_options=data.get("base_options", {}), grid=data.get("vary", {}),
                   listed=data.get("variants", []), source=path,
                   **{k: sweep[k] for k in SWEEP_KEYS[1:] if k in sweep})

    def _base_path(self) -> Path | None:
        if self.base in PRESETS:
            return None
        p = Path(self.base)
        if not p.is_absolute() and self.source is not None:
            p = self.source.parent / p
        if not p.is_file():
            raise CaseError(f"[sweep] base = {self.base!r}: neither a preset ({', '.join(sorted(PRESETS))}) "
                            f"nor a case file")
        return p

    def combinations(self) -> list[dict]:
        keys = list(self.grid)
        grid = [dict(zip(keys, values)) for values in itertools.product(*self.grid.values())] if keys else []
        return grid + [dict(v) for v in self.listed]

    def variants(self) -> list[Variant]:
        """Every variant, built and validated (raises CaseError naming the variant)."""
        base_file = self._base_path()
        out = []
        for i, options in enumerate(self.combinations()):
            label = "_".join(f"{k}-{v}" for k, v in options.items()) or "base"
            name = f"{i:03d}_" + re.sub(r"[^A-Za-z0-9.+-]+", "-", label)
            values = dict(self.base_options | options)
            scheme_values = {k: values.pop(k) for k in list(values) if k in SCHEME_KEYS}
            try:
                if base_file is not None:
                    if "preset" in values:
                        raise CaseError("preset can be varied only when the base is a preset")
                    case = load_case_file(base_file, scheme_values, **values)
                else:
                    preset = values.pop("preset", self.base)
                    scheme = scheme_from_values(scheme_values, PRESET_SCHEME[preset]) if scheme_values and \
                        preset in PRESET_SCHEME else None
                    case = build_preset(preset, scheme=scheme, **values)
            except (CaseError, ValueError) as e:
                raise CaseError(f"variant {name} ({label}): {e}") from None
            out.append(Variant(name, options, case.spec))
        seen = {}
        for v in out:  # numbers compared as numbers: c0 = 50 and c0 = 50.0 are one case
            twin = seen.setdefault(case_digest(_as_floats(v.spec)), v)
            if twin is not v:
                raise CaseError(f"variants {twin.name} and {v.name} are the same case: remove one (a sweep runs "
                                f"each case once)")
        return out

    def steady_settings(self) -> dict | None:
        return {"tolerance": self.steady_tolerance, "window": self.steady_window} if self.steady_stop else None


def _as_floats(obj):
    """``obj`` with every int (not bool) a float, in its lists and dicts: the form in which two
    specs that differ only in how a number was written compare equal."""
    if isinstance(obj, dict):
        return {k: _as_floats(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_as_floats(v) for v in obj]
    return float(obj) if isinstance(obj, int) and not isinstance(obj, bool) else obj


EXAMPLES = {
    "dahua": '''# sphillway sweep: the three Dahua step geometries of Gu et al. (2017) §5
# (62 steps 9 x 6 cm, 45 steps 12.4 x 8.28 cm, 31 steps 18 x 12 cm; q = 0.181 m^2/s, 1:10 model)
# Run with: sphillway sweep sweep.toml --out runs/sweep

[sweep]
base = "dahua-45"                  # a preset (sphillway cases) or a TOML case file (sphillway new)
rank_by = "efficiency_chute_end"   # efficiency_chute_end | efficiency_toe | min_vertical_pressure_pa
steady_stop = true                 # stop each run once its discharge hydrograph has settled
steady_tolerance = 0.05            # 1 s block means within 5 % ...
steady_window = 3.0                # ... for 3 s of simulated time
checkpoint_every = 60.0            # wall seconds between checkpoints of each run

[base_options]                     # every run gets these keys of the base case
dx = 0.03                          # m; the coarsest dx with two particles per 6 cm riser
t_end = 20.0                       # s; the paper's, unless the steady stop ends a run sooner

[vary]                             # a grid: every combination of these lists
preset = ["dahua-31", "dahua-45", "dahua-62"]

# An explicit list instead of (or besides) the grid, one table a variant:
# [[variants]]
# preset = "dahua-45"
# q = 0.15
#
# To search for the best step size, the preset "dahua" takes any step count and chute angle
# over the same 3.72 m drop (riser = 3.72 m / steps; dx must give two particles a riser):
# [vary]
# preset = ["dahua"]
# steps = [25, 31, 38, 45]
# chute_angle = [30.0, 33.69]
''',
}
