"""The key results a run's ``summary.json`` keeps (``results``), by what the case measures:

- two discharge sections (``discharge`` and ``discharge_downstream``, the channel): the
  steady q at both and the flatness of the surface (:func:`~.channel.channel_summary`);
- a ``discharge`` gauge and a target q (the spillways): q in the steady window by the gauge's
  two estimates and the outlet (:func:`~.discharge.discharge_summary`);
- otherwise none (the dam break and the tanks keep their time series).

Computed from the run's records (gauge samples, outlet log), as ``sphillway report`` does
from the saved files, so the case itself holds no results code.
"""
from __future__ import annotations

from .channel import channel_summary
from .discharge import discharge_summary


def key_results(parameters: dict, samples: dict, outflow_rows: list, rho0: float) -> dict | None:
    """``parameters``: the case's; ``samples``: the gauges' records by name; ``outflow_rows``:
    the outlet log (t, mass_kg_per_m, ...); rho0 (kg/m^3)."""
    outflow = {k: [r[k] for r in outflow_rows] for k in ("t", "mass_kg_per_m")}
    if "discharge" not in samples or "q_target_m2_per_s" not in parameters:
        return None
    if "discharge_downstream" in samples:
        return channel_summary(samples, parameters, outflow, rho0)
    return discharge_summary(samples["discharge"], parameters["q_target_m2_per_s"], outflow, rho0)
