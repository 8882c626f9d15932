"""The constant kernel correction: the force sums divided by the Shepard sum.

Gu et al. (2017, §2) "address the kernel deficiency near the free surface or solid boundary"
with "a constant correction technique as proposed by" Bonet & Lok (1999, Comput. Methods
Appl. Mech. Engrg. 180:97-115), the correction SPHysics calls kernel correction. Near a free
surface or a wall the kernel support is truncated and S_a = sum_b (m_b / rho_b) W_ab (self
term included) falls below 1; particle a's kernel-gradient sums (pressure, viscous and SPS
forces) are divided by S_a,

    grad_a W~_ab = grad_a W_ab / S_a

the gradient of the Shepard-corrected kernel W_ab / S_a without its grad S_a term. In the
interior S_a = 1 and nothing changes. This is *not* a kernel-gradient correction (Bonet &
Lok's matrix L_a = (sum_b V_b grad_a W_ab (x) r_ba)^-1, which makes the gradient of a linear
field exact; not implemented): it restores the kernel sum, not the gradient's first moment,
and the corrected form is no longer anti-symmetric, so momentum is conserved only to
O(1 - S_a). The presets run without it (:meth:`sphillway.solver.scheme.Scheme.standard` measures
why). The scheme key keeps its name, ``kernel_correction``.
"""
from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class KernelCorrection:
    """Apply the correction where S_a exceeds ``min_sum`` (guards isolated particles)."""

    min_sum: float = 0.3
