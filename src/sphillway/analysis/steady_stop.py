"""Stop a run once its discharge hydrograph has settled (a steady-state stop).

Every ``check_every`` simulated seconds the record of the ``discharge`` gauge's mass-crossing
estimate so far is tested with the steady-window criterion of
:func:`~sphillway.analysis.steady.steady_window` (1 s block means within ``tolerance`` of
their mean, over at least a quarter of the record); once the steady window spans at least
``window`` seconds, and the outlet passes the same discharge over that window, block by
block (each of its 1 s rates within ``tolerance`` of the gauge's mean: the water on the chute
is no longer being stored or released; without this a spillway fed by an inlet stopped at
3.5 s, its crest steady long before its chute; a mean alone passes an outlet still rising
through the gauge's value), the run ends with status "finished" and ``summary.json`` records
``stop`` = the criterion, its settings and the window found. Off by default in
``sphillway run`` (``--steady-stop``), on by default in sweeps.
"""
from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from ..cases.params import STEADY_TOLERANCE, STEADY_WINDOW
from .discharge import outlet_block_rates, outlet_steady
from .steady import steady_window


@dataclass
class SteadyStop:
    tolerance: float = 0.05    # relative spread of the 1 s block means
    window: float = 3.0        # s of steady flow needed before stopping
    check_every: float = 0.5   # s of simulated time between checks
    gauge: str = "discharge"
    quantity: str = "q_mass"

    def __post_init__(self):
        STEADY_TOLERANCE.check(self.tolerance)
        STEADY_WINDOW.check(self.window)
        self._next = self.check_every

    def settled(self, samples: dict, t: float, outflow: list | None = None, rho0: float = 1000.0) -> dict | None:
        """The stop record once the flow is steady, else None (checked every check_every s);
        ``outflow``: the run's outlet records (t, mass_kg_per_m), None to skip the outlet test."""
        if t < self._next or self.gauge not in samples:
            return None
        self._next = t + self.check_every
        rec = samples[self.gauge]
        tt, q = np.asarray(rec["t"]), np.asarray(rec[self.quantity])
        if tt.size < 3:
            return None
        w = steady_window(tt, q, tol=self.tolerance)
        if not (w.steady and w.t1 - w.t0 >= self.window - 1e-9):
            return None
        q_out = None
        if outflow is not None:
            rates = outlet_block_rates(outflow, w.t0, w.t1, rho0)
            if not outlet_steady(rates, w.mean, self.tolerance):
                return None
            q_out = float(rates.mean())
        return {"reason": "steady", "t_stop_s": t, "window": w.as_dict(), "settings": self.settings(),
                "q_outlet_m2_per_s": q_out,
                "criterion": f"1 s block means of {self.gauge}.{self.quantity} within {100 * self.tolerance:g} % "
                             f"of their mean over a window of >= {self.window:g} s and >= 1/4 of the record"
                             + ("" if outflow is None else f", and the outlet's discharge in every 1 s block of "
                                f"the window within {100 * self.tolerance:g} % of it")}

    def settings(self) -> dict:
        return asdict(self)
