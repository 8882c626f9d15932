"""The interaction pass: every pair term of the scheme, each pair visited once.

For each pair (a, b) of the half neighbour list the pass adds to both particles:

* continuity (eq. 1): rho_a += m_b u_ab.grad W, rho_b += m_a u_ab.grad W;
* momentum for fluid particles: pressure gradient (eq. 7) with optional artificial
  viscosity, laminar viscosity (eq. 8), SPS stress (Dalrymple & Rogers 2006); the pair
  force per unit mass of the other particle is the same vector F_ab with opposite signs,
  so momentum is conserved pair by pair;
* XSPH (eq. 9) between fluid particles; the Shepard sum S_a = sum_b V_b W_ab for the
  Bonet-Lok correction; the SPH velocity gradient for the next SPS stress;
* max_b |h u_ab.r_ab/(r^2+eta^2)| for the time step.

Wall-wall pairs are not in the neighbour list (dynamic boundary particles interact with
fluid only), so every listed pair has at least one fluid or inlet buffer particle. Buffer
particles (:mod:`sphillway.boundaries.inlet`) take part as fluid; the integrator discards
their own rates.
A final per-particle pass applies the kernel correction and gravity and turns the
velocity gradient into the SPS stress. Optional terms are compiled in or out
(:func:`make_rates`), never tested at run time.

Parallelism: alternate chunks of the cell-sorted particles run at once (see
:mod:`sphillway.neighbours`), so no two threads write the same particle.
"""
from __future__ import annotations

import math
from functools import lru_cache

from numba import njit, prange

from ..state import WALL
from .continuity import continuity_pair
from .eos import tait_pressure
from .momentum import pressure_pair
from .sps import sps_stress_over_rho2
from .viscosity import artificial_pair, laminar_pair
from .xsph import xsph_pair


def term_constants(laminar, sps, artificial, xsph, correction) -> tuple:
    """The optional terms as compile-time constants: which are on (use_lam, use_sps,
    use_art, use_xsph, use_corr), then nu0, C_s, C_I, alpha, eps and the correction's
    min_sum (0 for a term that is off). Shared by the CPU pass and the CUDA stage kernels."""
    on = lambda term: term is not None
    return (on(laminar), on(sps), on(artificial), on(xsph), on(correction),
            laminar.nu0 if on(laminar) else 0.0, *((sps.cs, sps.ci) if on(sps) else (0.0, 0.0)),
            artificial.alpha if on(artificial) else 0.0, xsph.eps if on(xsph) else 0.0,
            correction.min_sum if on(correction) else 0.0)


@lru_cache(maxsize=None)
def make_rates(kernel, laminar, sps, artificial, xsph, correction):
    """Compile the interaction pass for one choice of kernel and optional terms."""
    w_of = kernel.value
    f_of = kernel.grad_factor
    (use_lam, use_sps, use_art, use_xsph, use_corr,
     nu0, cs, ci, alpha, eps, min_sum) = term_constants(laminar, sps, artificial, xsph, correction)

    @njit(parallel=True, fastmath=True)
    def rates(x, y, u, v, rho, m, kind, sxx, sxy, syy, nbl, nbc, bounds,
              h, dl, c0, rho0, b, gravity, work,
              ax, ay, drho, xu, xv, visc):
        n = x.shape[0]
        inv_h = 1.0 / h
        eta2 = 0.01 * h * h
        w0 = w_of(0.0, h)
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
            visc[i] = 0.0
            g11[i] = 0.0
            g12[i] = 0.0
            g21[i] = 0.0
            g22[i] = 0.0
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
                    rhoi = rho[i]
                    mi = m[i]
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
                    for k in range(nbc[i]):
                        j = nbl[i, k]
                        fj = isf[j]
                        dx = xi - x[j]
                        dy = yi - y[j]
                        r2 = dx * dx + dy * dy
                        q = math.sqrt(r2) * inv_h
                        f = f_of(q, h)
                        du = ui - u[j]
                        dv = vi - v[j]
                        udotr = du * dx + dv * dy
                        mj = m[j]
                        rhoj = rho[j]
                        inv_rr = 1.0 / (r2 + eta2)
                        cf = continuity_pair(f, udotr)
                        dr += mj * cf
                        drho[j] += mi * cf
                        kk = pressure_pair(pi2, prho2[j], fi * fj == 0.0)
                        if use_art:
                            kk += artificial_pair(udotr, inv_rr, rhoi, rhoj, alpha, c0, h)
                        px = -kk * f * dx
                        py = -kk * f * dy
                        if use_lam:
                            lam = laminar_pair(f, r2, inv_rr, rhoi, rhoj, nu0)
                            px += lam * du
                            py += lam * dv
                        if use_sps:
                            txx = sxi + sxx[j]
                            txy = sxyi + sxy[j]
                            tyy = syi + syy[j]
                            px += f * (txx * dx + txy * dy)
                            py += f * (txy * dx + tyy * dy)
                            vj = vol[j] * f
                            a11 -= vj * du * dx
                            a12 -= vj * du * dy
                            a21 -= vj * dv * dx
                            a22 -= vj * dv * dy
                            vi_f = voli * f
                            g11[j] -= vi_f * du * dx
                            g12[j] -= vi_f * du * dy
                            g21[j] -= vi_f * dv * dx
                            g22[j] -= vi_f * dv * dy
                        fx += mj * px
                        fy += mj * py
                        ax[j] -= fj * mi * px
                        ay[j] -= fj * mi * py
                        if use_xsph or use_corr:
                            w = w_of(q, h)
                            if use_xsph:
                                xw = fi * fj * xsph_pair(w, rhoi, rhoj)
                                xs_u -= mj * xw * du
                                xs_v -= mj * xw * dv
                                xu[j] += mi * xw * du
                                xv[j] += mi * xw * dv
                            if use_corr:
                                sh += vol[j] * w
                                shep[j] += voli * w
                        mu = abs(h * udotr * inv_rr)
                        vmax = max(vmax, mu)
                        visc[j] = max(visc[j], mu)
                    ax[i] += fi * fx
                    ay[i] += fi * fy
                    drho[i] += dr
                    xu[i] += xs_u
                    xv[i] += xs_v
                    shep[i] += sh
                    visc[i] = max(visc[i], vmax)
                    g11[i] += a11
                    g12[i] += a12
                    g21[i] += a21
                    g22[i] += a22
        for i in prange(n):
            if kind[i] == WALL:
                sxx[i] = 0.0
                sxy[i] = 0.0
                syy[i] = 0.0
                continue
            if use_corr and shep[i] > min_sum:
                ax[i] /= shep[i]
                ay[i] /= shep[i]
            ay[i] -= gravity
            xu[i] *= eps
            xv[i] *= eps
            if use_sps:
                t1, t2, t3 = sps_stress_over_rho2(g11[i], g12[i], g21[i], g22[i], rho[i], cs, ci, dl)
                sxx[i] = t1
                sxy[i] = t2
                syy[i] = t3

    return rates
