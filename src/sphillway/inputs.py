"""Input keys: meaning, unit, default and allowed range of a value a user gives (a case,
scheme or run key), checked before anything is built — the one mechanism every input goes
through (the command line, case files, sweep files, the Python API). An unknown key is
rejected with the nearest valid name. The lowest layer: it imports nothing of sphillway."""
from __future__ import annotations

import difflib
import math
from dataclasses import dataclass


class CaseError(ValueError):
    """Bad input; raised before any compute starts."""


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
