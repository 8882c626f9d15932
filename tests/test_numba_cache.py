"""The numba compile cache follows the source (sphillway.io.numba_cache): numba keys a cached
function on its own file only, so a change to an inlined callee in another module would run
stale machine code; any change to the package's source removes the cache files."""
import os

from sphillway.io.numba_cache import STAMP, purge_stale


def _tree(tmp_path):
    (tmp_path / "a.py").write_text("x = 1\n")
    (tmp_path / "sub").mkdir()
    (tmp_path / "sub" / "b.py").write_text("y = 2\n")
    cache = tmp_path / "sub" / "__pycache__"
    cache.mkdir()
    files = [cache / "b.f-12.py311.nbi", cache / "b.f-12.py311.1.nbc"]
    for f in files:
        f.write_bytes(b"compiled")
    return files


def test_a_source_change_anywhere_removes_every_cache_file(tmp_path):
    files = _tree(tmp_path)
    assert purge_stale(tmp_path) == 2  # never stamped: the cache's origin is unknown
    assert not any(f.exists() for f in files) and (tmp_path / "__pycache__" / STAMP).exists()
    for f in files:  # numba compiles again
        f.write_bytes(b"compiled")
    assert purge_stale(tmp_path) == 0  # nothing changed: the cache stays
    assert all(f.exists() for f in files)
    a = tmp_path / "a.py"  # an edit to another module than the cached one's
    os.utime(a, ns=(a.stat().st_atime_ns, a.stat().st_mtime_ns + 1_000_000))
    assert purge_stale(tmp_path) == 2
    assert not any(f.exists() for f in files)


def test_the_package_is_stamped_on_import():
    import sphillway
    from pathlib import Path
    root = Path(sphillway.__file__).parent
    assert purge_stale(root) == 0  # the import stamped the tree as it is


CACHED_PASSES = r"""
import gc, json
from numba.core.registry import CPUDispatcher
from sphillway.cases import build_preset
from sphillway.physics.kernels import CUBIC
from sphillway.simulation import Simulation
from sphillway.solver.scheme import Scheme
scheme = Scheme.standard(0.05).with_(kernel=CUBIC, boundary="mdbc", mdbc_slip="no-slip")  # Shepard every 30 steps
case = build_preset("meireles-matos", dx=0.025, inflow="inlet", inlet_density="mls", scheme=scheme)
Simulation(case, snapshots=False, progress_seconds=1e9).run(stop_step=31)
names = {"compiled_rates.<locals>.rates": "rates", "make_mdbc.<locals>.wall_densities": "mdbc",
         "make_shepard.<locals>.shepard": "shepard", "make_mls_density.<locals>.mls_density": "mls_density",
         "_make_kernel_average.<locals>.average": "kernel_average"}
out = {}
for d in gc.get_objects():
    name = d.py_func.__qualname__.split("[")[0] if isinstance(d, CPUDispatcher) else None  # name[variant]
    if name in names:
        out[names[name]] = {"hits": sum(d.stats.cache_hits.values()), "misses": sum(d.stats.cache_misses.values())}
print(json.dumps(out))
"""


def test_every_compiled_pass_is_loaded_from_the_cache_by_the_next_process(tmp_path):
    """The passes built by factories (rates, mDBC, Shepard, the inlet's MLS density, the kernel
    average) are cached on disk: a second process compiles none of them. A factory whose
    closure holds a dispatcher (its pickle carries a per-process id, which numba's cache keys
    on) compiled anew in every process: 7 s for the rates pass, most of a small test's time."""
    import json
    import subprocess
    import sys
    script = tmp_path / "passes.py"
    script.write_text(CACHED_PASSES)
    runs = [subprocess.run([sys.executable, str(script)], capture_output=True, text=True, timeout=600,
                           env=dict(os.environ, NUMBA_NUM_THREADS="1")) for _ in range(2)]
    assert all(r.returncode == 0 for r in runs), runs[-1].stderr[-2000:]
    second = json.loads(runs[1].stdout.strip().splitlines()[-1])
    assert set(second) == {"rates", "mdbc", "shepard", "mls_density", "kernel_average"}
    for name, stats in second.items():
        assert stats["hits"] > 0 and stats["misses"] == 0, (name, stats)


def test_each_variant_of_a_pass_has_a_cache_index_of_its_own():
    """Two variants of one factory (the rates pass with and without shifting) are cached under
    two names, so two processes compiling them at once never share an index whose data files
    they could take from each other (sphillway.core.compiled)."""
    from sphillway.physics.kernels import WENDLAND
    from sphillway.physics.rates import compiled_rates
    a = compiled_rates(WENDLAND.code, True, True, False, True, False, True, True, 0.0, True, False)
    b = compiled_rates(WENDLAND.code, True, True, False, True, False, True, True, 0.0, False, False)
    assert a.py_func.__qualname__ != b.py_func.__qualname__
    assert a.py_func.__qualname__.startswith("compiled_rates.<locals>.rates[kernel0-")
    assert a._cache._cache_file._index_name != b._cache._cache_file._index_name
