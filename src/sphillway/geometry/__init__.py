"""Geometry: wall polylines filled with boundary particles, structure profiles, fluid regions."""
from .fill import fill_rectangle, hydrostatic_density
from .profiles import broad_crested_weir, fill_above, join, stepped_chute, wes_ogee
from .walls import ghost_offsets, wall_ghosts, wall_layers

__all__ = ["wall_layers", "wall_ghosts", "ghost_offsets", "fill_rectangle", "hydrostatic_density", "broad_crested_weir",
           "stepped_chute", "wes_ogee", "join", "fill_above"]
