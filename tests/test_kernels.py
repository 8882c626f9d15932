"""Kernel properties, for every registered kernel: normalisation, compact support,
gradient consistent with the value, and lattice partition of unity at h = 1.3 dx."""
import math

import numpy as np
import pytest

from sphillway.physics.kernels import KERNELS, SUPPORT


@pytest.mark.parametrize("name", sorted(KERNELS))
def test_normalised(name):
    k = KERNELS[name]
    h = 0.013
    r = np.linspace(0.0, SUPPORT * h, 20001)
    w = np.array([k.value(ri / h, h) for ri in r])
    integral = np.trapezoid(2.0 * math.pi * r * w, r)
    assert integral == pytest.approx(1.0, abs=1e-6)


@pytest.mark.parametrize("name", sorted(KERNELS))
def test_compact_support(name):
    k = KERNELS[name]
    for q in (2.0, 2.01, 2.5, 4.0):
        assert k.value(q, 0.1) == 0.0
        assert k.grad_factor(q, 0.1) == 0.0


@pytest.mark.parametrize("name", sorted(KERNELS))
def test_gradient_matches_derivative(name):
    k = KERNELS[name]
    h = 0.02
    for q in np.linspace(0.05, 1.95, 39):
        r = q * h
        e = 1e-7 * h
        dwdr = (k.value((r + e) / h, h) - k.value((r - e) / h, h)) / (2 * e)
        assert k.grad_factor(q, h) * r == pytest.approx(dwdr, rel=1e-5, abs=1e-6 * abs(dwdr) + 1e-9)


@pytest.mark.parametrize("name", sorted(KERNELS))
@pytest.mark.parametrize("at", [(0.0, 0.0), (0.37, 0.21), (0.5, 0.5)])
def test_lattice_partition_of_unity_and_the_gradient_of_a_linear_field(name, at):
    """At a lattice point and between lattice points (no symmetry to cancel a wrong term):
    sum_b dx^2 W(r - r_b) = 1 within 2 %, and the SPH gradient of f = 3 + 2x - 5y,
    sum_b dx^2 (f_b - f(r)) F (r - r_b), is (2, -5) within 5 % (measured: Wendland 1.9-4.0 %,
    cubic 0.5-2.3 % off; a gradient of the wrong sign or scale fails). (Before: the sum of
    the gradients at a lattice point, zero by symmetry for any kernel.)"""
    k = KERNELS[name]
    dx = 0.01
    h = 1.3 * dx
    idx = np.arange(-6, 7)
    xx, yy = (a.ravel() for a in np.meshgrid(idx * dx, idx * dx))
    px, py = at[0] * dx, at[1] * dx
    rx, ry = px - xx, py - yy
    r = np.hypot(rx, ry)
    w = sum(k.value(ri / h, h) for ri in r) * dx * dx
    f = 3.0 + 2.0 * xx - 5.0 * yy
    df = f - (3.0 + 2.0 * px - 5.0 * py)
    factor = np.array([k.grad_factor(ri / h, h) for ri in r])
    gx, gy = np.sum(df * factor * rx) * dx * dx, np.sum(df * factor * ry) * dx * dx
    assert w == pytest.approx(1.0, abs=0.02)
    assert gx == pytest.approx(2.0, rel=0.05) and gy == pytest.approx(-5.0, rel=0.05)


@pytest.mark.parametrize("name", sorted(KERNELS))
def test_lattice_gradient_factor_tends_to_one_with_wider_support(name):
    """kappa (Kernel.lattice_gradient_factor) against the sum written out on a lattice of
    dx = 0.01 m, independent of dx, and within 1 % of the continuum's 1 at h = 2 dx."""
    k = KERNELS[name]
    dx, h = 0.01, 1.3 * 0.01
    idx = np.arange(-4, 5)
    xx, yy = (a.ravel() * dx for a in np.meshgrid(idx, idx))
    direct = -sum(k.grad_factor(np.hypot(x, y) / h, h) * x * x for x, y in zip(xx, yy) if x or y) * dx * dx
    assert k.lattice_gradient_factor(1.3) == pytest.approx(direct, rel=1e-12)
    assert abs(k.lattice_gradient_factor(2.0) - 1.0) < 0.01
    assert abs(k.lattice_gradient_factor(1.3) - 1.0) < 0.03  # Wendland 0.974, cubic 1.011


@pytest.mark.parametrize("name", sorted(KERNELS))
def test_the_compiled_passes_call_each_kernel_by_its_code(name):
    """kernel_value / kernel_grad_factor with a kernel's code are that kernel (the passes call
    kernels this way, so that numba caches them); a kernel added to the registry without its
    branch there fails here rather than running another kernel."""
    from sphillway.physics.kernels import kernel_grad_factor, kernel_value
    k = KERNELS[name]
    assert sorted(x.code for x in KERNELS.values()) == list(range(len(KERNELS)))
    h = 0.013
    for q in np.linspace(0.0, 2.2, 45):
        assert kernel_value(k.code, q, h) == k.value(q, h)
        if q > 0.0:
            assert kernel_grad_factor(k.code, q, h) == k.grad_factor(q, h)
