"""The MPI world of a run started with ``mpirun -n N`` (mpi4py), or None for one process.

Started by mpirun/mpiexec (MPICH's ``PMI_SIZE``, Open MPI's ``OMPI_COMM_WORLD_SIZE``, PMIx's
``PMIX_RANK``) with more than one rank, a run needs mpi4py (``pip install 'sphillway[mpi]'``,
or mpi4py built against the cluster's MPI); without it that is a clear error, not N copies
of the same run.
"""
from __future__ import annotations

import os

from ..core.inputs import CaseError

LAUNCHER_VARIABLES = ("PMI_SIZE", "OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "MPI_LOCALNRANKS")


def launched_by_mpirun() -> bool:
    """True in a process started by mpirun/mpiexec (from the launcher's environment)."""
    return any(v in os.environ for v in LAUNCHER_VARIABLES)


def launched_as_other_rank() -> bool:
    """True on the ranks other than 0 of a run started by mpirun (from the launcher's
    environment, before MPI is loaded)."""
    return launched_by_mpirun() and any(
        os.environ.get(name, "0") != "0" for name in ("PMI_RANK", "OMPI_COMM_WORLD_RANK", "PMIX_RANK"))


def world():
    """COMM_WORLD when this process is one of several MPI ranks, else None."""
    if not launched_by_mpirun():
        return None
    try:
        from mpi4py import MPI
    except ImportError as e:
        raise CaseError("started by mpirun, but mpi4py cannot be loaded: pip install 'sphillway[mpi]' (MPI from "
                        f"PyPI) or build mpi4py against the cluster's MPI ({e})") from None
    comm = MPI.COMM_WORLD
    return comm if comm.Get_size() > 1 else None


class Collective:
    """A wall-clock schedule decided by rank 0 for all ranks (each rank's own clock would
    make the ranks disagree on when to checkpoint or log, and the collective calls of a
    checkpoint would then wait for ever)."""

    def __init__(self, schedule, comm):
        self.inner, self.comm = schedule, comm

    @property
    def seconds(self):
        return getattr(self.inner, "seconds", None)

    def due(self, step: int, t: float) -> bool:
        mine = self.inner.due(step, t) if self.comm.Get_rank() == 0 else None
        return bool(self.comm.bcast(mine, root=0))

    def next_time(self, t: float) -> float:
        return self.inner.next_time(t)


class CollectiveStop:
    """A stop rule asked on every rank; the run stops on all of them when it stops on one
    (a Ctrl-C reaches the ranks at different steps)."""

    def __init__(self, rule, comm):
        self.rule, self.comm = rule, comm

    def check(self, sim):
        stops = [s for s in self.comm.allgather(self.rule.check(sim)) if s is not None]
        return stops[0] if stops else None
