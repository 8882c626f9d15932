"""The MPI benchmark (issue 15): one case of >= 200k particles stepped by 1 rank x 1 thread,
1 rank x 2 threads and 2 ranks x 1 thread (interleaved, ``--repeat`` times, the best of each
kept), the share of a 2-rank step spent on messages and rebalancing, and the projection of
the case's full run onto 16, 48 and 256 cores (:mod:`sphillway.parallel.projection`).

    .venv/bin/python scripts/mpi_benchmark.py [--case dahua-45 --dx 0.004 --steps 20]
        [--json benchmarks/mpi_DATE.json]
    .venv/bin/python scripts/mpi_benchmark.py --measured benchmarks/mpi_DATE.json   # the projection again

Pause other work on the machine first: the three configurations share its two cores.
"""
from __future__ import annotations

import argparse
import datetime
import json
import os
import pickle
import shutil
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve()
PAPER_DAYS = (20.0, 26.0)  # Gu et al. 2017 §5: the Dahua runs on 48 cores, 20 s simulated
CORES = (16, 48, 256)


def build(args):
    from sphillway.cases import build_preset
    options = dict(dx=args.dx, t_end=args.t_end) | ({"inflow": "inlet"} if args.inlet else {})
    return build_preset(args.case, **options)


def drive(stepper, case, warmup: int, steps: int) -> dict:
    """Step ``warmup`` steps (the first compiles), then ``steps`` timed ones."""
    dt = case.scheme.cfl * stepper.h / case.eos.c0
    t = 0.0
    for k in range(warmup + steps):
        if k == warmup:
            wall0, cpu0 = time.perf_counter(), time.process_time()
            timers0 = dict(getattr(stepper, "timers", {}))
            halo0 = getattr(stepper, "halo_received", 0)
        dt_next, _, _ = stepper.step(k, t, dt, t + dt, 1e-3 * dt)
        t += dt
        dt = dt_next
    out = {"wall_s": time.perf_counter() - wall0, "cpu_s": time.process_time() - cpu0, "steps": steps,
           "particles": stepper.count}
    if timers0:
        out["timers_s"] = {k: v - timers0[k] for k, v in stepper.timers.items()}
        out["halo_received"] = stepper.halo_received - halo0
        out["rebalances"] = stepper.rebalances
        out["own"] = stepper.own.n
    return out


def worker(args) -> int:
    """One configuration; prints one JSON line (rank 0)."""
    import numba
    from sphillway.backends.cpu import CpuStepper
    from sphillway.parallel.comm import world
    comm = world()
    case = build(args)
    if comm is None:
        stepper = CpuStepper(case.particles, case.scheme, case.eos, case.dx, case.boundaries)
        r = drive(stepper, case, args.warmup, args.steps)
        tiny = build_tiny()
        small = CpuStepper(tiny.particles, tiny.scheme, tiny.eos, tiny.dx, tiny.boundaries)
        r["tiny"] = drive(small, tiny, 3, 200)
        print(json.dumps({"ranks": 1, "threads": numba.get_num_threads(), **r}))
        return 0
    from sphillway.parallel.stepper import RankStepper
    stepper = RankStepper(case.particles, case.scheme, case.eos, case.dx, case.boundaries, comm)
    r = drive(stepper, case, args.warmup, args.steps)
    sample = stepper.own.take(np.arange(min(1000, stepper.own.n)))
    r["bytes_per_particle"] = len(pickle.dumps(sample, protocol=pickle.HIGHEST_PROTOCOL)) / sample.n
    ranks = comm.gather(r, root=0)
    if comm.Get_rank() == 0:
        print(json.dumps({"ranks": comm.Get_size(), "threads": numba.get_num_threads(), "per_rank": ranks,
                          "wall_s": max(q["wall_s"] for q in ranks), "steps": r["steps"],
                          "particles": r["particles"]}))
    return 0


def build_tiny():
    """A case of a few hundred particles: its step time is the cost that does not scale."""
    from sphillway.cases import build_preset
    return build_preset("dam-break", dx=0.1, t_end=10.0)


def launch(args, ranks: int, threads: int) -> dict:
    env = dict(os.environ, NUMBA_NUM_THREADS=str(threads))
    cmd = [sys.executable, str(HERE), "--worker", "--case", args.case, "--dx", str(args.dx), "--steps",
           str(args.steps), "--warmup", str(args.warmup)] + (["--inlet"] if args.inlet else [])
    if ranks > 1:
        mpirun = shutil.which("mpirun", path=str(Path(sys.executable).parent)) or shutil.which("mpirun")
        cmd = [mpirun, "-n", str(ranks)] + cmd
    done = subprocess.run(cmd, env=env, capture_output=True, text=True)
    if done.returncode:
        raise SystemExit(f"{' '.join(cmd)} failed:\n{done.stderr[-3000:]}")
    return json.loads(done.stdout.strip().splitlines()[-1])


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--case", default="dahua-45")
    ap.add_argument("--dx", type=float, default=0.004)
    ap.add_argument("--inlet", action="store_true", help="the inlet-fed case instead of the push paddle")
    ap.add_argument("--t-end", type=float, default=20.0, help="the simulated time projected (s)")
    ap.add_argument("--steps", type=int, default=20)
    ap.add_argument("--warmup", type=int, default=3)
    ap.add_argument("--repeat", type=int, default=2)
    ap.add_argument("--dt-ratio", type=float, default=0.939,
                    help="dt_mean / dt_0 of the projected run (default: measured on dahua-45, inlet-fed, dx 0.015 m, 20 s)")
    ap.add_argument("--json", type=Path, default=None, help="write the measurements and the projection here")
    ap.add_argument("--measured", type=Path, default=None, help="project from an earlier --json instead of measuring")
    ap.add_argument("--worker", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.worker:
        return worker(args)

    if args.measured:
        result = json.loads(args.measured.read_text())
    else:
        result = measure(args)
    print(json.dumps({k: v for k, v in result.items() if k != "projection"}, indent=1))
    result["projection"] = projection(args, result)
    if args.json:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps(result, indent=1))
    return 0


def measure(args) -> dict:
    """The three configurations, interleaved, the best of each; the costs the model needs."""
    best = {}
    for k in range(args.repeat):
        for ranks, threads in ((1, 1), (1, 2), (2, 1)):
            r = launch(args, ranks, threads)
            print(f"repeat {k + 1}: {ranks} rank(s) x {threads} thread(s): {r['wall_s'] / r['steps'] * 1e3:.1f} ms "
                  f"a step, {r['particles']} particles", flush=True)
            if (ranks, threads) not in best or r["wall_s"] < best[ranks, threads]["wall_s"]:
                best[ranks, threads] = r
    one, two_threads, two_ranks = best[1, 1], best[1, 2], best[2, 1]
    n, steps = one["particles"], one["steps"]
    t_pp = one["cpu_s"] / (n * steps)
    tiny = one["tiny"]
    ranks = two_ranks["per_rank"]
    step_wall = two_ranks["wall_s"]
    parts = {k: max(q["timers_s"][k] for q in ranks) for k in ranks[0]["timers_s"]}
    return {
        "date": datetime.date.today().isoformat(), "case": f"{args.case} dx={args.dx}" + (" inlet" if args.inlet else ""),
        "particles": n, "timed_steps": steps,
        "ms_per_step": {"1x1": 1e3 * one["wall_s"] / steps, "1x2": 1e3 * two_threads["wall_s"] / steps,
                        "2x1": 1e3 * step_wall / steps},
        "cpu_us_per_particle_step_1_thread": 1e6 * t_pp,
        "speedup_2_threads": one["wall_s"] / two_threads["wall_s"],
        "speedup_2_ranks": one["wall_s"] / two_ranks["wall_s"],
        "two_ranks": {"own": [q["own"] for q in ranks], "rebalances": ranks[0]["rebalances"],
                      "share_of_step": {k: v / step_wall for k, v in parts.items()},
                      "messages_share": sum(v for k, v in parts.items() if k != "compute") / step_wall,
                      "halo_particles_per_step": [q["halo_received"] / steps for q in ranks]},
        "fixed_ms_per_step": 1e3 * max(0.0, tiny["wall_s"] / tiny["steps"] - t_pp * tiny["particles"]),
        "bytes_per_particle": ranks[0]["bytes_per_particle"],
        "per_rank": ranks,
    }


def costs_of(result: dict):
    """The model's measured costs from a benchmark result."""
    from sphillway.parallel.projection import MeasuredCosts
    two = result["two_ranks"]
    share = two["share_of_step"]
    copies_s = (share["halo"] + share["migration"]) * result["ms_per_step"]["2x1"] * 1e-3
    per_rank = max(two["own"]) + max(two["halo_particles_per_step"])
    return MeasuredCosts(t_pp=result["cpu_us_per_particle_step_1_thread"] * 1e-6,
                         t_fixed=result["fixed_ms_per_step"] * 1e-3, c_copy=copies_s / per_rank,
                         bytes_per_particle=result["bytes_per_particle"],
                         thread_efficiency=min(1.0, result["speedup_2_threads"] / 2.0))


def projection(args, measured: dict) -> list:
    from sphillway.physics.neighbours import SKIN
    from sphillway.parallel.projection import INTERCONNECTS, project
    case = build(args)
    h = case.scheme.smoothing_length(case.dx)
    halo_width = (3.0 if case.scheme.shepard is not None else 2.0) * 2.0 * h * (1.0 + SKIN)
    dt_mean = args.dt_ratio * case.scheme.cfl * h / case.eos.c0
    steps = args.t_end / dt_mean
    costs = costs_of(measured)
    reach = case.inlet.reach if case.inlet is not None else None
    print(f"\nprojection: {case.particles.n} particles, {steps:.3g} steps to t = {args.t_end} s "
          f"(dt_mean {dt_mean:.3g} s); {costs}; paper: {PAPER_DAYS[0]:g}-{PAPER_DAYS[1]:g} days on 48 cores")
    rows = []
    for net, (latency, bandwidth) in INTERCONNECTS.items():
        for cores in CORES:
            row = project(costs, case.particles.x, h, halo_width, steps, cores, latency, bandwidth, reach)
            row["interconnect"] = net
            rows.append(row)
            ms = row["step_ms"]
            print(f"{net:16s} {cores:4d} cores = {row['ranks']:3d} ranks x {row['threads']} threads: "
                  f"{ms['total']:.2f} ms a step (own {ms['own']:.2f}, halo {ms['halo']:.2f}, copies "
                  f"{ms['copies']:.2f}, latency {ms['latency']:.3f}, transfer {ms['transfer']:.3f}), "
                  f"busiest slab {row['busiest_slab']}, halo {row['halo_particles']}: {row['wall_s'] / 3600:.1f} h")
    return rows


if __name__ == "__main__":
    sys.exit(main())
