"""Case parameters: meaning, unit, default and allowed range of every key a preset (and a
case file) accepts. Values are checked before anything is built; an unknown key is
rejected with the nearest valid name."""
from __future__ import annotations

import difflib
import math
from dataclasses import dataclass

from .case import CaseError


@dataclass(frozen=True)
class Param:
    name: str
    default: object
    unit: str
    meaning: str
    lo: float = -math.inf
    hi: float = math.inf
    allowed_text: str = ""
    choices: tuple = ()  # the allowed values of a string key
    integer: bool = False  # a count: 30.5 is refused, not truncated

    def check(self, value) -> None:
        """Raise CaseError naming the key unless ``value`` has the key's type (true/false,
        a string among the choices, a whole number, a finite number) and lies in its range."""
        if value is None:
            return
        if isinstance(self.default, bool):
            if not isinstance(value, bool):
                raise CaseError(f"{self.name} = {value!r}: must be true or false")
            return
        if isinstance(self.default, str) or self.choices:
            if not isinstance(value, str):
                raise CaseError(f"{self.name} = {value!r}: must be a string ({self.allowed()})")
            if self.choices and value not in self.choices:
                raise CaseError(f"{self.name} = {value!r}: allowed {self.allowed()}")
            return
        unit = "" if self.unit in ("-", "steps") else f" {self.unit}"
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
            kind = "a whole number" if self.integer else "a finite number"
            raise CaseError(f"{self.name} = {_shown(value)}: must be {kind} ({self.allowed()}{unit})")
        if self.integer and not isinstance(value, int):
            raise CaseError(f"{self.name} = {value!r}: must be a whole number ({self.allowed()}{unit})")
        if not self.lo <= value <= self.hi:
            raise CaseError(f"{self.name} = {value}{unit}: allowed range {self.lo:g} to {self.hi:g}{unit}")

    def allowed(self) -> str:
        if self.allowed_text:
            return self.allowed_text
        if self.choices:
            return " or ".join(repr(c) for c in self.choices)
        if isinstance(self.default, bool):
            return "true or false"
        return f"{self.lo:g} to {self.hi:g}"


def _shown(value) -> str:
    """A value as the user wrote it in TOML (true, not True)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    return repr(value)


def unknown_key(key: str, known, where: str) -> CaseError:
    near = difflib.get_close_matches(key, list(known), n=1, cutoff=0.5)
    hint = f" (did you mean {near[0]!r}?)" if near else ""
    return CaseError(f"unknown key {key!r} in {where}{hint}; valid keys: {', '.join(known)}")


def check_params(params: list[Param], values: dict, where: str) -> None:
    """Reject unknown keys and out-of-range values."""
    by_name = {p.name: p for p in params}
    for key, value in values.items():
        if key not in by_name:
            raise unknown_key(key, by_name, where)
        by_name[key].check(value)


def common(dx: float, t_end: float) -> list[Param]:
    """dx, t_end and c0, with a preset's defaults (their ranges are checked by the case,
    which knows its smallest feature)."""
    return [
        Param("dx", dx, "m", "particle spacing", allowed_text="> 0, fine enough for the case"),
        Param("t_end", t_end, "s", "end time of the run", allowed_text="> 0"),
        Param("c0", None, "m/s", "numerical sound speed; default 10 x the largest expected speed", 1.0, 1e4),
    ]


def check_inflow(inflow: str, hydrograph: str) -> None:
    """A hydrograph feeds an inlet: with the paddle it would be silently ignored."""
    if hydrograph and inflow != "inlet":
        raise CaseError(f"hydrograph = {hydrograph!r} feeds an inlet, but inflow = {inflow!r}: give inflow = "
                        f"\"inlet\" (--inflow inlet) with it")


def inflow_params(approach_length: float, approach_depth: float, depth_hi: float) -> list[Param]:
    """The keys of a spillway's inflow: the paper's paddle or the inlet (DESIGN §7)."""
    return [
        Param("inflow", "paddle", "-", "how q enters: the paper's push-paddle or an inlet buffer upstream "
              "of the crest (about 1/10 of the particles)", choices=("paddle", "inlet")),
        Param("approach_length", approach_length, "m", "inlet: length of the approach channel from the inlet "
              "line to the weir face", 0.1, 10.0),
        Param("approach_depth", approach_depth, "m", "inlet: depth of the approach channel floor below the "
              "crest", 0.02, depth_hi),
        Param("inlet_ramp", 0.5, "s", "inlet: time over which q ramps up from 0", 0.0, 5.0),
        Param("hydrograph", "", "-", "inlet: CSV of time (s), q (m^2/s) to feed instead of a constant q "
              "(empty: the constant q)", allowed_text="a CSV path or empty"),
        Param("inlet_columns", 4, "-", "inlet: buffer columns behind the line (width >= the kernel support 2h "
              "= 2.6 dx)", 3, 12, integer=True),
        Param("inlet_density", "hydrostatic", "-", "inlet: buffer density, hydrostatic from the level or "
              "first-order MLS extrapolation from the fluid", choices=("hydrostatic", "mls")),
        Param("inlet_profile", "fluid", "-", "inlet: the buffer rows' speeds, in the shape of the fluid's "
              "velocity profile near the line (scaled to q) or uniform", choices=("fluid", "uniform")),
        Param("level_tau", 0.05, "s", "inlet: time constant of the free-surface level and profile filters",
              0.0, 2.0),
    ]


# How a run is driven (command line and sweep files): one definition of each bound.
CHECKPOINT_EVERY = Param("checkpoint_every", 120.0, "s", "wall seconds between checkpoints", 0.1, 86400.0)
STEADY_TOLERANCE = Param("steady_tolerance", 0.05, "-", "steady stop: relative spread of the 1 s block means "
                         "of the discharge", 0.001, 0.5)
STEADY_WINDOW = Param("steady_window", 3.0, "s", "steady stop: simulated seconds of steady flow before "
                      "stopping (two 1 s blocks at least)", 2.0, 1000.0)
