"""Output files: HDF5 particle snapshots, VTK (.vtu + .pvd) for ParaView, CSV series,
JSON summary. Solving and analysis meet only through these files."""
