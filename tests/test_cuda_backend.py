"""The CUDA backend without a GPU: its kernels under numba's CUDA simulator agree with the
CPU backend to round-off (tests/cuda_sim_checks.py, run in a subprocess because the
simulator must be chosen before numba.cuda is imported), and a machine without a GPU,
driver or numba-cuda gets a clear error naming what is missing.

On a GPU the same script runs on the hardware (``scripts/gpu_check.sh`` writes its JSON);
``SPHILLWAY_CUDA_CHECKS=that.json pytest tests/test_cuda_backend.py`` then applies these
same assertions to the hardware's results instead of running the simulator."""
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from sphillway.backends import BackendError
from sphillway.cases import CaseError, build_preset
from sphillway.cases.casefile import case_template, load_case_file
from sphillway.simulation import Simulation

HERE = Path(__file__).parent
ON_HARDWARE = os.environ.get("SPHILLWAY_CUDA_CHECKS")  # the JSON of a run on a GPU, or None
SIMULATOR = "numba CUDA simulator (CPU)"


@pytest.fixture(scope="module")
def simulated():
    if ON_HARDWARE:
        return json.loads(Path(ON_HARDWARE).read_text())
    env = dict(os.environ, NUMBA_ENABLE_CUDASIM="1")
    # the two parts at once: the simulator is one Python thread at a time, much of it waiting on
    # its simulated threads' synchronisation (this file: 417 s with one process, 198 s with two,
    # 2-core VM, 2026-12-23)
    jobs = [subprocess.Popen([sys.executable, str(HERE / "cuda_sim_checks.py"), part], env=env,
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True) for part in ("schemes", "other")]
    out = {}
    for job in jobs:
        stdout, stderr = job.communicate(timeout=900)
        assert job.returncode == 0, stderr[-3000:]
        out.update(json.loads(stdout))
    return out


@pytest.mark.parametrize("scheme", ["all_terms", "mdbc", "predictor_corrector", "pec", "shifting"])
def test_cuda_kernels_match_cpu_backend(simulated, scheme):
    r = simulated["schemes"][scheme]
    assert (r["cuda_device"] != SIMULATOR) if ON_HARDWARE else (r["cuda_device"] == SIMULATOR)
    assert r["same_particles"], r
    assert r["cpu_removed"] == r["cuda_removed"] > 0  # the outlet removed the same fluid
    assert r["relative_time_difference"] < 1e-12  # the same dt sequence
    # round-off of sums taken in a different order: 1e-15 measured
    assert r["position_over_dx"] < 1e-10
    assert r["velocity_over_max_speed"] < 1e-10
    assert r["density_over_rho0"] < 1e-12
    assert r["max_speed_m_per_s"] > 0.3  # the flow moved (the paddle and the initial shear)
    assert r["agree"]  # compare-backends' own verdict


def test_cuda_mdbc_walls_take_the_fluid_density(simulated):
    """With mDBC the floor under the water is denser than the water's lowest row (the
    density rising with depth continued into the wall; a DBC wall stays near rho0, below
    that row): the extrapolation ran on the device."""
    assert simulated["mdbc_floor_over_bottom_row"] > 1.0
    assert simulated["mdbc_floor_over_bottom_row"] == pytest.approx(simulated["mdbc_floor_over_bottom_row_cpu"],
                                                                     rel=1e-12)


@pytest.mark.parametrize("variant", ["inlet", "inlet_power_mls", "inlet_meireles_matos"])
def test_cuda_inlet_matches_cpu_backend(simulated, variant):
    """The inlet-fed channel and Meireles-Matos spillway, the inlet's update on the device
    (issue 29): buffer particles as fluid in the kernels, columns converted and created, the
    level probed and filtered; the same particles (the new ones numbered alike) and the same
    state, with the fluid profile and hydrostatic buffer (the defaults) and, on the channel, with
    the power law and the MLS density."""
    r = simulated[variant]
    assert r["same_particles"], r
    assert r["relative_time_difference"] < 1e-12
    assert r["position_over_dx"] < 1e-10 and r["velocity_over_max_speed"] < 1e-10
    assert r["density_over_rho0"] < 1e-12 and r["agree"]


@pytest.mark.parametrize("variant", ["inlet", "inlet_power_mls", "inlet_meireles_matos"])
def test_cuda_inlet_ledger_and_rows_equal_the_cpus(simulated, variant):
    """What the inlet booked and where it stands after the steps: the particles fed and their
    mass (kg/m), the back-flow, the next id, the level and its probe time, the rows' speeds,
    phases and profile, equal to round-off (the CUDA run's rows copied back by the summary)."""
    ledger = simulated["inlet_ledger"] if variant == "inlet" else simulated[variant]["ledger"]
    cpu, gpu = ledger["cpu"], ledger["cuda"]
    assert gpu["count_in"] == cpu["count_in"] > 0  # columns crossed the line in the steps
    assert gpu["count_back"] == cpu["count_back"] and gpu["next_pid"] == cpu["next_pid"]
    assert gpu["mass_in"] == pytest.approx(cpu["mass_in"], rel=1e-13)
    assert gpu["mass_back"] == pytest.approx(cpu["mass_back"], rel=1e-13, abs=1e-15)
    assert gpu["level"] == pytest.approx(cpu["level"], rel=1e-13) and gpu["probed_at"] == pytest.approx(cpu["probed_at"], rel=1e-12)
    for row in ("row_u", "shift", "shape"):
        assert gpu[row] == pytest.approx(cpu[row], rel=1e-11, abs=1e-14), row
    assert any(u > 0 for u in gpu["row_u"])


def test_the_flow_watchs_figures_are_reduced_on_the_device(simulated):
    """The fluid count and the fastest fluid particle (speed, place, density) the flow watch and
    the progress line read: on the GPU a reduction copying five numbers, equal to the CPU's
    from the state (the speed to round-off, the same particle)."""
    cpu, gpu = simulated["fastest_fluid"]["cpu"], simulated["fastest_fluid"]["cuda"]
    assert gpu[0] == cpu[0] > 0
    assert gpu[1] == pytest.approx(cpu[1], rel=1e-10) and gpu[1] > 0.1
    assert gpu[2:] == pytest.approx(cpu[2:], rel=1e-10)


def test_cuda_inlet_run_resumes_bitwise(simulated):
    """An inlet run checkpointed and resumed on the CUDA backend (the inlet's rows copied back
    into the checkpoint, up again at the resume) ends bitwise where the run in one go does."""
    r = simulated["inlet_resume"]
    assert r["bitwise_equal"] and r["inlet_equal"], r
    assert r["count_in"][0] == r["count_in"][1] > 0


def test_cuda_instabilities_keep_the_last_good_state(simulated):
    nan, escape, collapse = simulated["nan"], simulated["escape"], simulated["dt_collapse"]
    assert "non-finite state" in nan["error"]
    assert "escaped through a wall" in escape["error"] and escape["pid"] == 123456
    assert "x=-0.3 m" in escape["error"]
    assert "time step collapsed" in collapse["error"] and "(floor 1 s)" in collapse["error"]
    for r in (nan, escape, collapse):
        assert r["status"] == "unstable" and r["last_good_finite"]
        assert r["last_good_step"] == r["failed_step"] - 1


def test_cuda_resume_continues_bitwise(simulated):
    assert simulated["resume"]["backend"] == "cuda"
    assert simulated["resume"]["bitwise_equal"]


def test_a_step_moves_only_its_status_and_the_paddle_velocity(simulated):
    """The whole step stays on the device: per step one read (dt, outflow, first bad
    particle) and one write (the moving walls' velocities), nothing else."""
    assert simulated["transfers_per_step"] == {"to_host": 1.0, "to_device": 1.0}


def test_an_inlet_step_copies_its_status_block_only(simulated):
    """The inlet's update runs on the device (issue 29): an inlet step reads its status block
    (the step's dt, outflow and checks, the inlet's level, probe time and ledger) and copies
    nothing else either way (before: the whole state down and up, 25 copies a step)."""
    assert simulated["transfers_per_step_inlet"] == {"to_host": 1.0, "to_device": 0.0}


def test_inlet_steps_come_in_queues_read_once_and_equal_the_cpus(simulated):
    """Issue 29 item 2: with nothing asking between them (the series every 2 ms the only output),
    the CUDA run's steps come in queues the device ends where dt lands on the next series time
    (the clock on the device: dt, time, ab3's step sizes, the particle count), each queue read
    once (its status block, with every step's record) and copying nothing else either way; the
    run equal to the CPU's: the same steps, dt sequence, series times and fed particles, the
    state to round-off."""
    r = simulated["queued_inlet"]
    first, *queues = r["queues"]
    assert first["most"] == 1  # the run's first step alone (its wall time is the compilation)
    assert len(queues) >= 2 and all(q["done"] > 1 for q in queues), r["queues"]
    assert sum(q["done"] for q in r["queues"]) == r["steps"][1] == r["steps"][0] == 13
    assert all(q["to_host"] == 1 and q["to_device"] == 0 and not q["failed"] for q in queues), queues
    assert r["series_t"][0] == r["series_t"][1] == [0.0, 0.002, 0.004, 0.006]  # landed on, as on the CPU
    assert r["t"][1] == r["t"][0]
    assert r["largest_dt_difference"] < 1e-12 * r["t"][0]
    assert r["count_in"][1] == r["count_in"][0] > 0  # columns crossed the line within the queues
    assert r["same_particles"], r
    assert r["position_over_dx"] < 1e-10 and r["velocity_over_max_speed"] < 1e-10 and r["density_over_rho0"] < 1e-12


def test_a_bad_step_inside_a_queue_is_reported_with_its_step_time_and_place(simulated):
    """A particle leaving the domain in the second step of a queue: the queue stops there, the
    error names the particle and its place beyond the edge, the run's step is the bad one and
    the last good state is the step before it (inside the domain), as with one step a read."""
    r = simulated["escape_in_a_queue"]
    assert r["error"] and "escaped through a wall" in r["error"] and r["pid"] == 424242
    assert r["x"] < r["edge"] < r["x_last_good"]
    failing = r["queues"][-1]
    assert failing["failed"] and failing["most"] == 2 and failing["done"] == 1, r["queues"]
    assert r["failed_step"] == failing["step"] + 2 == 4 and r["last_good_step"] == 3
    assert r["status"] == "unstable"


def test_gpu_benchmark_runs_on_the_simulator(simulated):
    rows = simulated["bench"]["dam_break"]
    # each size in both pair arithmetics, then the middle size with a status read after every step
    assert [(r["precision"], r["steps_per_read"]) for r in rows] == [("float64", 16), ("float32", 16), ("float32", 1)]
    for row in rows:
        assert row["steps"] == 2 and row["particles"] > 250
        assert row["particle_steps_per_s"] == pytest.approx(row["particles"] * row["steps"] / row["wall_s"], rel=1e-3)


def test_the_kernel_probe_times_every_launch_of_an_inlet_step(simulated):
    """scripts/gpu_probe.py (gpu_check.sh phase 05, issue 29's "the inlet case's share"), on the
    inlet-fed Meireles-Matos case: every kernel a step launches is timed once a step, the
    inlet's among them; the clock's two, the sort's seven and the one stage of ab3 (its
    per-particle terms fused into the gather: no launch of their own with the presets' scheme)."""
    r = simulated["kernel_probe"]
    steps, launches = r["timed_steps"], r["launches"]
    every_step = ["clock_begin", "clock_end", "cell_keys", "scan_blocks", "scan_totals", "add_offsets", "place",
                  "sort_cells", "gather", "corrector"] + [f"inlet_{k}" for k in (
                      "rows", "convert", "probe", "level", "above", "speeds", "mark", "append", "set_buffer")]
    assert {k: launches[k] for k in every_step} == {k: steps for k in every_step}, launches
    assert launches["particle_terms"] == launches["predictor"] == launches["inlet_mls"] == 0
    assert r["has_inlet_share"]


def _gpu_here() -> bool:
    try:
        from numba import cuda
        return cuda.is_available()
    except ImportError:
        return False


@pytest.mark.skipif(_gpu_here(), reason="this machine has a GPU")
def test_run_without_gpu_names_what_is_missing(tmp_path):
    done = subprocess.run([sys.executable, "-m", "sphillway.cli", "run", "dam-break", "--dx", "0.05",
                           "--t-end", "0.01", "--backend", "cuda", "--out", str(tmp_path / "r")],
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 2
    assert "backend 'cuda': no usable NVIDIA GPU here" in done.stderr
    assert "driver" in done.stderr and "--backend cpu" in done.stderr
    assert "Traceback" not in done.stderr
    assert not (tmp_path / "r").exists()  # nothing started
    bench = subprocess.run([sys.executable, "-m", "sphillway.cli", "bench", "--backend", "cuda",
                            "--skip-without-gpu"], capture_output=True, text=True, timeout=300)
    assert bench.returncode == 0 and "GPU benchmark: not measured (backend 'cuda'" in bench.stdout


def test_missing_numba_cuda_is_named(monkeypatch):
    import numba

    from sphillway.backends.cuda_device import require_cuda
    monkeypatch.delattr(numba, "cuda", raising=False)
    monkeypatch.setitem(sys.modules, "numba.cuda", None)
    with pytest.raises(BackendError, match=r"needs the numba-cuda package.*pip install 'sphillway\[cuda\]'"):
        require_cuda()


def test_backend_in_case_files_and_api(tmp_path):
    text = case_template("dam-break")
    assert '[run]' in text and 'backend = "cpu"' in text
    path = tmp_path / "case.toml"
    path.write_text(text.replace('backend = "cpu"', 'backend = "cuda"'))
    assert load_case_file(path, dx=0.05).backend == "cuda"
    path.write_text(text.replace('backend = "cpu"', 'backend = "gpu"'))
    with pytest.raises(CaseError, match=r"backend = 'gpu': allowed 'cpu' or 'cuda'"):
        load_case_file(path, dx=0.05)
    path.write_text(text.replace('backend = "cpu"', 'backends = "cpu"'))
    with pytest.raises(CaseError, match="backend"):
        load_case_file(path, dx=0.05)
    with pytest.raises(ValueError, match=r"backend = 'tpu': allowed 'cpu' or 'cuda'"):
        Simulation(build_preset("dam-break", dx=0.05, t_end=0.01), backend="tpu")
    sim = Simulation(build_preset("dam-break", dx=0.05, t_end=0.002), snapshots=False)
    assert sim.run()["backend"] == "cpu"


def _nvvm_here() -> bool:
    try:
        from numba.cuda.cudadrv import nvvm
        return nvvm.is_available()
    except ImportError:
        return False


def test_the_gpus_gauges_read_their_rows_only_and_equal_the_cpus(simulated):
    """Every gauge of the inlet-fed Meireles-Matos case sampling every step (issue 29 item 2:
    the GPU copies the 8 rows the gauges read, not the state): the samples equal the CPU's to
    round-off (in 1.5 ms the water has not reached the crest: the levels are what read)."""
    r = simulated["gauges"]
    assert r["same_shape"] and r["samples"] == 5, r  # t = 0 and after each of the 4 steps
    assert {"reservoir/elevation", "free_surface/elevation"} <= set(r["read"]), r
    assert r["largest_relative_difference"] < 1e-9, r


def test_the_comparisons_include_walls_the_kernels_skip(simulated):
    """Wall particles with no fluid in their 3 x 3 cells skip the cell walk (issue 29 item 3);
    the tiny tank has such walls (its upper side walls, above the water), so the comparisons
    with the CPU above run the skip, as well as walls that take the fluid's pairs."""
    r = simulated["dry_walls"]
    assert 0 < r["dry"] < r["walls"], r


def test_cuda_float32_pair_arithmetic_is_as_close_to_float64_as_the_cpus(simulated):
    """pair_precision = "float32" on the CUDA kernels (issue 29 item 3), the presets' scheme on the
    tiny tank: against the CPU's float32 variant and against the CPU's float64 run, the CUDA
    float32 state is no further from float64 than the CPU's float32 variant is (within a factor
    of 10: the two round in the same places and sum in another order and precision), and it
    does compute in float32 (further from float64 than float64 round-off)."""
    r = simulated["float32"]
    assert r["same_particles"] and r["cpu_removed"] == r["cuda_removed"] > 0
    assert r["relative_time_difference"] < 1e-5  # dt from float32 signal speeds
    cpu, cuda = r["cpu_vs_cpu_float64"], r["cuda_vs_cpu_float64"]
    for key in ("position_over_dx", "velocity_over_max_speed", "density_over_rho0"):
        assert cuda[key] <= 10.0 * cpu[key] + 1e-12, (key, cuda[key], cpu[key])
        assert r[key] <= 10.0 * cpu[key] + 1e-12, (key, r[key], cpu[key])
    assert cuda["velocity_over_max_speed"] > 1e-12 and cpu["velocity_over_max_speed"] > 1e-12  # float32 at work


@pytest.mark.skipif(not _nvvm_here(), reason="libnvvm (pip install 'sphillway[cuda]') is not installed")
def test_every_kernel_compiles_for_the_gpu():
    """The real CUDA target compiles every kernel of a step (PTX for compute capability 9.0)
    with the argument types the stepper launches it with (tests/cuda_ptx_checks.py)."""
    done = subprocess.run([sys.executable, str(HERE / "cuda_ptx_checks.py")], capture_output=True,
                          text=True, timeout=600)
    assert done.returncode == 0, done.stderr[-3000:]
    compiled = json.loads(done.stdout)
    expected = {"cell_keys", "scan_blocks", "scan_totals", "add_offsets", "place", "sort_cells",
                "gather", "shepard", "particle_terms", "mdbc", "kept_predictor", "clock_begin",
                "clock_end"} | {
                    f"corrector[{scheme}]" for scheme in ("all_terms", "mdbc", "predictor_corrector", "pec",
                                                          "shifting", "float32")} | {
                    f"predictor[{scheme}]" for scheme in ("predictor_corrector", "pec")} | {  # (ab3 has one stage)
                    # the inlet's update on the device (issue 29), on the channel's scheme, with each profile's and
                    # buffer density's branches (the MLS fit only where the buffer takes it), and the blocks' growth
                    f"corrector[inlet_{v}]" for v in ("fluid", "power_mls")} | {
                    f"inlet_{k}[{v}]" for k in ("rows", "convert", "probe", "level", "above", "speeds", "mark",
                                                "append", "set_buffer") for v in ("fluid", "power_mls")} | {
                    "inlet_mls[power_mls]", "copy_columns", "block_fastest", "fastest"}
    assert set(compiled) == expected
    for name, ptx in compiled.items():  # a kernel compiled whole: an entry point taking every launch argument
        # (a device array is several PTX parameters: data pointer, shape, strides...)
        assert ptx["entry"] and ptx["returns"] and ptx["params"] >= ptx["arguments"], (name, ptx)
