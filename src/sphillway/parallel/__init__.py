"""One run across many processes (MPI, mpi4py): the domain cut into slabs along the flow.

Work in progress (issue 15): :mod:`.decomposition` (slab bounds, the rebalancing rule, which
particles a rank sends as halo and which migrate) is in place and tested; the rank's stepper
and the gathered outputs follow (docs/mpi.md).
"""
