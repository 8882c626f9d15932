"""Bonet & Lok (1999) constant (Shepard) kernel correction.

Near a free surface or a wall the kernel support is truncated and
S_a = sum_b (m_b / rho_b) W_ab (self term included) falls below 1. The constant correction
divides particle a's kernel gradient sums (pressure, viscous and SPS forces) by S_a:

    grad_a W~_ab = grad_a W_ab / S_a

In the interior S_a = 1 and nothing changes. The corrected form is no longer exactly
anti-symmetric, so momentum is conserved only to O(1 - S_a).
"""
from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class KernelCorrection:
    """Apply the correction where S_a exceeds ``min_sum`` (guards isolated particles)."""

    min_sum: float = 0.3
