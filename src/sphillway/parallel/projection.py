"""How long one run would take on a cluster: a stated cost model, fed by the costs the MPI
benchmark measures (``scripts/mpi_benchmark.py``) and by the case's own slabs.

A step on P ranks of T threads each goes at the pace of the busiest rank:

    t_step = t_fixed + t_pp (N_max + 2 n_halo) / (T e_T)      (compute: own and halo particles)
           + c_copy (N_max + 2 n_halo)                        (select, join, migrate: copies)
           + 3 ceil(log2 P) alpha + 2 n_halo b / beta         (three collectives a step:
                                                               halo, gather, migration)

* N_max: the particles of the busiest slab and n_halo the most halo particles one rank sends
  to one neighbour (it receives about as many from each side, and steps them with its own),
  both from the case's particles cut by :func:`.decomposition.slab_bounds` at P ranks (the
  real imbalance, and the narrowest slab the rule allows: more ranks than that are not
  possible and the cores go to threads instead).
* t_pp: CPU seconds per particle-step on one core, t_fixed: the seconds a step costs whatever
  its size (the Python around the compiled loops), c_copy: the seconds per particle a rank
  spends selecting its halo, joining it to its own particles and migrating (the halo and
  migration time of two ranks on one machine, where the transfer itself is a memory copy,
  over their particles), b: bytes per particle in a message, e_T: the thread efficiency
  (speed-up / T at T = 2, assumed to hold for more threads): all measured.
* alpha, beta: the interconnect's latency and bandwidth, each collective costing
  ceil(log2 P) latencies (tree or recursive-doubling algorithms) and the halo's bytes twice
  (two neighbours) over the bandwidth.
* The run: t_end / dt_mean steps, dt_mean = (dt_mean / dt_0 of a coarser run of the case) x
  dt_0 at this dx (dt_0 = CFL h / c0).

Left out: the rebalancing (a gather of x when the load drifts by 20 %: a few hundred times in
a run of millions of steps), the outputs (rank 0 writes while the others wait: a gauge or
snapshot record is a gather of all particles), and the memory bandwidth shared by the ranks
of one node.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .decomposition import halo_for, most_ranks, owner, slab_bounds

# typical interconnects: (latency s, bandwidth bytes/s) as an MPI program sees them
INTERCONNECTS = {"InfiniBand HDR": (2e-6, 12e9), "10 Gb Ethernet": (30e-6, 1.1e9)}


@dataclass(frozen=True)
class MeasuredCosts:
    """What the benchmark measured on one machine (seconds, bytes)."""

    t_pp: float          # CPU s per particle-step, one core
    t_fixed: float       # s per step that does not scale with the particles
    c_copy: float        # s per particle-step a rank spends on halo selection, joins and migration
    bytes_per_particle: float
    thread_efficiency: float  # 2-thread speed-up / 2


@dataclass(frozen=True)
class Slabs:
    """The busiest slab and the largest one-sided halo of a case cut into ``ranks`` slabs."""

    ranks: int
    n_max: int
    n_halo: int


def slabs_of(x: np.ndarray, ranks: int, h: float, halo_width: float, first_beyond: float | None = None) -> Slabs:
    """Cut the particles at ``x`` into ``ranks`` slabs as a run would; DecompositionError
    when they cannot be."""
    bounds = slab_bounds(x, ranks, h, first_beyond, halo_width)
    who = owner(x, bounds)
    n_halo = 0
    for r in range(ranks):
        for idx in halo_for(x[who == r], r, bounds, halo_width).values():
            n_halo = max(n_halo, idx.size)
    return Slabs(ranks, int(np.bincount(who, minlength=ranks).max()), n_halo)


def step_seconds(costs: MeasuredCosts, slabs: Slabs, threads: int, latency: float, bandwidth: float) -> dict:
    """The model's step time (s) on ``slabs.ranks`` ranks of ``threads`` threads, by part."""
    speed = 1.0 if threads == 1 else threads * costs.thread_efficiency
    parts = {"own": costs.t_fixed + costs.t_pp * slabs.n_max / speed, "halo": 0.0, "copies": 0.0,
             "latency": 0.0, "transfer": 0.0}
    if slabs.ranks > 1:
        received = 2 * slabs.n_halo
        parts |= {"halo": costs.t_pp * received / speed, "copies": costs.c_copy * (slabs.n_max + received),
                  "latency": 3.0 * math.ceil(math.log2(slabs.ranks)) * latency,
                  "transfer": received * costs.bytes_per_particle / bandwidth}
    parts["total"] = sum(parts.values())
    return parts


def project(costs: MeasuredCosts, x: np.ndarray, h: float, halo_width: float, steps: float, cores: int,
            latency: float, bandwidth: float, first_beyond: float | None = None) -> dict:
    """The run's wall time on ``cores`` cores: one rank per core where the slab rule allows,
    else the fewest threads a rank that bring the ranks within what it allows."""
    threads = math.ceil(cores / most_ranks(x, h, cores, first_beyond))
    ranks = cores // threads
    slabs = slabs_of(x, ranks, h, halo_width, first_beyond)
    parts = step_seconds(costs, slabs, threads, latency, bandwidth)
    total = parts["total"] * steps
    return {"cores": cores, "ranks": ranks, "threads": threads, "busiest_slab": slabs.n_max,
            "halo_particles": slabs.n_halo, "step_ms": {k: 1e3 * v for k, v in parts.items()},
            "decomposition_share": 1.0 - parts["own"] / parts["total"],
            "wall_s": total, "wall_days": total / 86400.0}
