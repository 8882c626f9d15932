"""sphillway: weakly-compressible SPH for free-surface flow over hydraulic structures.

Public namespace::

    sphillway.cases.build_preset(name, dx=..., t_end=...)   -> Case
    sphillway.Simulation(case, out_dir=...).run()            -> summary dict
    sphillway.Simulation(case, backend="cuda")               -> the step on an NVIDIA GPU
    sphillway.Scheme(...) with options LaminarViscosity, SPSTurbulence,
        ArtificialViscosity, XSPH, ShepardFilter, KernelCorrection (objects or None)
"""
from pathlib import Path as _Path

from .io.numba_cache import purge_stale as _purge_stale

_purge_stale(_Path(__file__).parent)  # before anything is compiled: no stale inlined code (io/numba_cache.py)

from . import analysis, cases, gauges  # noqa: E402
from .backends import BACKENDS, BackendError  # noqa: E402
from .solver.checks import InstabilityError
from .physics.kernels import CUBIC, KERNELS, WENDLAND
from .solver.model import Model
from .physics.correction import KernelCorrection
from .physics.eos import TaitEOS
from .physics.filters import ShepardFilter
from .physics.sps import SPSTurbulence
from .physics.viscosity import ArtificialViscosity, LaminarViscosity
from .physics.xsph import XSPH
from .core.schedules import IterationInterval, TimeInterval, WallTimeInterval
from .solver.scheme import Scheme
from .simulation import Simulation
from .core.state import Particles

from .core.version import __version__

__all__ = ["analysis", "cases", "gauges", "Simulation", "Scheme", "Model", "Particles", "TaitEOS", "KERNELS",
           "WENDLAND", "CUBIC", "LaminarViscosity", "SPSTurbulence", "ArtificialViscosity",
           "XSPH", "ShepardFilter", "KernelCorrection", "IterationInterval", "TimeInterval",
           "WallTimeInterval", "InstabilityError", "BACKENDS", "BackendError"]
