"""Boundary conditions: dynamic wall particles, their prescribed motions, open outflow."""
from .motion import FixedWall, LinearMotion, Motion
from .outflow import Outlet

__all__ = ["Motion", "FixedWall", "LinearMotion", "Outlet"]
