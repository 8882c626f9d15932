"""The dam-break front's bands against Koshizuka & Oka (1996), shared by the validation
tests (tests/test_validation.py states where they come from)."""
import numpy as np

from sphillway.core.reference import front_deviation, ritter_front


def assert_front_in_the_experiments_bands(sim) -> np.ndarray:
    """The front of a finished dam-break run (column 1 m x 2 m, to T > 2.7): |dev| <= 2 % at
    T = 0.38, 5-15 % ahead at T = 0.77-1.54, 10-23 % ahead at T = 1.94-2.72, never ahead of
    Ritter's inviscid dry-bed solution. Returns the deviations."""
    t = np.array([r["t"] for r in sim.series_rows])
    front = np.array([r["front_x"] for r in sim.series_rows])
    T, dev = front_deviation(t, front, 1.0)
    assert T.max() > 2.7
    assert abs(dev[0]) <= 0.02, dev
    middle, late = (T > 0.5) & (T < 1.7), T >= 1.7
    assert middle.sum() == 3 and late.sum() == 3
    assert np.all((dev[middle] >= 0.05) & (dev[middle] <= 0.15)), dev
    assert np.all((dev[late] >= 0.10) & (dev[late] <= 0.23)), dev
    assert np.all(front - 1.0 <= ritter_front(t, 2.0) + 0.02)
    return dev
