"""The parts a :class:`~sphillway.simulation.Simulation` attaches to its time loop, one
concept per module:

- :mod:`.outputs` — what a run records, each on its schedule: snapshots, the case's time
  series, gauges, the outlet log, user callbacks;
- :mod:`.stop_rules` — when a run ends: its end time, a step limit, a signal, steady flow;
- :mod:`.checkpointing` — the checkpoint a run continues from, and the last good state;
- :mod:`.progress` — the progress line (steps, simulated time, ETA);
- :mod:`.flow_watch` — a warning with the time and the place when fluid moves faster than
  weak compressibility allows (|u| > 0.3 c0);
- :mod:`.summary` — the step timing and ``summary.json``.

A new output or stop rule is one object passed to the simulation
(:meth:`~sphillway.simulation.Simulation.attach`), not a new branch in its loop.
"""
