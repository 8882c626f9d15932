"""Command line: ``sphillway run | cases | bench``."""
from __future__ import annotations

import argparse
import json
import logging
import sys
from pathlib import Path

log = logging.getLogger("sphillway")


def _positive_int(text: str) -> int:
    v = int(text)
    if v < 1:
        raise argparse.ArgumentTypeError(f"must be >= 1, got {v}")
    return v


def _parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="sphillway", description="WCSPH for flow over hydraulic structures")
    ap.add_argument("-v", "--verbose", action="store_true", help="debug logging")
    sub = ap.add_subparsers(dest="command", required=True)
    run = sub.add_parser("run", help="run a preset case")
    run.add_argument("case", help="preset name (see 'sphillway cases')")
    run.add_argument("--dx", type=float, help="particle spacing (m)")
    run.add_argument("--t-end", type=float, help="end time (s)")
    run.add_argument("--c0", type=float, help="numerical sound speed (m/s); default 10 x max expected speed")
    run.add_argument("--kernel", choices=["wendland", "cubic"], help="smoothing kernel (default wendland)")
    run.add_argument("--alpha", type=float, help="artificial viscosity alpha (0 to 1); default: the preset's")
    run.add_argument("--out", type=Path, default=None, help="output folder (default runs/CASE)")
    run.add_argument("--threads", type=_positive_int, default=None, help="threads (default: all cores)")
    run.add_argument("--no-snapshots", action="store_true", help="skip HDF5/VTK particle snapshots")
    sub.add_parser("cases", help="list the preset cases")
    bench = sub.add_parser("bench", help="dam-break benchmark, 1 and 2 threads")
    bench.add_argument("--dx", type=float, default=0.01)
    bench.add_argument("--t-end", type=float, default=0.25)
    bench.add_argument("--threads", type=_positive_int, nargs="+", default=[1, 2])
    bench.add_argument("--repeat", type=_positive_int, default=2, help="interleaved repeats; the best is kept")
    return ap


def _cmd_cases(args) -> int:
    from .cases import DESCRIPTIONS
    for name, text in sorted(DESCRIPTIONS.items()):
        print(f"{name:18s} {text}")
    return 0


def _set_threads(n: int | None) -> None:
    import numba
    if n is not None:
        if n > numba.config.NUMBA_NUM_THREADS:
            raise SystemExit(f"--threads = {n}: allowed range 1 to {numba.config.NUMBA_NUM_THREADS}")
        numba.set_num_threads(n)


def _scheme(args):
    """The preset's validated scheme with the kernel / alpha given on the command line."""
    if args.kernel is None and args.alpha is None:
        return None
    from .cases import PRESET_ALPHA
    from .scheme import Scheme
    alpha = PRESET_ALPHA.get(args.case, 0.02) if args.alpha is None else args.alpha
    scheme = Scheme.validated(alpha)
    return scheme.with_(kernel=Scheme.kernel_named(args.kernel)) if args.kernel else scheme


def _cmd_run(args) -> int:
    from .cases import CaseError, build_preset
    from .checks import InstabilityError
    from .simulation import Simulation
    try:
        scheme = _scheme(args)
        case = build_preset(args.case, dx=args.dx, t_end=args.t_end, c0=args.c0, scheme=scheme)
    except (CaseError, ValueError) as e:
        print(f"sphillway: error: {e}", file=sys.stderr)
        return 2
    _set_threads(args.threads)
    out = args.out or Path("runs") / case.name
    sim = Simulation(case, out_dir=out, snapshots=not args.no_snapshots)
    try:
        summary = sim.run()
    except InstabilityError as e:
        print(f"sphillway: run stopped: {e}; last good state in {out / 'last_good.h5'}", file=sys.stderr)
        return 3
    print(f"{case.name}: {summary['steps']} steps to t = {summary['simulated_time_s']:.4g} s, "
          f"{summary['particles']} particles, {summary['cpu_us_per_particle_step']:.3f} CPU-us per "
          f"particle-step, {summary['wall_s']:.1f} s wall")
    print(f"results and figures in {out.resolve()}")
    return 0 if summary["status"] == "finished" else 1


def _cmd_bench(args) -> int:
    from .benchmark import run_benchmark
    results = run_benchmark(args.dx, args.t_end, args.threads, args.repeat)
    print(json.dumps(results, indent=2))
    return 0


def main(argv: list[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    logging.basicConfig(level=logging.DEBUG if args.verbose else logging.INFO,
                        format="%(asctime)s %(levelname)s %(message)s", datefmt="%H:%M:%S")
    logging.getLogger("numba").setLevel(logging.WARNING)
    logging.getLogger("matplotlib").setLevel(logging.WARNING)
    return {"run": _cmd_run, "cases": _cmd_cases, "bench": _cmd_bench}[args.command](args)


if __name__ == "__main__":
    sys.exit(main())
