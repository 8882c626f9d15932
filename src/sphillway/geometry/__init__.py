"""Geometry: wall polylines filled with boundary particles, and fluid regions."""
from .fill import fill_rectangle, hydrostatic_density
from .walls import wall_layers

__all__ = ["wall_layers", "fill_rectangle", "hydrostatic_density"]
