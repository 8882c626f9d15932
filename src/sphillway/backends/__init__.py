"""Backends: where the time step runs. ``cpu`` (default, numba threads) or ``cuda`` (one
NVIDIA GPU, numba-cuda). Both compile the same scalar physics functions
(:mod:`sphillway.physics`, :mod:`sphillway.kernels`); only the outer loops, the neighbour
search and the data layout differ.

A stepper has ``particles`` (the state on the host), ``count`` (particles now, without a
copy), ``h``, ``device``, ``step(step, t, dt, t_new, dt_floor) -> (dt_next, removed,
removed_mass)`` and ``last_good()``.
"""
from __future__ import annotations

BACKENDS = ("cpu", "cuda")


class BackendError(RuntimeError):
    """The backend asked for cannot run here (no GPU, no driver, no numba-cuda)."""


def check_backend(name: str) -> str:
    """Validate a backend name (before any compute); returns it."""
    if name not in BACKENDS:
        raise ValueError(f"backend = {name!r}: allowed {' or '.join(repr(b) for b in BACKENDS)}")
    return name


def make_stepper(name: str, case):
    """The stepper of backend ``name`` for ``case``; :class:`BackendError` if it cannot run."""
    check_backend(name)
    if name == "cuda":
        if case.period_y is not None:
            raise BackendError(f"case {case.name!r} is periodic in y: periodic domains run on the cpu backend")
        from .cuda_device import require_cuda
        require_cuda()
        from .cuda_stepper import CudaStepper
        return CudaStepper(case)
    from .cpu import CpuStepper
    return CpuStepper(case)
