"""The CUDA device: is it usable here, what is it, and the scalar physics compiled for it.

:func:`require_cuda` names what is missing (the numba-cuda package, the NVIDIA driver, a
GPU, the CUDA toolkit's NVVM compiler) as a :class:`~sphillway.backends.BackendError`,
never a traceback. Under numba's CUDA simulator (``NUMBA_ENABLE_CUDASIM=1``) the kernels
run as Python on the CPU, which is how the tests check the GPU code without a GPU.

:func:`device_function` compiles one of the CPU backend's ``@njit`` scalar functions
(kernels, pair terms, EOS, SPS stress, dt limit, floor check) for the GPU from the same
Python source (its ``py_func``): one source of physics for both backends.
"""
from __future__ import annotations

import os
import types
from functools import lru_cache

from . import BackendError

INSTALL_HINT = "pip install 'sphillway[cuda]' (numba-cuda with the CUDA 12 toolkit wheels)"


def simulated() -> bool:
    """True when numba's CUDA simulator is on (NUMBA_ENABLE_CUDASIM=1)."""
    return os.environ.get("NUMBA_ENABLE_CUDASIM", "0") not in ("", "0")


def _cuda():
    try:
        from numba import cuda
    except ImportError as e:  # numba without numba-cuda
        raise BackendError(f"backend 'cuda' needs the numba-cuda package ({e}); {INSTALL_HINT}") from None
    return cuda


def require_cuda():
    """Return ``numba.cuda`` if a GPU can run kernels here, else raise BackendError naming
    what is missing."""
    cuda = _cuda()
    if simulated():
        return cuda
    if not cuda.is_available():
        reason = cuda.cuda_error()
        text = " ".join(str(reason).split()).rstrip(".:") if reason else "no CUDA-capable GPU was found"
        raise BackendError(f"backend 'cuda': no usable NVIDIA GPU here: {text}. "
                           "Run with --backend cpu, or on a machine with an NVIDIA GPU and driver.")
    from numba.cuda.cudadrv import nvvm
    if not nvvm.is_available():
        raise BackendError("backend 'cuda': a GPU is present but the CUDA toolkit's NVVM compiler "
                           f"(libnvvm) was not found; {INSTALL_HINT}")
    return cuda


def device_name() -> str:
    """The GPU's name and compute capability (or the simulator)."""
    cuda = _cuda()
    if simulated():
        return "numba CUDA simulator (CPU)"
    dev = cuda.get_current_device()
    name = dev.name.decode() if isinstance(dev.name, bytes) else str(dev.name)
    return f"{name} (compute capability {dev.compute_capability[0]}.{dev.compute_capability[1]})"


@lru_cache(maxsize=None)
def device_function(cpu_function):
    """The CUDA device function compiled from an ``@njit`` function's Python source.

    The ``@njit`` functions it calls are compiled for the device the same way (its globals
    are copied with those names rebound), so a scalar function built from others (the
    floor check) needs no second version either."""
    cuda = _cuda()
    from numba.core.registry import CPUDispatcher
    py = cpu_function.py_func
    names = dict(py.__globals__)
    for name in py.__code__.co_names:
        if isinstance(names.get(name), CPUDispatcher):
            names[name] = device_function(names[name])
    fn = types.FunctionType(py.__code__, names, py.__name__, py.__defaults__, py.__closure__)
    return cuda.jit(device=True)(fn)
