"""The validation campaign at the paper's resolution (issue 13): the runs, in lanes that each
run one one-thread run at a time (two lanes = the two cores of a small machine; lane C holds
the checks of the paper's scheme without artificial viscosity). Lanes S1 and S2 are the
campaign that chooses the default scheme (issue 27 item 7): every candidate of
:data:`CANDIDATES` on every preset, the cheap runs first (S1: Meireles-Matos and the dam
break; S3: the wall impact of Zhou et al. 1999's tank; S2: the Dahua chutes; F: the fine
Meireles-Matos runs that separate the candidates; G: the leading candidate on the other
discharges and the dam break at dx 0.005 m; H: the leading candidate on the Dahua chutes; R: the
rating curve and its steady runs with the presets' scheme), named
``s27_<candidate>_<run>``; ``table`` prints what they
measured so far.

    .venv/bin/python scripts/validation_campaign.py list
    nohup .venv/bin/python scripts/validation_campaign.py run --lane A > runs/validation/A.log 2>&1 &
    nohup .venv/bin/python scripts/validation_campaign.py run --lane B > runs/validation/B.log 2>&1 &
    nohup .venv/bin/python scripts/validation_campaign.py run --lane C > runs/validation/C.log 2>&1 &
    nohup .venv/bin/python scripts/validation_campaign.py run --lane S1 > runs/validation/S1.log 2>&1 &
    .venv/bin/python scripts/validation_campaign.py table

Each run goes to ``runs/validation/NAME``. A lane starts what has no folder, resumes what was
stopped (its checkpoint), and skips what has finished, so stopping a lane (or the machine)
loses at most the time since the last checkpoint; start it again to go on. Every run is a
plain ``sphillway run`` with documented defaults: nothing here is tuned to the paper's
numbers.
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "runs" / "validation"
SPHILLWAY = str(Path(sys.executable).with_name("sphillway"))
CHECKPOINT_S = "300"

# Table 1 of Gu et al. (2017): the three critical depths; the inlet feeds the spillway
TABLE1_HC = (0.07935, 0.0716, 0.0635)


def _mm(hc: float, dx: float) -> tuple[str, list[str]]:
    return f"mm_hc{hc:g}_dx{dx:g}", ["meireles-matos", "--inflow", "inlet", "--hc", str(hc), "--dx", str(dx),
                                     "--t-end", "12"]


def _dahua(steps: int, dx: float, alpha: float | None = None) -> tuple[str, list[str]]:
    """The paper's 20 s, no steady stop (the crest gauge settles long before the chute flow
    does); ``alpha``: another artificial viscosity than the preset's 0.05 (0: the paper's
    laminar + SPS scheme, DESIGN §1 and §6)."""
    name = f"dahua{steps}_dx{dx:g}" + ("" if alpha is None else f"_alpha{alpha:g}")
    return name, ([f"dahua-{steps}", "--inflow", "inlet", "--dx", str(dx), "--t-end", "20"]
                  + ([] if alpha is None else ["--alpha", str(alpha)]))


def _dam_break(dx: float, alpha: float | None = None) -> tuple[str, list[str]]:
    """The dam break; ``alpha``: another artificial viscosity than the preset's (a scheme
    option tried on the late-time front, not a value fitted to it)."""
    name = f"dam_break_dx{dx:g}" + ("" if alpha is None else f"_alpha{alpha:g}")
    return name, ["dam-break", "--dx", str(dx), "--t-end", "0.62"] + ([] if alpha is None else ["--alpha", str(alpha)])


def _case_file(name: str, file: str, dx: float | None = None) -> tuple[str, list[str]]:
    """A run of one of examples/validation's case files (scheme keys the command line lacks);
    ``dx``: another spacing than the file's."""
    return name, [str(ROOT / "examples" / "validation" / file)] + ([] if dx is None else ["--dx", str(dx)])


def _dahua_delta(steps: int, dx: float) -> tuple[str, list[str]]:
    """The paper's scheme (alpha 0) with delta-SPH instead of the Shepard filter
    (examples/validation/dahuaNN_alpha0_delta.toml) at spacing ``dx``."""
    return _case_file(f"dahua{steps}_dx{dx:g}_alpha0_delta", f"dahua{steps}_alpha0_delta.toml", dx)


#: the runs of each lane, in order (cheap ones first, so that every item has a first number soon;
#: the third Dahua geometry at dx = 0.01 m goes before the long dx = 0.004 m run, so that the
#: convergence series of item 4 is complete first)
LANES = {
    "A": [_mm(0.07935, 0.01), _mm(0.0635, 0.01), _mm(0.0716, 0.01), _dam_break(0.01), _dam_break(0.01, alpha=0.0), _mm(0.0716, 0.005),
          _mm(0.07935, 0.005), _mm(0.0635, 0.005), _mm(0.0716, 0.0067), _mm(0.07935, 0.0067),
          _mm(0.0635, 0.0067), _dahua(62, 0.01), _mm(0.0716, 0.004)],
    "B": [_dahua(45, 0.02), _dahua(31, 0.02), _dahua(62, 0.02), _dahua(45, 0.015), _dahua(31, 0.015),
          _dahua(62, 0.015), _dam_break(0.005), _dahua(45, 0.01), _dahua(31, 0.01)],
    # the paper's scheme (no artificial viscosity; with delta-SPH, which keeps the approach
    # stable) on the chutes that dissipate least, then its own convergence series and ranking
    "C": [_dahua(45, 0.015, alpha=0.0), _dahua_delta(45, 0.015), _dahua_delta(62, 0.015),
          _dahua_delta(45, 0.02), _dahua_delta(45, 0.01), _dahua_delta(31, 0.015), _dahua_delta(31, 0.02),
          _dahua_delta(62, 0.02), _dahua(62, 0.015, alpha=0.0),
          # the inlet's power-law profile, which does not feed a near-bed jet ("Fast eddies")
          _case_file("dahua45_dx0.01_alpha0_delta_power", "dahua45_alpha0_delta_power.toml", 0.01)],
}


#: the schemes the campaign of issue 27 compares, as [scheme] keys on the command line, each
#: from the presets' scheme before the campaign chose (``base = "artificial-viscosity"``: the
#: presets' alpha, DBC, Shepard every 30 steps); constants from the papers: delta 0.1 (Molteni &
#: Colagrossi 2009, DualSPHysics), shifting A = 2 (Skillen et al. 2013), alpha 0.01
#: (DualSPHysics' usual with delta-SPH). "alpha0_delta_shift" is the presets' scheme now
#: (``base = "delta-shifting"``)
BEFORE = ["--scheme", "base=artificial-viscosity"]
DELTA_ONLY = BEFORE + ["--scheme", "delta=0.1", "--scheme", "shepard_every=0"]
CANDIDATES = {
    "preset": BEFORE,
    "alpha0_delta": ["--alpha", "0"] + DELTA_ONLY,
    "alpha0_delta_shift": ["--alpha", "0"] + DELTA_ONLY + ["--scheme", "shifting=2"],
    "alpha0_delta_shift_mdbc": ["--alpha", "0"] + DELTA_ONLY + ["--scheme", "shifting=2", "--scheme", "boundary=mdbc"],
    "alpha0.01_delta": ["--alpha", "0.01"] + DELTA_ONLY,
}


def _leading(*runs: tuple[str, list[str]]) -> list[tuple[str, list[str]]]:
    """``runs`` with the leading candidate, alpha 0 + delta + shifting (the presets' scheme
    since), named as :func:`_candidates` names them."""
    return [(f"s27_alpha0_delta_shift_{name}", args + CANDIDATES["alpha0_delta_shift"]) for name, args in runs]


def _candidates(run: tuple[str, list[str]]) -> list[tuple[str, list[str]]]:
    """``run`` once with every candidate scheme (its [scheme] keys after the run's own options)."""
    name, args = run
    return [(f"s27_{label}_{name}", args + extra) for label, extra in CANDIDATES.items()]


DAM30 = ("dam30", [str(ROOT / "examples" / "dam30" / "dam30.toml")])  # the drawn example, prototype dx 0.2 m
LANES["S1"] = [r for run in (_mm(0.0716, 0.01), _dam_break(0.01), _mm(0.07935, 0.01), _mm(0.0635, 0.01), DAM30,
                             _dam_break(0.005), _mm(0.0716, 0.005), _mm(0.07935, 0.005), _mm(0.0635, 0.005))
               for r in _candidates(run)]
#: the wall impact (Zhou et al. 1999's tank, its sensors on the right wall): the presets' scheme
#: stopped at t = 1.1 s there with fluid through the right wall (dx 0.01 m)
ZHOU = _case_file("dam_break_zhou1999", "dam_break_zhou1999.toml")
LANES["S3"] = _candidates(ZHOU)
#: the fine runs that choose (the candidates separate at dx 0.005 m, not at 0.01): Meireles-Matos'
#: middle discharge with the most likely candidates first; the same names as S1's, so either lane
#: skips what the other finished
LANES["F"] = [(f"s27_{label}_{_mm(0.0716, 0.005)[0]}", _mm(0.0716, 0.005)[1] + CANDIDATES[label])
              for label in ("alpha0_delta_shift", "alpha0_delta", "alpha0_delta_shift_mdbc", "alpha0.01_delta",
                            "preset")]
#: the candidate that held lane F's first run (alpha 0 + delta + shifting) on the other two
#: discharges at dx 0.005 m, then the dam break at 0.005 m (S1's names)
LANES["G"] = _leading(_mm(0.07935, 0.005), _mm(0.0635, 0.005), _dam_break(0.005))
#: the same candidate on the Dahua chutes (S2's names): the three at dx 0.015 m, then 45 at 0.01 m
LANES["H"] = _leading(_dahua(45, 0.015), _dahua(62, 0.015), _dahua(31, 0.015), _dahua(45, 0.01))
#: the other two chutes at dx 0.01 m (lane H runs 45 there): whether the dx 0.015 m gap, which
#: follows the particles a step is tall (62: 4 dx, -14 points), closes at 6 dx a step
LANES["J"] = _leading(_dahua(62, 0.01), _dahua(31, 0.01))
#: the three chutes at dx 0.02 m with the same scheme: with 0.015 (lane H) and 0.01 (H, J) three
#: spacings a chute, for the observed order and the Richardson value of its dissipation (issue 27)
LANES["K"] = _leading(_dahua(45, 0.02), _dahua(62, 0.02), _dahua(31, 0.02))
#: the rating curve (issue 28 item 6) with the presets' scheme (delta-shifting): the one run fed a
#: slowly rising hydrograph (examples/validation/mm_rating_curve.toml, dx 0.01 m, 50.9 s: a hold of 8 s,
#: then 0.0007 m^2/s per s; the first version's 4 s hold and 0.001 m^2/s per s read the head 2.6 % low
#: at the lowest discharge), then
#: the steady runs at the three discharges it is read against (``sphillway rating RUN --steady ...``)
LANES["R"] = [_case_file("mm_rating_dx0.01", "mm_rating_curve.toml")] + [
    (f"presets_{name}", args) for name, args in (_mm(0.0635, 0.01), _mm(0.0716, 0.01), _mm(0.07935, 0.01))]
#: the inlet's floor (issue 27 item 2) with the presets' scheme: the channel's 60 s at dx 0.005 m
#: with the inlet's rows in the 1/7 power law (the default profile, "fluid", fed a near-bed jet
#: there: the buffer's lowest row 1.4-1.8 times its middle, docs/validation/inlet.md), then the
#: Meireles-Matos case at dx 0.005 m with the power law (the campaign's ran "fluid")
LANES["I"] = [_case_file("presets_channel_dx0.005_power", "channel_inlet_power.toml"),
              _case_file("presets_mm_hc0.0716_dx0.005_power", "mm_inlet_power.toml")]
#: the channel's 60 s at dx 0.005 m with the inlet's rows uniform: what the channel's flow keeps at
#: dx 0.01 m (1.00 / 1.02), where the fluid profile fed a jet and the power law a bed layer the flow
#: does not hold (the fluid past the line 1.19 times the buffer's lowest row; inlet.md, section 5)
LANES["U"] = [_case_file("presets_channel_dx0.005_uniform", "channel_inlet_uniform.toml")]
#: the inlet's floor on a spillway: Dahua 45 at dx 0.01 m with uniform inlet rows (the default's run
#: is lane H's), then the convergence of the chutes' dissipation one spacing further: 62 and 45 at
#: dx 0.0075 m (lane K and H/J: 0.02 / 0.015 / 0.01 m still rising, no Richardson value); 45 at
#: 0.0075 m is lane W's
LANES["V"] = [_case_file("presets_dahua45_dx0.01_uniform", "dahua45_inlet_uniform.toml")] + \
    _leading(_dahua(62, 0.0075))
#: Dahua 45 at dx 0.0075 m on a lane of its own (V's last run first; lane J's core free once
#: Dahua 31 at dx 0.01 m finished), beside V's 62 at the same dx
LANES["W"] = _leading(_dahua(45, 0.0075))
#: the inlet's default (issue 27 item 2): Meireles-Matos at dx 0.005 m with uniform rows, against
#: lane S1's fluid profile and lane I's power law there
LANES["X"] = [_case_file("presets_mm_hc0.0716_dx0.005_uniform", "mm_inlet_uniform.toml")]
#: Dahua 62 at dx 0.01 m with uniform rows (issue 27: the inlet default on the chute with the
#: largest gap, and its friction factor for the gap's cause), after lane X on the same core
LANES["Y"] = [_case_file("presets_dahua62_dx0.01_uniform", "dahua62_inlet_uniform.toml")]
#: Dahua 31 at dx 0.01 m with uniform rows (the inlet's default since lane X): with lanes V and Y
#: the three chutes at dx 0.01 m with the final defaults, after lane Y on the same core
LANES["Z"] = [_case_file("presets_dahua31_dx0.01_uniform", "dahua31_inlet_uniform.toml")]
#: Meireles-Matos' other two discharges at dx 0.005 m with uniform rows (the final defaults)
LANES["X2"] = [_case_file(f"presets_mm_hc{hc}_dx0.005_uniform", f"mm_inlet_uniform_hc{hc}.toml")
               for hc in (0.07935, 0.0635)]
LANES["S2"] = [r for run in (_dahua(45, 0.015), _dahua(62, 0.015), _dahua(31, 0.015), _dahua(45, 0.01),
                             _dahua(62, 0.01), _dahua(31, 0.01)) for r in _candidates(run)]


def _cell(value, form: str) -> str:
    """A table cell: ``value`` in ``form``, or '-' where the run has none."""
    return "-" if value is None else form.format(value)


def wall_density(folder: Path) -> float | None:
    """The largest wall-particle density over rho0 in the run's last state (its checkpoint;
    issue 27's acceptance: below 1.1)."""
    if not (folder / "checkpoint.h5").exists():
        return None
    from sphillway.io.checkpoint import read_checkpoint
    from sphillway.core.state import WALL
    p, _ = read_checkpoint(folder)
    rho0 = json.loads((folder / "summary.json").read_text()).get("rho0_kg_per_m3", 1000.0) \
        if (folder / "summary.json").exists() else 1000.0
    walls = p.kind == WALL
    return float(p.rho[walls].max() / rho0) if walls.any() else None


def candidate_table(folders: list[Path] | None = None) -> str:
    """The campaign's runs so far (or the run ``folders``) as a Markdown table: per run its
    status (where and why it stopped), the flow watch's fast-flow episodes, the mass balance,
    the largest wall density at its end, q and the end-of-chute dissipation (spillways) or the
    dam-break front, and the CPU time."""
    rows = ["| run | status | fast-flow episodes | mass balance (kg/m) | largest wall density (rho0) | q vs target | "
            "crest depth vs h_c | dissipation at the chute's end | cavities with an eddy | dam-break front vs K&O "
            "(normalised error) | CPU (h) |",
            "|---|---|---|---|---|---|---|---|---|---|---|"]
    if folders is None:
        folders = [OUT / name for lane in ("S1", "F", "G", "H", "S3", "S2") for name, _ in LANES[lane]]
    for folder in folders:
        name = folder.name
        s = state(folder)
        if s == "new":
            continue
        summary = json.loads((folder / "summary.json").read_text()) if (folder / "summary.json").exists() else {}
        analysis = json.loads((folder / "analysis.json").read_text()) if (folder / "analysis.json").exists() else {}
        status = s if s != "unstable" else f"unstable at t = {summary.get('error', {}).get('t', float('nan')):.3g} s"
        episodes = len(summary.get("fast_flow", {}).get("episodes", [])) if summary else "-"
        balance = summary.get("mass_balance_error_kg_per_m")
        q = analysis.get("discharge", {}).get("q_mass_error_pct")
        eff = analysis.get("energy", {}).get("efficiency_chute_end")
        front = analysis.get("front", {}).get("normalised_average_error")
        crest = analysis.get("crest", {}).get("d_critical_error_pct")
        cav = analysis.get("cavities", {})
        eddies = f"{cav['cavities_with_eddy']} of {len(cav['steps'])}" if "cavities_with_eddy" in cav else "-"
        rows.append(f"| {name} | {status} | {episodes} | {_cell(balance, '{:.1e}')} | "
                    f"{_cell(wall_density(folder), '{:.3f}')} | {_cell(q, '{:+.2f} %')} | {_cell(crest, '{:+.1f} %')} | "
                    f"{_cell(None if eff is None else 100 * eff, '{:.1f} %')} | {eddies} | "
                    f"{_cell(None if front is None else 100 * front, '{:.2f} %')} | "
                    f"{_cell(summary.get('cpu_s') and summary['cpu_s'] / 3600, '{:.2f}')} |")
    return "\n".join(rows)


def state(folder: Path) -> str:
    """'new', 'finished', 'unstable' or 'stopped' (a checkpoint to resume from)."""
    summary = folder / "summary.json"
    if not folder.exists():
        return "new"
    if summary.exists():
        status = json.loads(summary.read_text()).get("status")
        if status in ("finished", "unstable"):
            return status
    return "stopped" if (folder / "checkpoint.h5").exists() else "new"


def run_lane(lane: str) -> None:
    env = dict(os.environ, NUMBA_NUM_THREADS="1")
    for name, args in LANES[lane]:
        folder = OUT / name
        s = state(folder)
        if s in ("finished", "unstable"):
            print(f"{name}: {s}, skipped", flush=True)
            continue
        if s == "stopped":
            cmd = [SPHILLWAY, "resume", str(folder), "--threads", "1"]
        else:
            cmd = [SPHILLWAY, "run", *args, "--threads", "1", "--checkpoint-every", CHECKPOINT_S,
                   "--out", str(folder), "--overwrite"]
        print(f"{name}: {' '.join(cmd)}", flush=True)
        rc = subprocess.call(cmd, env=env, cwd=ROOT)
        print(f"{name}: exit {rc}", flush=True)
        if rc == 130:  # interrupted: the lane stops with it
            return


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="command", required=True)
    sub.add_parser("list", help="every run and where it stands")
    table = sub.add_parser("table", help="the scheme campaign's runs so far (lanes S1, F, S3, S2), as Markdown")
    table.add_argument("folders", nargs="*", type=Path, help="these run folders instead")
    run = sub.add_parser("run", help="run one lane's queue")
    run.add_argument("--lane", choices=sorted(LANES), required=True)
    args = ap.parse_args()
    OUT.mkdir(parents=True, exist_ok=True)
    if args.command == "list":
        for lane, runs in LANES.items():
            for name, cmd in runs:
                print(f"{lane} {name:24s} {state(OUT / name):9s} sphillway run {' '.join(cmd)}")
        return 0
    if args.command == "table":
        print(candidate_table(args.folders or None))
        return 0
    run_lane(args.lane)
    return 0


if __name__ == "__main__":
    sys.exit(main())
