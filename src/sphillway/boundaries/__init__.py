"""Boundary conditions: dynamic wall particles and their prescribed motions."""
from .motion import FixedWall, LinearMotion, Motion

__all__ = ["Motion", "FixedWall", "LinearMotion"]
