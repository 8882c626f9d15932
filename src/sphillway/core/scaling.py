"""Froude similarity between a model and its prototype (same fluid, same g).

With the length ratio lambda = L_prototype / L_model, Froude similarity
(U / sqrt(g L) equal in both) gives the ratios (Chanson 2004, The Hydraulics of Open
Channel Flow, ch. 14):

=====================  ==============
quantity               prototype/model
=====================  ==============
length, depth, head    lambda
velocity               lambda^0.5
time                   lambda^0.5
unit discharge q       lambda^1.5
discharge Q            lambda^2.5
pressure (Pa)          lambda
pressure head (m)      lambda
energy efficiency      1
=====================  ==============

Gu et al. (2017): the Dahua laboratory model is 1:40 of the dam, the numerical model 1:10.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from .inputs import Param

#: the Froude length ratio prototype/model a case is drawn at or a report is read at: 1 (the
#: model) to 1000 (a 1:1000 model of a dam a kilometre high would be 1 m)
SCALE = Param("scale", 1.0, "-", "model scale 1:scale (Froude): the keys here are prototype values, the run is "
              "at model scale", 1.0, 1000.0)

EXPONENTS = {"length": 1.0, "velocity": 0.5, "time": 0.5, "unit_discharge": 1.5, "discharge": 2.5,
             "pressure": 1.0, "pressure_head": 1.0, "dimensionless": 0.0}

UNITS = {"length": "m", "velocity": "m/s", "time": "s", "unit_discharge": "m^2/s", "discharge": "m^3/s",
         "pressure": "Pa", "pressure_head": "m", "dimensionless": "-"}


@dataclass(frozen=True)
class FroudeScale:
    """lambda = prototype length / model length (> 0); 1 reads results in model units."""

    ratio: float = 1.0

    def __post_init__(self):
        if isinstance(self.ratio, bool) or not isinstance(self.ratio, (int, float)) or not 0 < self.ratio < math.inf:
            raise ValueError(f"scale = {self.ratio}: the length ratio prototype/model must be a finite number > 0 "
                             f"(e.g. 10 for 1:10)")

    def factor(self, quantity: str) -> float:
        """prototype value / model value for ``quantity`` (a key of ``EXPONENTS``)."""
        if quantity not in EXPONENTS:
            raise ValueError(f"quantity = {quantity!r}: allowed {', '.join(EXPONENTS)}")
        return self.ratio ** EXPONENTS[quantity]

    def to_prototype(self, value, quantity: str):
        return value * self.factor(quantity)

    def to_model(self, value, quantity: str):
        return value / self.factor(quantity)

    @property
    def label(self) -> str:
        return "model" if self.ratio == 1.0 else f"prototype (1:{self.ratio:g})"
