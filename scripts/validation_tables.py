"""The tables of the validation campaign (issue 13) from the run folders of
``scripts/validation_campaign.py``, as Markdown, with the figures they need.

    .venv/bin/python scripts/validation_tables.py                 # prints the tables
    .venv/bin/python scripts/validation_tables.py --figures docs/validation/paper_resolution
    .venv/bin/python scripts/validation_tables.py --reports docs/validation/paper_resolution/reports
    .venv/bin/python scripts/validation_tables.py --update-docs   # the tables into the two pages below

A run not there (or not finished) is a row marked "not run" / "running (t = ... s)".
Every number is read from the run's own output by ``sphillway.analysis`` (analysis.json is
rewritten); nothing is typed in but the paper's values (``sphillway.core.reference``).
"""
from __future__ import annotations

import argparse
import json
import math
import shutil
import sys
from datetime import datetime, timezone
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "scripts"))

from validation_campaign import LANES, OUT, TABLE1_HC  # noqa: E402

from sphillway.core import reference  # noqa: E402
from sphillway.analysis.convergence import observed_order  # noqa: E402
from sphillway.analysis.design import StepGeometry, friction_factor_for_dissipation  # noqa: E402
from sphillway.cases.dahua import DROP, STEPS  # noqa: E402
from sphillway.analysis.run import analyse  # noqa: E402
from sphillway.run.flow_watch import MACH_WARN, fast_flow_in_snapshots  # noqa: E402

MM_DX = (0.01, 0.0067, 0.005, 0.004)
DAHUA_DX = (0.02, 0.015, 0.01)
DAHUA_STEPS = (31, 45, 62)
#: (the alpha column, run folder suffix): the preset's scheme, the paper's (lane C), the
#: paper's with density diffusion (examples/validation/dahua45_alpha0_delta.toml), and that
#: with the power-law inlet profile (dahua45_alpha0_delta_power.toml; "Fast eddies")
DAHUA_SCHEMES = (("0.05", ""), ("0", "_alpha0"), ("0 + delta", "_alpha0_delta"),
                 ("0 + delta, power inlet", "_alpha0_delta_power"))


def _f(v, fmt=".4g", unit=""):
    return "–" if v is None or (isinstance(v, float) and not math.isfinite(v)) else f"{v:{fmt}}{unit}"


def _status(folder: Path) -> tuple[str, dict | None]:
    s = folder / "summary.json"
    if not s.exists():
        return ("running" if (folder / "checkpoint.h5").exists() else "not run"), None
    summary = json.loads(s.read_text())
    if summary["status"] != "finished":
        return f"{summary['status']} at t = {summary['simulated_time_s']:.3g} s", summary
    return "finished", summary


def _cost(summary: dict) -> str:
    parts = len(summary.get("resumed_at_s") or [])
    if parts and "continuation_cpu_s" not in summary:  # written before 0.2.1: the last part's clocks only
        return (f">= {summary['cpu_s'] / 60:.0f} CPU-min, >= {summary['wall_s'] / 60:.0f} min wall (the last of "
                f"{parts + 1} parts), {summary['particles']} particles" + _stop(summary))
    cost = f"{summary['cpu_s'] / 60:.0f} CPU-min, {summary['wall_s'] / 60:.0f} min wall, {summary['particles']} particles"
    return cost + _stop(summary)


def _instability(summary: dict) -> dict | None:
    """The error of a run an instability stopped (None for any other)."""
    e = summary.get("error")
    return e if summary.get("status") == "unstable" and isinstance(e, dict) else None


def _stop(summary: dict) -> str:
    """Where an instability stopped the run (empty for a finished one)."""
    e = _instability(summary)
    return "" if e is None else (f"; **stopped at t = {e['t']:.3g} s** ({e['what'].split(' (')[0]} at "
                                 f"x = {e['x']:.3g} m, y = {e['y']:.3g} m), read to its last good state")


def _stopped_at(summary: dict) -> str:
    """"; stopped at t = ... s" for a run an instability ended (read to its last good state)."""
    e = _instability(summary)
    return "" if e is None else f"; stopped at t = {e['t']:.3g} s"


def _readable(status: str) -> bool:
    """A finished run, or one an instability stopped (read up to its last good state)."""
    return status == "finished" or status.startswith("unstable")


def _each_run(names):
    """(key, status, summary, analysis or None) for each (key, run folder name) in ``names``; a
    run stopped by an instability is read up to its last good state (its cost says where)."""
    for key, name in names:
        status, summary = _status(OUT / name)
        yield key, status, summary, (analyse(OUT / name) if _readable(status) else None)


def table1() -> tuple[str, dict]:
    rows, runs = [], {}
    head = ("| h_c (m) | dx (m) | q mass (m²/s) | q velocity | q outlet | ours vs exp. q | paper vs exp. | "
            "d at Fr = 1 / h_c | brink / h_c | run |\n|---|---|---|---|---|---|---|---|---|---|")
    for hc in TABLE1_HC:
        ref = reference.gu_table1_row(hc)
        for dx, status, summary, a in _each_run((dx, f"mm_hc{hc:g}_dx{dx:g}") for dx in MM_DX):
            if a is None:
                rows.append(f"| {hc} | {dx} | {status} | | | | {ref['error_pct']:+.2f} % | | | |")
                continue
            runs[(hc, dx)] = (OUT / f"mm_hc{hc:g}_dx{dx:g}", a)
            d, c = a["discharge"], a.get("crest", {})
            q_exp = ref["q_exp_m2_per_s"]
            err = 100 * (d["q_mass_m2_per_s"] / q_exp - 1)
            rows.append(f"| {hc} | {dx} | {_f(d['q_mass_m2_per_s'])} | {_f(d['q_velocity_m2_per_s'])} | "
                        f"{_f(d['q_outlet_m2_per_s'])} | {err:+.2f} % | {ref['error_pct']:+.2f} % | "
                        f"{_f(c.get('d_critical_over_h_c'), '.3f')} | {_f(c.get('brink_over_h_c'), '.3f')} | "
                        f"{_cost(summary)} |")
    return head + "\n" + "\n".join(rows), runs


#: runs of the finest Meireles-Matos dx with other walls (issue 17): (h_c, dx, folder, walls)
WALL_VARIANTS = ((0.0716, 0.005, "mm_hc0.0716_dx0.005_mdbc_delta", "mDBC + delta"),)


def cavities_and_pressures(runs: dict) -> str:
    """At the finest dx of each h_c: cavity fill, eddies, pressure pattern by probe offset,
    with the DBC walls of the campaign and (where run) mDBC + delta-SPH."""
    out = ["| h_c (m) | dx (m) | walls | cavity fill (mean) | cavities with an eddy | offset | horizontal peak at "
           "(fraction) | vertical upper part mean (Pa) | negative there |", "|---|---|---|---|---|---|---|---|---|"]
    found = []
    for hc in TABLE1_HC:
        done = [dx for dx in MM_DX if (hc, dx) in runs]
        if done:
            found.append((hc, min(done), "DBC", runs[(hc, min(done))][1]))
    for hc, dx, name, walls in WALL_VARIANTS:
        status, _ = _status(OUT / name)
        found.append((hc, dx, f"{walls} ({status})" if status != "finished" else walls,
                      analyse(OUT / name) if _readable(status) else {}))
    for hc, dx, walls, a in found:
        c = a.get("cavities", {})
        for offset, rows in a.get("step_pressures_by_offset", {}).get("by_offset_m", {}).items():
            for r_h, r_v in zip(rows[0::2], rows[1::2]):
                out.append(f"| {hc} | {dx} | {walls} | {_f(c.get('mean_fill_fraction'), '.2f')} | "
                           f"{c.get('cavities_with_eddy')} of {len(c.get('steps', []))} | "
                           f"{float(offset) / dx:g} dx, step {r_h['step']} | {_f(r_h.get('peak_fraction'), '.1f')} | "
                           f"{_f(r_v.get('upper_mean_pa'), '.0f')} | {r_v.get('negative_in_upper_part')} |")
        if not a:
            out.append(f"| {hc} | {dx} | {walls} | | | | | | |")
    return "\n".join(out)


def implied_friction(steps: int, efficiency_pct: float) -> float:
    """The f at which Chanson's uniform-flow relation dissipates ``efficiency_pct`` on the
    Dahua chute of ``steps`` steps (:func:`friction_factor_for_dissipation`)."""
    tread, riser = STEPS[steps]
    geometry = StepGeometry(q=0.181, riser=riser, tread=tread, drop=DROP, chute_length=steps * (riser ** 2 + tread ** 2) ** 0.5)
    return friction_factor_for_dissipation(geometry, efficiency_pct / 100.0)


def _window(a: dict) -> str:
    """The steady window the results are averaged over, and whether the discharge settled."""
    w = a["discharge"].get("steady_window", {})
    if "t0_s" not in w:
        return "–"
    return f"{w['t0_s']:.3g}–{w['t1_s']:.3g}" + ("" if w.get("steady") else ", q not steady")


def dahua() -> tuple[str, dict, dict]:
    """The dissipation by geometry and dx, with the chute's friction factor and cavity fill;
    the preset's artificial viscosity (alpha 0.05) makes the convergence series, the paper's
    scheme (alpha 0, lane C) rows of its own where run. Returns the table, the series
    {steps: [(dx, dissipation %)]} and every run's {alpha: {steps: {dx: (dissipation %, f)}}}."""
    rows, by_scheme = [], {}
    head = ("| steps | dx (m) | alpha | dissipation, end of chute | exp. (paper) | SPH (paper) | friction factor f | "
            "cavity fill | particles across flow | window (s) | run |\n|---|---|---|---|---|---|---|---|---|---|---|")
    for steps in DAHUA_STEPS:
        ref = reference.GU_DAHUA_DISSIPATION_PCT[steps]
        names = [((dx, alpha), f"dahua{steps}_dx{dx:g}{suffix}") for alpha, suffix in DAHUA_SCHEMES for dx in DAHUA_DX]
        for (dx, alpha), status, summary, a in _each_run(names):
            if a is None:
                if alpha == "0.05" or status != "not run":
                    rows.append(f"| {steps} | {dx} | {alpha} | {status} | {ref['exp']} % | {ref['sph']} % | | | | | |")
                continue
            eff = 100 * a["energy"]["efficiency_chute_end"]
            f = a["energy"].get("friction", {}).get("f")
            by_scheme.setdefault(alpha, {}).setdefault(steps, {})[dx] = (eff, f, _stopped_at(summary))
            rows.append(f"| {steps} | {dx} | {alpha} | {eff:.1f} % | {ref['exp']} % | {ref['sph']} % | "
                        f"{_f(f, '.3f')} | "
                        f"{_f(a.get('cavities', {}).get('mean_fill_fraction'), '.2f')} | "
                        f"{_f(a['resolution']['particles_across_flow_end_of_chute'], '.1f')} | {_window(a)} | "
                        f"{_cost(summary)} |")
    conv = ["", "| steps | alpha | observed order p | Richardson value | GCI (fine) | behaviour |",
            "|---|---|---|---|---|---|"]
    for alpha, _ in DAHUA_SCHEMES:
        for steps in DAHUA_STEPS:
            pts = sorted(((dx, eff) for dx, (eff, *_) in by_scheme.get(alpha, {}).get(steps, {}).items()), reverse=True)
            if len(pts) == 3:
                r = observed_order(*zip(*pts))
                conv.append(f"| {steps} | {alpha} | {_f(r['p'], '.2f')} | {_f(r['f_extrapolated'], '.1f', ' %')} | "
                            f"{_f(None if r['gci_fine'] is None else 100 * r['gci_fine'], '.1f', ' %')} | "
                            f"{r['converged']} |")
            elif alpha == "0.05" or pts:
                conv.append(f"| {steps} | {alpha} | – | – | – | {len(pts)} of 3 spacings run |")
    series = {steps: [(dx, eff) for dx, (eff, *_) in runs.items()] for steps, runs in by_scheme.get("0.05", {}).items()}
    return head + "\n" + "\n".join(rows) + "\n" + "\n".join(conv), series, by_scheme


def _scheme_of(summary: dict) -> str:
    """The scheme options that differ between the campaign's runs, in a few words."""
    sch = summary.get("scheme", {})
    alpha = (sch.get("artificial") or {}).get("alpha", 0.0)
    delta = (sch.get("diffusion") or {}).get("delta")
    shepard = sch.get("shepard")
    return (f"alpha {alpha:g}" + (f", delta {delta:g}" if delta else "") + ("" if shepard else ", no Shepard")
            + (", mDBC" if sch.get("boundary") == "mdbc" else ""))


def fast_eddies(after_s: float = 1.0) -> str:
    """For every campaign run: the fastest fluid particle in its snapshots after ``after_s``
    (Mach number |u| / c0, its time and place) and the first snapshot above MACH_WARN
    (``sphillway.run.flow_watch``: the cases choose c0 for at most 0.1)."""
    rows = [f"| run | scheme | peak Ma after {after_s:g} s | at t (s) | at (x, y) (m) | first snapshot above {MACH_WARN} c0 |",
            "|---|---|---|---|---|---|"]
    names = [name for lane in LANES.values() for name, _ in lane] + [v[2] for v in WALL_VARIANTS]
    for name in names:
        _, summary = _status(OUT / name)
        path = OUT / name / "snapshots.h5"
        if summary is None or not path.exists():
            continue
        peak = fast_flow_in_snapshots(path, after_s)
        if "t_max_s" not in peak:
            continue
        first = peak["t_first_s"]
        rows.append(f"| {name} | {_scheme_of(summary)} | {peak['mach_max']:.2f} | {peak['t_max_s']:.3g} | "
                    f"({peak['x_m']:.3f}, {peak['y_m']:.3f}) | "
                    f"{'–' if first is None else f'**t = {first:.3g} s**'} |")
    return "\n".join(rows)


def dam_break() -> str:
    rows = ["| dx (m) | normalised average error | mean deviation | max deviation | run |", "|---|---|---|---|---|"]
    names = ((0.01, "dam_break_dx0.01"), (0.005, "dam_break_dx0.005"), ("0.01, alpha 0", "dam_break_dx0.01_alpha0"))
    for dx, status, summary, a in _each_run(names):
        if a is None:
            rows.append(f"| {dx} | {status} | | | |")
            continue
        f = a["front"]
        dev = np.asarray(f["deviation_pct"], float)
        rows.append(f"| {dx} | {100 * f['normalised_average_error']:.2f} % | {np.nanmean(dev):+.1f} % | "
                    f"{dev[np.nanargmax(np.abs(dev))]:+.1f} % | {_cost(summary)} |")
    return "\n".join(rows)


def summary_table(runs: dict, series: dict, by_scheme: dict) -> str:
    """Every reproduced number of the paper, ours beside it at our finest dx, and the gap
    (issue 13 item 6): the table a reviewer reads first."""
    rows = ["| the paper's result (dx = 0.004 m) | paper | ours | our dx (m) | gap |", "|---|---|---|---|---|"]
    for hc in TABLE1_HC:
        ref = reference.gu_table1_row(hc)
        done = sorted(dx for h, dx in runs if h == hc)
        if not done:
            rows.append(f"| Table 1, h_c = {hc} m: q against experiment | {ref['error_pct']:+.2f} % | not run yet | | |")
            continue
        a = runs[(hc, done[0])][1]
        err = 100 * (a["discharge"]["q_mass_m2_per_s"] / ref["q_exp_m2_per_s"] - 1)
        rows.append(f"| Table 1, h_c = {hc} m: q against experiment | {ref['error_pct']:+.2f} % | {err:+.2f} % | "
                    f"{done[0]} | {abs(err) - abs(ref['error_pct']):+.2f} points (magnitude) |")
        c = a.get("crest", {})
        if c.get("critical_found"):
            rows.append(f"| h_c = {hc} m: depth at the critical section (Fr = 1) = h_c | 1 (definition) | "
                        f"{c['d_critical_over_h_c']:.3f} h_c | {done[0]} | {c['d_critical_error_pct']:+.1f} % |")
    for steps in DAHUA_STEPS:
        ref = reference.GU_DAHUA_DISSIPATION_PCT[steps]
        pts = sorted(series.get(steps, []))
        if not pts:
            rows.append(f"| Dahua {steps} steps: dissipation, end of chute | {ref['sph']} % (exp. {ref['exp']} %) | "
                        f"not run yet | | |")
            continue
        dx, eff = pts[0]
        stop = by_scheme["0.05"][steps][dx][2]
        rows.append(f"| Dahua {steps} steps: dissipation, end of chute | {ref['sph']} % (exp. {ref['exp']} %) | "
                    f"{eff:.1f} % | {dx} | {eff - ref['exp']:+.1f} points vs exp.{stop} |")
        if len(pts) == 3:
            r = observed_order(*zip(*pts))
            if r["p"] is not None and (r["p"] < 1.0 or (r["gci_fine"] or 0.0) > 0.5):
                rows.append(f"| Dahua {steps} steps: dissipation, Richardson value of dx {pts[2][0]}–{pts[0][0]} m | "
                            f"{ref['sph']} % (exp. {ref['exp']} %) | not in the asymptotic range | → 0 | observed "
                            f"order {r['p']:.2f}, GCI {100 * (r['gci_fine'] or math.nan):.0f} %: no extrapolation |")
            elif r["f_extrapolated"] is not None and math.isfinite(r["f_extrapolated"]):
                gci = "" if r["gci_fine"] is None else f" (GCI {100 * r['gci_fine']:.0f} %)"
                rows.append(f"| Dahua {steps} steps: dissipation, Richardson value of dx {pts[2][0]}–{pts[0][0]} m | "
                            f"{ref['sph']} % (exp. {ref['exp']} %) | {r['f_extrapolated']:.1f} %{gci} | → 0 | "
                            f"{r['f_extrapolated'] - ref['exp']:+.1f} points vs exp.; observed order {r['p']:.2f} |")
        for scheme, label in (("0 + delta", "the paper's scheme (alpha 0) + delta-SPH"),
                              ("0 + delta, power inlet", "the paper's scheme + delta-SPH, power-law inlet profile")):
            for dx_s, (eff_s, _, stop_s) in sorted(by_scheme.get(scheme, {}).get(steps, {}).items(), reverse=True):
                rows.append(f"| Dahua {steps} steps: dissipation with {label} | "
                            f"{ref['sph']} % (exp. {ref['exp']} %) | {eff_s:.1f} % | {dx_s} | "
                            f"{eff_s - ref['exp']:+.1f} points vs exp.{stop_s}; the preset's alpha 0.05 at this dx: "
                            f"{_f(dict(pts).get(dx_s), '.1f', ' %')} |")
        rows.append(f"| Dahua {steps} steps: friction factor of the chute flow | {implied_friction(steps, ref['sph']):.3f} "
                    f"(exp. {implied_friction(steps, ref['exp']):.3f}), implied by Chanson's uniform flow | "
                    f"{_f(by_scheme['0.05'][steps][dx][1], '.3f')} | {dx} | skimming flow: 0.1–0.3 |")
    # the ranking at the finest dx that all three geometries share
    shared = set.intersection(*(set(dx for dx, _ in series.get(k, [])) for k in DAHUA_STEPS))
    at = {k: dict(series[k])[min(shared)] for k in DAHUA_STEPS} if shared else {}
    order = " > ".join(f"{k}" for k in sorted(at, key=at.get, reverse=True)) if at else "–"
    rows.append(f"| Dahua ranking by dissipation | 45 > 31 > 62 | {order} | {min(shared) if shared else ''} | "
                f"{'same' if order == '45 > 31 > 62' else ('differs' if at else 'not run yet')} |")
    finest = sorted(((dx, hc) for hc, dx in runs))
    if finest:
        dx, hc = finest[0]
        a = runs[(hc, dx)][1]
        ps = a["step_pressures"]
        hor = [r for r in ps if r["face"] == "horizontal" and r["resolved"]]
        ver = [r for r in ps if r["face"] == "vertical" and r["resolved"]]
        rows.append("| horizontal step face: pressure peak toward the outer edge | yes | "
                    + (", ".join(f"step {r['step']}: peak at {_f(r['peak_fraction'], '.1f')}" for r in hor) or "not resolved")
                    + f" | {dx} | |")
        rows.append("| vertical step face: negative in its upper part | yes | "
                    + (", ".join(f"step {r['step']}: {_f(r['upper_mean_pa'], '.0f')} Pa" for r in ver) or "not resolved")
                    + f" | {dx} | |")
        cav = a.get("cavities", {})
        rows.append(f"| cavities: water recirculating on a triangular path | yes | "
                    f"{cav.get('cavities_with_eddy')} of {len(cav.get('steps', []))} cavities, mean fill "
                    f"{_f(cav.get('mean_fill_fraction'), '.2f')} | {dx} | |")
        prof = next(iter(a["velocity_profiles"].values()), None)
        if prof:
            u = np.asarray(prof["u_t_m_per_s"], float)
            rows.append(f"| velocity at x = 8.1 m nearly uniform over the depth | yes | u from {np.nanmin(u):.2f} to "
                        f"{np.nanmax(u):.2f} m/s | {dx} | lowest/highest {np.nanmin(u) / np.nanmax(u):.2f} |")
    rows.append("| step-face pressures against the Dahua experiment: normalised error | 0.8–4.3 % horizontal, "
                "0.7–4.7 % vertical | not comparable | | the measured pressures are not in refdata |")
    return "\n".join(rows)


def figures(runs: dict, series: dict, where: Path) -> list[Path]:
    where.mkdir(parents=True, exist_ok=True)
    made = []
    fig, ax = plt.subplots(figsize=(6, 4))
    for hc in TABLE1_HC:
        done = sorted(dx for h, dx in runs if h == hc)
        if not done:
            continue
        _, a = runs[(hc, done[0])]
        for name, prof in a["velocity_profiles"].items():
            ax.plot(prof["u_t_m_per_s"], prof["s_m"], label=f"h_c = {hc} m, dx = {done[0]} m (x = {name} m)")
    ax.set_xlabel("velocity along the pseudo-bottom (m/s)")
    ax.set_ylabel("distance from the pseudo-bottom (m)")
    ax.legend(fontsize=7)
    made.append(where / "velocity_8.1m.png")
    fig.savefig(made[-1], dpi=120, bbox_inches="tight")
    plt.close(fig)
    finest = {hc: min(dx for h, dx in runs if h == hc) for hc in {h for h, _ in runs}}
    if finest:
        hc = 0.0716 if 0.0716 in finest else next(iter(finest))
        _, a = runs[(hc, finest[hc])]
        by = a.get("step_pressures_by_offset", {}).get("by_offset_m", {})
        if by:
            fig, axes = plt.subplots(2, 2, figsize=(9, 6), sharex=True)
            for offset, rows in by.items():
                for r in rows:
                    col = 0 if r["face"] == "horizontal" else 1
                    row = 0 if r["step"] == rows[0]["step"] else 1
                    axes[row, col].plot(r["fraction"], np.asarray(r["p_mean_pa"], float) / 1000.0, "o-",
                                        label=f"{float(offset) / finest[hc]:g} dx off the face")
                    axes[row, col].set_title(f"step {r['step']}, {r['face']} face", fontsize=9)
            for ax in axes.ravel():
                ax.axhline(0.0, color="k", lw=0.5)
                ax.set_ylabel("mean pressure (kPa)")
            for ax in axes[1]:
                ax.set_xlabel("fraction of the face (0 = nook)")
            axes[0, 0].legend(fontsize=7)
            fig.suptitle(f"Meireles-Matos h_c = {hc} m, dx = {finest[hc]} m: step-face pressure by probe offset",
                         fontsize=10)
            made.append(where / "step_pressure_offsets.png")
            fig.savefig(made[-1], dpi=120, bbox_inches="tight")
            plt.close(fig)
    # the cavities (like the paper's Fig. 4) of the finest Meireles-Matos and Dahua-45 runs, as
    # their reports drew them
    cavity_runs = [f"mm_hc0.0716_dx{finest[0.0716]:g}"] if 0.0716 in finest else []
    cavity_runs += [f"dahua45_dx{min(dx for dx, _ in series[45]):g}"] if 45 in series else []
    for name in cavity_runs + [v[2] for v in WALL_VARIANTS if _status(OUT / v[2])[1] is not None]:
        if (OUT / name / "cavities.png").exists():
            made.append(where / f"cavities_{name}.png")
            shutil.copyfile(OUT / name / "cavities.png", made[-1])
    if series:
        fig, ax = plt.subplots(figsize=(6, 4))
        for steps, pts in series.items():
            dx, eff = zip(*sorted(pts))
            line, = ax.plot(dx, eff, "o-", label=f"{steps} steps")
            ref = reference.GU_DAHUA_DISSIPATION_PCT[steps]
            ax.axhline(ref["exp"], color=line.get_color(), ls=":", lw=1)
            ax.axhline(ref["sph"], color=line.get_color(), ls="--", lw=1)
        ax.set_xlabel("dx (m)")
        ax.set_ylabel("dissipation efficiency, end of chute (%)")
        ax.set_title("Dahua: ours (o), paper experiment (:) and SPH at dx 0.004 m (--)", fontsize=9)
        ax.invert_xaxis()
        ax.legend()
        made.append(where / "dahua_convergence.png")
        fig.savefig(made[-1], dpi=120, bbox_inches="tight")
        plt.close(fig)
    return made


def final_runs(runs: dict, series: dict) -> list[str]:
    """The run folders of the finest dx of each Table 1 row, Dahua geometry and the dam break,
    and the other-wall variants: the runs the campaign's results rest on."""
    names = [f"mm_hc{hc:g}_dx{min(dx for h, dx in runs if h == hc):g}" for hc in TABLE1_HC
             if any(h == hc for h, _ in runs)]
    names += [f"dahua{steps}_dx{min(dx for dx, _ in pts):g}" for steps, pts in sorted(series.items())]
    names += [n for n in ("dam_break_dx0.005",) if _status(OUT / n)[0] == "finished"]
    names += [v[2] for v in WALL_VARIANTS if _status(OUT / v[2])[1] is not None]
    return names


def reports(names: list[str], where: Path) -> list[Path]:
    """``sphillway report`` of each run (rewritten with this code), copied to ``where``."""
    from sphillway.outputs.report import write_report
    where.mkdir(parents=True, exist_ok=True)
    made = []
    for name in names:
        made.append(where / f"{name}.html")
        shutil.copyfile(write_report(OUT / name), made[-1])
    return made


DOCS = ROOT / "docs" / "validation"


def update_docs(tables: str, summary: str, stamp: str) -> None:
    """Put ``tables`` (the printed Markdown, its ## as ###) into paper_resolution.md between
    "### Summary" and "## Reading them", and ``summary`` into README.md under its heading
    "## The paper's results and ours", both dated ``stamp``."""
    page = DOCS / "paper_resolution.md"
    text = page.read_text()
    start, end = text.index("### Summary"), text.index("## Reading them")
    body = "#" + tables.replace("\n## ", "\n### ")  # every heading one level down, the first too
    page.write_text(text[:start] + body + "\n\n" + text[end:])
    readme = DOCS / "README.md"
    lines = readme.read_text().split("\n")
    head = next(i for i, line in enumerate(lines) if line.startswith("## The paper's results and ours"))
    first = next(i for i in range(head, len(lines)) if lines[i].startswith("|"))
    last = next(i for i in range(first, len(lines)) if not lines[i].startswith("|"))
    lines[head] = f"## The paper's results and ours (issue 13; measured by {stamp})"
    readme.write_text("\n".join(lines[:first] + summary.split("\n") + lines[last:]))


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--figures", type=Path, help="folder for the figures")
    ap.add_argument("--reports", type=Path, help="folder for the report pages of the final runs")
    ap.add_argument("--update-docs", action="store_true",
                    help="write the tables into docs/validation/paper_resolution.md and README.md")
    args = ap.parse_args()
    t1, runs = table1()
    d, series, by_scheme = dahua()
    summary = summary_table(runs, series, by_scheme)
    tables = "\n".join(["## Summary: the paper's results and ours\n\n" + summary,
                          "\n## Table 1 (Meireles-Matos, inlet-fed)\n\n" + t1,
                          "\n## Cavities and step-face pressures at the finest dx\n\n" + cavities_and_pressures(runs),
                          "\n## Dahua energy dissipation\n\n" + d,
                          "\n## Dam break against Koshizuka & Oka (1996)\n\n" + dam_break(),
                          "\n## Fast eddies: fluid faster than weak compressibility allows\n\n" + fast_eddies()])
    print(tables)
    if args.update_docs:
        update_docs(tables, summary, datetime.now(timezone.utc).strftime("%Y-%m-%d %H:%M UTC"))
    if args.figures:
        for p in figures(runs, series, args.figures):
            print(f"figure: {p}")
    if args.reports:
        for p in reports(final_runs(runs, series), args.reports):
            print(f"report: {p}")
    print(f"\nruns: {OUT}; queued: {sum(len(v) for v in LANES.values())}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
