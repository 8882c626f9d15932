"""Analysis of saved runs: steady state, discharge, energy, velocity and pressure
profiles, empirical design relations, Froude scaling (Gu et al. 2017 §4-5; DESIGN §3)."""
from .run import RunOutput, analyse
from ..core.scaling import FroudeScale

__all__ = ["RunOutput", "analyse", "FroudeScale"]
