"""Two MPI ranks against one process (issue 15, in progress): the dam break after 300 steps
by tests/mpi_checks.py under ``mpirun -n 2``. The states must agree within
:data:`sphillway.backend_comparison.AGREEMENT` (a thousand times the CPU's own 1- against
2-thread round-off after 1,000 steps); measured 2026-12-16: 7.8e-14 dx in position, 1.7e-13
of the largest speed, 2.3e-15 rho0, dt sequences equal to 5e-16. A halo one list radius too
narrow on the Shepard filter's steps gave 6e-9 dx and 1.5e-8 (and fails here)."""
import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from sphillway.backend_comparison import AGREEMENT

pytest.importorskip("mpi4py")
HERE = Path(__file__).parent
MPIRUN = shutil.which("mpirun", path=str(Path(sys.executable).parent)) or shutil.which("mpirun")


@pytest.mark.skipif(MPIRUN is None, reason="no mpirun")
def test_two_ranks_step_the_dam_break_as_one_process_does():
    env = dict(os.environ, NUMBA_NUM_THREADS="1")
    done = subprocess.run([MPIRUN, "-n", "2", sys.executable, str(HERE / "mpi_checks.py")], env=env,
                          capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr[-3000:]
    r = json.loads(done.stdout.strip().splitlines()[-1])
    assert r["ranks"] == 2 and min(r["particles_per_rank"]) > 0.3 * sum(r["particles_per_rank"])
    assert r["same_particles"] and r["max_speed_m_per_s"] > 1.0  # the column collapsed
    for key, limit in AGREEMENT.items():
        assert r[key] < limit, (key, r)
