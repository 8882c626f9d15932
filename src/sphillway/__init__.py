"""sphillway: weakly-compressible SPH for free-surface flow over hydraulic structures.

Public namespace::

    sphillway.cases.build_preset(name, dx=..., t_end=...)   -> Case
    sphillway.Simulation(case, out_dir=...).run()            -> summary dict
    sphillway.Simulation(case, backend="cuda")               -> the step on an NVIDIA GPU
    sphillway.Scheme(...) with options LaminarViscosity, SPSTurbulence,
        ArtificialViscosity, XSPH, ShepardFilter, KernelCorrection (objects or None)
"""
from . import analysis, cases, gauges
from .backends import BACKENDS, BackendError
from .checks import InstabilityError
from .kernels import CUBIC, KERNELS, WENDLAND
from .model import Model
from .physics.correction import KernelCorrection
from .physics.eos import TaitEOS
from .physics.filters import ShepardFilter
from .physics.sps import SPSTurbulence
from .physics.viscosity import ArtificialViscosity, LaminarViscosity
from .physics.xsph import XSPH
from .schedules import IterationInterval, TimeInterval, WallTimeInterval
from .scheme import Scheme
from .simulation import Simulation
from .state import Particles

from .version import __version__

__all__ = ["analysis", "cases", "gauges", "Simulation", "Scheme", "Model", "Particles", "TaitEOS", "KERNELS",
           "WENDLAND", "CUBIC", "LaminarViscosity", "SPSTurbulence", "ArtificialViscosity",
           "XSPH", "ShepardFilter", "KernelCorrection", "IterationInterval", "TimeInterval",
           "WallTimeInterval", "InstabilityError", "BACKENDS", "BackendError"]
