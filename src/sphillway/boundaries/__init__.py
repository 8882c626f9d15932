"""Boundary conditions: dynamic wall particles, their prescribed motions, open inflow (the
inlet buffer) and open outflow."""
from .inlet import Hydrograph, Inlet
from .motion import FixedWall, LinearMotion, Motion
from .outflow import Outlet

__all__ = ["Motion", "FixedWall", "LinearMotion", "Outlet", "Inlet", "Hydrograph"]
