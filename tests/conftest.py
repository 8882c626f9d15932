import numba
import numpy as np
import pytest

#: the test files that take longest (make test, 2-core VM): run first, so that with one
#: pytest-xdist worker a core (``--dist loadfile``) the others fill in around them; the CUDA
#: simulator check's subprocess alone takes a few minutes
LONGEST_FIRST = ("test_cuda_backend.py", "test_mpi.py", "test_integrators.py", "test_input_robustness.py",
                 "test_sweeps.py", "test_resume.py", "test_mdbc.py", "test_shifting.py", "test_inlet.py")


def pytest_collection_modifyitems(items):
    """Order the tests by :data:`LONGEST_FIRST` (the rest after them, as collected); every
    xdist worker sorts alike, as its scheduler requires."""
    rank = {name: k for k, name in enumerate(LONGEST_FIRST)}
    items.sort(key=lambda item: rank.get(item.path.name, len(rank)))

from sphillway.geometry import fill_rectangle
from sphillway.core.state import FLUID, Particles


@pytest.fixture
def fluid_patch():
    """An isolated 20 x 20 patch of fluid on a jittered lattice, random velocities."""
    def make(dx=0.01, seed=1, rho0=1000.0):
        rng = np.random.default_rng(seed)
        x, y = fill_rectangle(0.0, 0.0, 20 * dx, 20 * dx, dx)
        x = x + rng.uniform(-0.1, 0.1, x.size) * dx
        y = y + rng.uniform(-0.1, 0.1, y.size) * dx
        rho = rho0 * (1.0 + rng.uniform(-0.01, 0.01, x.size))
        p = Particles.create(x, y, rho, rho0 * dx * dx * np.ones(x.size), np.full(x.size, FLUID),
                             u=rng.normal(0, 1, x.size), v=rng.normal(0, 1, x.size))
        return p
    return make


@pytest.fixture
def one_thread():
    """One numba thread for the test (bitwise comparisons between runs)."""
    before = numba.get_num_threads()
    numba.set_num_threads(1)
    yield
    numba.set_num_threads(before)
