"""The CPU interaction pass: the scheme's pair terms over the half neighbour list, each
pair visited once and added to both particles, then each particle's finish. The terms
themselves are :func:`~sphillway.physics.pair.pair_contribution` and
:func:`~sphillway.physics.pair.particle_finish`, shared with the CUDA backend; this loop
only iterates and scatters.

Wall-wall pairs are not in the neighbour list (dynamic boundary particles interact with
fluid only), so every listed pair has at least one fluid or inlet buffer particle. Buffer
particles (:mod:`sphillway.boundaries.inlet`) take part as fluid; the integrator discards
their own rates. Optional terms are compiled in or out (:func:`compiled_rates`), never tested
at run time.

Parallelism: alternate chunks of the cell-sorted particles run at once (see
:mod:`sphillway.physics.neighbours`), so no two threads write the same particle.
"""
from __future__ import annotations

import math
from functools import lru_cache

import numpy as np
from numba import prange

from .neighbours import minimum_image
from ..core.compiled import cached_variant, pair_float, single_precision
from ..core.state import WALL
from .eos import tait_pressure
from .kernels import kernel_grad_factor, kernel_value
from .diffusion import diffusion_difference, diffusion_weight
from .pair import pair_contribution, particle_finish
from .shifting import shifting_pair


def term_constants(laminar, sps, artificial, xsph, correction, diffusion=None) -> tuple:
    """The optional terms as compile-time constants: which are on (use_lam, use_sps,
    use_art, use_xsph, use_corr, use_diff), then nu0, C_s, C_I, alpha, eps, the correction's
    min_sum, the diffusion's delta and whether it subtracts the hydrostatic part (0 for a
    term that is off). Shared by the CPU pass and the CUDA stage kernels."""
    on = lambda term: term is not None
    return (on(laminar), on(sps), on(artificial), on(xsph), on(correction), on(diffusion),
            laminar.nu0 if on(laminar) else 0.0, *((sps.cs, sps.ci) if on(sps) else (0.0, 0.0)),
            artificial.alpha if on(artificial) else 0.0, xsph.eps if on(xsph) else 0.0,
            correction.min_sum if on(correction) else 0.0, diffusion.delta if on(diffusion) else 0.0,
            on(diffusion) and diffusion.hydrostatic)


def make_rates(kernel, laminar, sps, artificial, xsph, correction, period: float = 0.0, diffusion=None,
               shifting=None, free_slip: bool = False, single: bool = False):
    """The interaction pass for one choice of kernel and optional terms, as a function of the
    particle arrays (the arguments of the compiled pass but its coefficients); ``period`` > 0:
    the domain is periodic in y with that length (minimum-image separations); ``shifting``:
    also sum each particle's concentration gradient and divergence of position into the rows of
    ``shift_sums`` (n x 3, one cache line a particle: three scatters into three arrays cost 44 %
    more a step, BENCHMARKS.md; :mod:`sphillway.physics.shifting`); ``free_slip``: wall pairs
    without viscous terms (:func:`~sphillway.physics.pair.pair_contribution`); ``single``: the pair
    arithmetic in float32 (the scheme's ``pair_precision``, :func:`compiled_rates`), its work
    arrays, ``shift_sums`` and scalars float32, the state and the rates float64.

    Which terms are on is compiled in (:func:`compiled_rates`); their coefficients (nu0, C_s,
    C_I, alpha, eps, the correction's min_sum, delta) are an argument, so that schemes that
    differ in a value only share one compiled pass (22 were compiled for the test suite, one for
    each value of alpha, delta, ... it used)."""
    (use_lam, use_sps, use_art, use_xsph, use_corr, use_diff,
     nu0, cs, ci, alpha, eps, min_sum, delta, hydro) = term_constants(laminar, sps, artificial, xsph, correction,
                                                                       diffusion)
    compiled = compiled_rates(kernel.code, use_lam, use_sps, use_art, use_xsph, use_corr, use_diff, bool(hydro),
                              float(period), shifting is not None, bool(free_slip), bool(single))
    coefficients = np.array([nu0, cs, ci, alpha, eps, min_sum, delta], dtype=np.float32 if single else np.float64)
    return lambda *arrays: compiled(*arrays, coefficients)


@lru_cache(maxsize=None)
def compiled_rates(code: int, use_lam: bool, use_sps: bool, use_art: bool, use_xsph: bool, use_corr: bool,
                   use_diff: bool, hydro: bool, period: float, use_shift: bool, free_slip: bool,
                   single: bool = False):
    """Compile the interaction pass for the kernel numbered ``code`` and the terms switched on
    (:func:`make_rates`); cached on disk across processes (its closure holds only these flags).

    ``single``: the same source compiled with float32 pair arithmetic
    (:func:`~sphillway.core.compiled.single_precision`): each pair's differences of position and
    velocity are taken in the state's float64 and rounded once (:func:`~sphillway.core.compiled.pair_float`),
    the kernel, the pair terms and the particles' sums are float32; P / rho^2 and the volume are
    computed in float64 from the state and stored in float32."""
    use_w = use_xsph or use_corr  # the kernel value is needed

    def rates(x, y, u, v, rho, m, kind, sxx, sxy, syy, nbl, nbc, bounds, pair_radius,
              h, dl, c0, rho0, b, gravity, work,
              ax, ay, drho, xu, xv, signal, shift_sums, coefficients):
        nu0, cs, ci, alpha, eps, min_sum, delta = (coefficients[0], coefficients[1], coefficients[2], coefficients[3],
                                                   coefficients[4], coefficients[5], coefficients[6])
        n = x.shape[0]
        inv_h = 1.0 / h
        eta2 = 0.01 * h * h
        r2pair = pair_radius * pair_radius
        w0 = kernel_value(code, 0.0, h)
        dhc = delta * h * c0  # the diffusion's delta h c0
        prho2 = work[0]
        vol = work[1]
        isf = work[2]
        shep = work[3]
        g11 = work[4]
        g12 = work[5]
        g21 = work[6]
        g22 = work[7]
        for i in prange(n):
            prho2[i] = tait_pressure(rho[i], rho0, b) / (rho[i] * rho[i])
            vol[i] = m[i] / rho[i]
            isf[i] = 0.0 if kind[i] == WALL else 1.0  # inlet buffer particles act as fluid
            shep[i] = vol[i] * w0
            ax[i] = 0.0
            ay[i] = 0.0
            drho[i] = 0.0
            xu[i] = 0.0
            xv[i] = 0.0
            signal[i] = 0.0
            g11[i] = 0.0
            g12[i] = 0.0
            g21[i] = 0.0
            g22[i] = 0.0
            if use_shift:
                shift_sums[i, 0] = 0.0
                shift_sums[i, 1] = 0.0
                shift_sums[i, 2] = 0.0
        chunks = bounds.shape[0] - 1
        for colour in range(2):
            for c in prange((chunks - colour + 1) // 2):
                ch = 2 * c + colour
                for i in range(bounds[ch], bounds[ch + 1]):
                    fi = isf[i]
                    xi = x[i]
                    yi = y[i]
                    ui = u[i]
                    vi = v[i]
                    rhoi = pair_float(rho[i])
                    rdi = pair_float(rho[i] - rho0)  # density differences from these: exact in float32
                    mi = pair_float(m[i])
                    voli = vol[i]
                    pi2 = prho2[i]
                    sxi = sxx[i]
                    sxyi = sxy[i]
                    syi = syy[i]
                    fx = 0.0
                    fy = 0.0
                    dr = 0.0
                    xs_u = 0.0
                    xs_v = 0.0
                    sh = 0.0
                    a11 = 0.0
                    a12 = 0.0
                    a21 = 0.0
                    a22 = 0.0
                    vmax = 0.0
                    sgx = 0.0
                    sgy = 0.0
                    sdiv = 0.0
                    for k in range(nbc[i]):
                        j = nbl[i, k]
                        fj = isf[j]
                        dx = pair_float(xi - x[j])
                        dy = pair_float(minimum_image(yi - y[j], period))  # period: a compile-time constant
                        r2 = dx * dx + dy * dy
                        if r2 >= r2pair:  # listed within the list's margin, not a neighbour now
                            continue
                        q = math.sqrt(r2) * inv_h
                        f = kernel_grad_factor(code, q, h)
                        w = kernel_value(code, q, h) if use_w else 0.0
                        du = pair_float(ui - u[j])
                        dv = pair_float(vi - v[j])
                        mj = pair_float(m[j])
                        rhoj = pair_float(rho[j])
                        cf, px, py, xw, mu, gxx, gxy, gyx, gyy = pair_contribution(
                            f, w, dx, dy, du, dv, rhoi, rhoj, pi2, prho2[j], pair_float(sxi + sxx[j]),
                            pair_float(sxyi + sxy[j]), pair_float(syi + syy[j]), fi * fj == 0.0, fi * fj != 0.0, h, eta2, c0, alpha, nu0,
                            use_art, use_lam, use_sps, use_xsph, free_slip)
                        dr += mj * cf
                        drho[j] += mi * cf
                        if use_diff:
                            rdj = pair_float(rho[j] - rho0)
                        if use_diff and fi * fj != 0.0:  # one weight, a difference for each side
                            dw = dhc * diffusion_weight(f, r2, eta2)
                            dr += dw * vol[j] * diffusion_difference(rdi, rdj, dy, rho0, b, gravity, hydro)
                            drho[j] += dw * voli * diffusion_difference(rdj, rdi, -dy, rho0, b, gravity, hydro)
                        elif use_diff:  # a wall pair: the wall takes the fluid's density, the fluid keeps its own
                            dw = dhc * diffusion_weight(f, r2, eta2)
                            if fi == 0.0:  # i the wall (two walls are never listed together)
                                dr += dw * vol[j] * diffusion_difference(rdi, rdj, dy, rho0, b, gravity, hydro)
                            else:
                                drho[j] += dw * voli * diffusion_difference(rdj, rdi, -dy, rho0, b, gravity, hydro)
                        fx += mj * px
                        fy += mj * py
                        ax[j] -= fj * mi * px
                        ay[j] -= fj * mi * py
                        if use_xsph:
                            xs_u -= mj * xw * du
                            xs_v -= mj * xw * dv
                            xu[j] += mi * xw * du
                            xv[j] += mi * xw * dv
                        if use_corr:
                            sh += vol[j] * w
                            shep[j] += voli * w
                        if use_sps:
                            volj = vol[j]
                            a11 += volj * gxx
                            a12 += volj * gxy
                            a21 += volj * gyx
                            a22 += volj * gyy
                            g11[j] += voli * gxx
                            g12[j] += voli * gxy
                            g21[j] += voli * gyx
                            g22[j] += voli * gyy
                        if use_shift:
                            cx, cy, cd = shifting_pair(f, dx, dy, r2)
                            volj = vol[j]
                            sgx += volj * cx
                            sgy += volj * cy
                            sdiv += volj * cd
                            shift_sums[j, 0] -= voli * cx
                            shift_sums[j, 1] -= voli * cy
                            shift_sums[j, 2] += voli * cd
                        vmax = max(vmax, mu)
                        signal[j] = max(signal[j], mu)
                    ax[i] += fi * fx
                    ay[i] += fi * fy
                    drho[i] += dr
                    xu[i] += xs_u
                    xv[i] += xs_v
                    shep[i] += sh
                    signal[i] = max(signal[i], vmax)
                    g11[i] += a11
                    g12[i] += a12
                    g21[i] += a21
                    g22[i] += a22
                    if use_shift:
                        shift_sums[i, 0] += sgx
                        shift_sums[i, 1] += sgy
                        shift_sums[i, 2] += sdiv
        for i in prange(n):
            if kind[i] == WALL:
                sxx[i] = 0.0
                sxy[i] = 0.0
                syy[i] = 0.0
                continue
            ax[i], ay[i], xu[i], xv[i], sxx[i], sxy[i], syy[i] = particle_finish(
                ax[i], ay[i], xu[i], xv[i], shep[i], g11[i], g12[i], g21[i], g22[i], rho[i], gravity, eps, dl,
                use_corr, min_sum, use_sps, cs, ci)

    flags = "".join("01"[bool(f)] for f in (use_lam, use_sps, use_art, use_xsph, use_corr, use_diff, hydro, use_shift,
                                          free_slip))
    precision = "-float32" if single else ""
    return cached_variant(single_precision(rates) if single else rates, f"kernel{code}-terms{flags}-period{period!r}"
                          f"{precision}", parallel=True, fastmath=True)
