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

    def check(self, value) -> None:
        if value is None:
            return
        if isinstance(self.default, bool) or isinstance(value, bool):
            if not isinstance(value, bool):
                raise CaseError(f"{self.name} = {value!r}: must be true or false")
            return
        if isinstance(self.default, str):
            if not isinstance(value, str):
                raise CaseError(f"{self.name} = {value!r}: must be a string")
            return
        if not isinstance(value, (int, float)) or not math.isfinite(value):
            raise CaseError(f"{self.name} = {value!r}: must be a number ({self.unit})")
        if not self.lo <= value <= self.hi:
            unit = "" if self.unit == "-" else f" {self.unit}"
            raise CaseError(f"{self.name} = {value}{unit}: allowed range {self.lo:g} to {self.hi:g}{unit}")

    def allowed(self) -> str:
        if self.allowed_text:
            return self.allowed_text
        if isinstance(self.default, bool):
            return "true or false"
        return f"{self.lo:g} to {self.hi:g}"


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
