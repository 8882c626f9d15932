"""Smoothing kernels in 2D, as small scalar functions of q = r/h.

Each kernel supplies two numba functions of (q, h):

* ``value(q, h)``        W(r, h), zero for q >= 2;
* ``grad_factor(q, h)``  F = (dW/dr) / r, so that grad_a W_ab = F * r_ab with
  r_ab = r_a - r_b. Writing the gradient this way avoids a division by r.

Both have compact support 2h and return exactly 0 beyond it, without a branch where the
formula allows (Wendland clips 1 - q/2 at 0), so pair loops need no distance test. The registry :data:`KERNELS` lists them by name;
tests run over every entry. The compiled passes call a kernel by its number, :attr:`Kernel.code`, through
:func:`kernel_value` and :func:`kernel_grad_factor` (a new kernel adds its branch there), so that
numba can cache them.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

from numba import njit

SUPPORT = 2.0  # kernel support radius in units of h

_WENDLAND_NORM = 7.0 / (4.0 * math.pi)
_CUBIC_NORM = 10.0 / (7.0 * math.pi)


@njit(cache=True, fastmath=True, inline="always")
def wendland_value(q, h):
    """Wendland quintic (C2) kernel in 2D (Wendland 1995; SPHysics/DualSPHysics).

    W = a_D (1 - q/2)^4 (2q + 1),  a_D = 7 / (4 pi h^2),  0 <= q < 2.
    """
    s = max(1.0 - 0.5 * q, 0.0)
    s2 = s * s
    return _WENDLAND_NORM / (h * h) * s2 * s2 * (2.0 * q + 1.0)


@njit(cache=True, fastmath=True, inline="always")
def wendland_grad_factor(q, h):
    """(dW/dr)/r of the Wendland kernel: F = -5 a_D (1 - q/2)^3 / h^2."""
    s = max(1.0 - 0.5 * q, 0.0)
    return -5.0 * _WENDLAND_NORM / (h * h * h * h) * s * s * s


@njit(cache=True, fastmath=True, inline="always")
def cubic_value(q, h):
    """Cubic B-spline kernel in 2D (Monaghan & Lattanzio 1985).

    W = a_D (1 - 1.5 q^2 + 0.75 q^3) for q < 1, a_D (2 - q)^3 / 4 for 1 <= q < 2,
    a_D = 10 / (7 pi h^2).
    """
    a = _CUBIC_NORM / (h * h)
    if q < 1.0:
        return a * (1.0 - 1.5 * q * q + 0.75 * q * q * q)
    if q < 2.0:
        s = 2.0 - q
        return a * 0.25 * s * s * s
    return 0.0


@njit(cache=True, fastmath=True, inline="always")
def cubic_grad_factor(q, h):
    """(dW/dr)/r of the cubic spline: a_D/h^2 (-3 + 2.25 q) for q < 1, -0.75 a_D (2-q)^2/(q h^2) for 1 <= q < 2."""
    a = _CUBIC_NORM / (h * h * h * h)
    if q < 1.0:
        return a * (-3.0 + 2.25 * q)
    if q < 2.0:
        s = 2.0 - q
        return -0.75 * a * s * s / q
    return 0.0


@njit(cache=True, fastmath=True, inline="always")
def kernel_value(code, q, h):
    """W of the kernel numbered ``code`` (:attr:`Kernel.code`). The compiled passes call the
    kernels through these two with the code a compile-time constant, not through the
    dispatchers themselves: a closure over a dispatcher pickles with the dispatcher's
    per-process id, which numba's cache keys on, so such a pass compiled anew in every process
    (7 s for the rates pass); over an int it is cached."""
    if code == 0:
        return wendland_value(q, h)
    return cubic_value(q, h)


@njit(cache=True, fastmath=True, inline="always")
def kernel_grad_factor(code, q, h):
    """F of the kernel numbered ``code`` (:func:`kernel_value`)."""
    if code == 0:
        return wendland_grad_factor(q, h)
    return cubic_grad_factor(q, h)


@dataclass(frozen=True)
class Kernel:
    """A smoothing kernel: its name and its two compiled scalar functions."""

    name: str
    value: Callable
    grad_factor: Callable
    code: int  # its branch in kernel_value / kernel_grad_factor

    def __repr__(self) -> str:
        return f"Kernel({self.name!r}, support={SUPPORT}h)"

    def lattice_gradient_factor(self, h_factor: float) -> float:
        """kappa = -sum_b V_b F_ab x_ab^2 over a square lattice at h = h_factor dx: the SPH
        gradient sum_b V_b (p_b - p_a) grad_a W_ab of a linear field is kappa times the true
        gradient (1 for an exact kernel sum). A still column held by the SPH pressure gradient
        therefore stands at p = rho0 g (H - y) / kappa: Wendland at h = 1.3 dx gives kappa =
        0.974, 2.7 % above the continuum hydrostatic pressure (the still tank's reference)."""
        k = range(-int(SUPPORT * h_factor) - 1, int(SUPPORT * h_factor) + 2)
        return -sum(self.grad_factor(math.hypot(i, j) / h_factor, h_factor) * i * i
                    for i in k for j in k if (i, j) != (0, 0))


WENDLAND = Kernel("wendland", wendland_value, wendland_grad_factor, 0)
CUBIC = Kernel("cubic", cubic_value, cubic_grad_factor, 1)

KERNELS: dict[str, Kernel] = {k.name: k for k in (WENDLAND, CUBIC)}
