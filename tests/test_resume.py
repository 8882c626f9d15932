"""Long runs never lose work: checkpoints, resume, Ctrl-C, kill -9. A resumed run matches
an uninterrupted one bitwise with one thread."""
import json
import signal
import subprocess
import sys
import time

import h5py
import numpy as np
import pytest

from sphillway.cases import build_preset
from sphillway.core.schedules import IterationInterval
from sphillway.simulation import Simulation

#: the killed run: 200 particles, 24,000 steps (~5 CPU-s of stepping after the ~8 s compile), so that a
#: kill 1 s after the first checkpoint lands mid-run (at 3 s, 0.7 CPU-s of stepping, it could finish first)
T_END = 20.0
ARGS = ["run", "hydrostatic-tank", "--dx", "0.05", "--t-end", str(T_END), "--threads", "1"]


def _final(sim):
    p = sim.model.particles
    order = np.argsort(p.pid)
    return {k: a[order] for k, a in p.arrays().items()}


def test_paused_and_resumed_run_is_bitwise_identical(tmp_path, one_thread):
    ref = Simulation(build_preset("dam-break", dx=0.05, t_end=0.1))
    ref.run()
    a = Simulation(build_preset("dam-break", dx=0.05, t_end=0.1), out_dir=tmp_path,
                   checkpoint_every=IterationInterval(25))
    first = a.run(stop_step=137)
    assert first["status"] == "paused"
    b = Simulation.resume(tmp_path)
    assert b.step == 137
    summary = b.run()
    assert summary["status"] == "finished" and b.step == ref.step
    # the run's cost is both parts' (the checkpoint carries the first's), not the last one's
    assert summary["cpu_s"] == pytest.approx(first["cpu_s"] + summary["continuation_cpu_s"], rel=1e-9)
    assert summary["wall_s"] > first["wall_s"] and 0 < summary["continuation_cpu_s"] < summary["cpu_s"]
    got, want = _final(b), _final(ref)
    for k in want:
        assert np.array_equal(got[k], want[k]), k
    assert [r["t"] for r in b.series_rows] == [r["t"] for r in ref.series_rows]
    assert b.series_rows == ref.series_rows


def _wait_for(path, timeout=120.0):
    t0 = time.time()
    while not path.exists():
        assert time.time() - t0 < timeout, f"{path} never appeared"
        time.sleep(0.2)


def _cli(args, **kw):
    return subprocess.run([sys.executable, "-m", "sphillway.cli", *args], capture_output=True, text=True, **kw)


def test_kill_9_then_resume_matches_uninterrupted(tmp_path):
    ref_dir, run_dir = tmp_path / "ref", tmp_path / "killed"
    r = _cli(ARGS + ["--no-snapshots", "--out", str(ref_dir)])
    assert r.returncode == 0, r.stderr
    proc = subprocess.Popen([sys.executable, "-m", "sphillway.cli", *ARGS, "--no-snapshots",
                             "--checkpoint-every", "0.3", "--out", str(run_dir)],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    _wait_for(run_dir / "checkpoint.h5")
    time.sleep(1.0)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    with h5py.File(run_dir / "checkpoint.h5") as f:  # the kill left a usable checkpoint
        t_killed = json.loads(f.attrs["state"])["t"]
    assert 0.0 < t_killed < T_END
    r = _cli(["resume", str(run_dir), "--threads", "1"])
    assert r.returncode == 0, r.stderr
    ref = json.loads((ref_dir / "summary.json").read_text())
    got = json.loads((run_dir / "summary.json").read_text())
    assert got["steps"] == ref["steps"] and got["simulated_time_s"] == ref["simulated_time_s"]
    assert (run_dir / "series.csv").read_text() == (ref_dir / "series.csv").read_text()


def test_ctrl_c_writes_checkpoint_and_exits_cleanly(tmp_path):
    out = tmp_path / "c"
    # t_end far beyond what 8 s can reach (the tank runs ~8 simulated s a wall second here once
    # compiled: 50 s of it finished before the signal on a warm numba cache)
    proc = subprocess.Popen([sys.executable, "-m", "sphillway.cli", "run", "hydrostatic-tank", "--dx", "0.05",
                             "--t-end", "2000", "--no-snapshots", "--out", str(out)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    _wait_for(out)  # the folder appears when the run starts
    time.sleep(8.0)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err
    assert "continue with: sphillway resume" in err
    s = json.loads((out / "summary.json").read_text())
    assert s["status"] == "interrupted" and s["simulated_time_s"] > 0
    assert (out / "checkpoint.h5").exists()


def test_resume_without_checkpoint_is_a_clear_error(tmp_path, capsys):
    from sphillway.cli import main
    assert main(["resume", str(tmp_path)]) == 2
    assert "holds no sphillway run" in capsys.readouterr().err
    (tmp_path / "run.json").write_text('{"case_digest": "0"}')  # a run folder that has no checkpoint yet
    assert main(["resume", str(tmp_path)]) == 2
    assert "no checkpoint.h5" in capsys.readouterr().err


class _PeakSpeed:
    """A user's output, one object: the largest fluid speed every 0.05 s, kept by the
    checkpoint, written to peak_speed.csv."""
    at_checkpoints = False

    def __init__(self):
        from sphillway.core.schedules import TimeInterval
        self.schedule = TimeInterval(0.05)
        self.rows = []

    def open(self, sim):
        pass

    def record(self, sim):
        p = sim.particles
        fluid = p.kind == 0
        self.rows.append([sim.t, float(np.max(np.hypot(p.u[fluid], p.v[fluid])))])

    def state(self):
        return {"peak_speed_rows": self.rows, "peak_speed_next": self.schedule.next_time(0.0)}

    def datasets(self):
        return {}

    def restore(self, state, checkpoint):
        self.rows = [list(r) for r in state["peak_speed_rows"]]
        self.schedule.set_next(state["peak_speed_next"])

    def write(self, out_dir, stamp):
        np.savetxt(out_dir / "peak_speed.csv", np.array(self.rows), delimiter=",", header="t,speed")


def test_an_output_of_the_users_own_is_recorded_checkpointed_and_continued(tmp_path, one_thread):
    """Paused at step 40 and resumed, the user's output holds the same rows as in one
    uninterrupted run: the record, the checkpoint and the continuation go through the one object."""
    whole = Simulation(build_preset("dam-break", dx=0.05, t_end=0.3), out_dir=tmp_path / "whole", snapshots=False)
    whole.attach(_PeakSpeed())
    whole.run()
    part = Simulation(build_preset("dam-break", dx=0.05, t_end=0.3), out_dir=tmp_path / "part", snapshots=False)
    part.attach(_PeakSpeed())
    assert part.run(stop_step=40)["status"] == "paused"
    again = Simulation.resume(tmp_path / "part")
    again.attach(_PeakSpeed())
    again.run()
    rows_whole = np.loadtxt(tmp_path / "whole" / "peak_speed.csv", delimiter=",")
    rows_part = np.loadtxt(tmp_path / "part" / "peak_speed.csv", delimiter=",")
    assert rows_whole.shape == (7, 2) and np.allclose(rows_whole[:, 0], np.arange(7) * 0.05)
    assert np.array_equal(rows_whole, rows_part)
    assert rows_whole[-1, 1] > rows_whole[0, 1] + 1.0  # the collapsing column speeds up


def test_a_stop_rule_of_the_users_own_ends_the_run_with_its_record(tmp_path):
    from sphillway.run.stop_rules import Stop

    class FrontReached:
        def __init__(self):
            self.seen = []

        def check(self, sim):
            p = sim.particles
            self.seen.append(float(p.x[p.kind == 0].max()))
            return Stop("finished", {"reason": "front at 1.5 m", "front_m": self.seen[-1]}) if self.seen[-1] >= 1.5 else None
    rule = FrontReached()
    sim = Simulation(build_preset("dam-break", dx=0.05, t_end=1.0), out_dir=tmp_path, snapshots=False)
    sim.add_stop_rule(rule)
    summary = sim.run()
    assert summary["status"] == "finished" and summary["stop"]["reason"] == "front at 1.5 m"
    # asked before every step (and once before the first), it ended the run at the first step past 1.5 m
    assert len(rule.seen) == summary["steps"] + 1 and max(rule.seen[:-1]) < 1.5 <= rule.seen[-1]
    assert json.loads((tmp_path / "summary.json").read_text())["stop"]["front_m"] == rule.seen[-1]
