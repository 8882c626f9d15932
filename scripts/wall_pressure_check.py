"""Walls that carry the pressure (issue 17): the still tank and the dam break with the
paper's DBC, DBC + density diffusion (delta-SPH without the Shepard filter, as DualSPHysics
runs it) and DBC + delta-SPH + the Shepard filter. Writes the table and the figures of
docs/validation/wall_pressure.md.

    NUMBA_NUM_THREADS=1 .venv/bin/python scripts/wall_pressure_check.py [--dx 0.02]
        [--out docs/validation] [--schemes "mDBC + delta" ...]
    NUMBA_NUM_THREADS=1 .venv/bin/python scripts/wall_pressure_check.py --cost   # the cost alone
    .venv/bin/python scripts/wall_pressure_check.py --spillway RUN_DIR ...     # runs side by side

* Hydrostatic tank (1 m wide, 0.5 m deep, 3 s): the pressure of the first fluid column next
  to each side wall, averaged over t = 1-3 s (every 0.05 s), against rho0 g (H - y) at
  every depth below the top three layers; the pressure noise: the RMS over the fluid of p
  minus its kernel (Shepard) average, over rho0 g H, averaged over the same samples.
* Dam break (1 m x 2 m column, 4 m tank, 1.2 s): the pressure at a sensor on the
  downstream wall 0.16 m above the floor (the kernel average of the fluid's pressure a dx
  off the wall surface), every 2 ms: the impact peak's time and value, and the noise (RMS
  of the signal minus its 11-sample running mean, after the impact); the surge front against
  Koshizuka & Oka (1996) as docs/validation reports it (normalised average error, deviation).
* The cost: CPU-us per particle-step of each scheme's tank run (one process, one after the
  other, so the ratios are comparable).
* ``--spillway``: finished spillway runs (their analysis.json, ``sphillway report``) side by
  side: q, head, the depth at the critical section, the cavities (fill, eddies, the gap of
  the stream's lowest particles over the treads), the dissipation at the end of the chute,
  the mean step-face pressures by probe offset, the cost.
"""
from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from sphillway.core import reference
from sphillway.analysis.hydraulics import normalised_average_error
from sphillway.cases import PRESET_SCHEME, build_preset
from sphillway.cases.casefile import scheme_from_values
from sphillway.physics.interpolation import kernel_average
from sphillway.physics.kernels import WENDLAND
from sphillway.core.schedules import TimeInterval
from sphillway.simulation import Simulation
from sphillway.core.state import FLUID, WALL

SCHEMES = {"DBC": {}, "DBC + delta": {"delta": 0.1, "shepard_every": 0},
           "DBC + delta + Shepard": {"delta": 0.1},
           "mDBC": {"boundary": "mdbc"},
           "mDBC + delta": {"boundary": "mdbc", "delta": 0.1, "shepard_every": 0}}
SENSOR_Y = 0.16  # m above the floor, on the downstream wall


def _scheme(preset: str, values: dict):
    return scheme_from_values(values, PRESET_SCHEME[preset])


def tank(values: dict, dx: float) -> dict:
    case = build_preset("hydrostatic-tank", dx=dx, t_end=3.0, scheme=_scheme("hydrostatic-tank", values))
    depth, width = case.parameters["water_depth_m"], case.parameters["tank_width_m"]
    rho0, g = case.eos.rho0, case.scheme.gravity
    h = case.scheme.smoothing_length(dx)
    rows = int(round(depth / dx))
    p_sum, y_sum, n_sum = np.zeros(rows), np.zeros(rows), np.zeros(rows)
    wall_sum, wall_y, wall_n = np.zeros(rows), np.zeros(rows), np.zeros(rows)
    noise = []
    sim = Simulation(case, snapshots=False, progress_seconds=1e9)

    def sample(s):
        if s.t < 1.0 - 1e-9:
            return
        p = s.particles
        fluid = p.kind == FLUID
        pres = case.eos.pressure(p.rho)
        first = fluid & ((p.x < dx) | (p.x > width - dx))  # the column next to each wall
        k = np.clip(np.floor(p.y[first] / dx).astype(int), 0, rows - 1)
        np.add.at(p_sum, k, pres[first])
        np.add.at(y_sum, k, p.y[first])
        np.add.at(n_sum, k, 1)
        # the wall particles' front layer (dx/2 behind each side wall's surface), below the water
        behind = np.where(p.x < 0.5 * width, -p.x, p.x - width)  # distance behind the side wall surface
        front = (p.kind == WALL) & (np.abs(behind - 0.5 * dx) < 0.1 * dx) & \
            (p.y > 0.0) & (p.y < depth)
        k = np.clip(np.floor(p.y[front] / dx).astype(int), 0, rows - 1)
        np.add.at(wall_sum, k, pres[front])
        np.add.at(wall_y, k, p.y[front])
        np.add.at(wall_n, k, 1)
        smooth, _ = kernel_average(p.x[fluid], p.y[fluid], p, [pres], h, min_fill=0.0)
        noise.append(float(np.sqrt(np.mean((pres[fluid] - smooth[0]) ** 2)) / (rho0 * g * depth)))

    sim.add_callback(TimeInterval(0.05), sample)
    summary = sim.run()
    ok = n_sum > 0
    y_mean = y_sum[ok] / n_sum[ok]
    expected = rho0 * g * (depth - y_mean)
    deviation = (p_sum[ok] / n_sum[ok] - expected) / expected
    below = y_mean < depth - 3 * dx  # below the top three layers
    on = wall_n > 0
    wall_y_mean = wall_y[on] / wall_n[on]
    wall_expected = rho0 * g * (depth - wall_y_mean)
    wall_deviation = (wall_sum[on] / wall_n[on] - wall_expected) / wall_expected
    wall_below = wall_y_mean < depth - 3 * dx
    return {"y_m": y_mean.tolist(), "deviation": deviation.tolist(),
            "max_abs_deviation_below_top3": float(np.max(np.abs(deviation[below]))),
            "wall_y_m": wall_y_mean.tolist(), "wall_deviation": wall_deviation.tolist(),
            "wall_max_abs_deviation_below_top3": float(np.max(np.abs(wall_deviation[wall_below]))),
            "noise_over_rho_g_H": float(np.mean(noise)), "samples": len(noise),
            "cpu_us_per_particle_step": summary["cpu_us_per_particle_step"], "steps": summary["steps"]}


def dam_break(values: dict, dx: float) -> dict:
    """The preset's dam break with one sensor on the downstream wall (the preset's
    ``sensors``: the kernel average a dx off the wall), sampled every 2 ms."""
    case = build_preset("dam-break", dx=dx, t_end=1.2, scheme=_scheme("dam-break", values),
                        sensors=[[4.0, SENSOR_Y]], sensor_interval=0.002)
    sim = Simulation(case, snapshots=False, progress_seconds=1e9)
    sim.run()
    samples = sim.gauges.samples["wall_pressure"]
    times, pressures = samples["t"], np.nan_to_num(np.asarray(samples["p"], float)[:, 0])  # dry: 0
    rows = sim.series_rows
    width = case.parameters["column_width_m"]
    ts, front = np.array([r["t"] for r in rows]), np.array([r["front_x"] for r in rows])
    T, dev = reference.front_deviation(ts, front, width)
    z_sph = np.interp(T, *reference.dam_break_nondimensional(ts, front, width))
    z_exp = np.interp(T, reference.KOSHIZUKA_OKA_T, reference.KOSHIZUKA_OKA_Z)
    t, pr = np.array(times), np.array(pressures)
    peak = int(np.argmax(pr))
    wet = np.flatnonzero(pr > 0)
    after = slice(peak, None)
    running = np.convolve(pr, np.ones(11) / 11, mode="same")
    return {"t_s": t.tolist(), "p_pa": pr.tolist(), "arrival_s": float(t[wet[0]]) if wet.size else None,
            "peak_s": float(t[peak]), "peak_pa": float(pr[peak]),
            "noise_pa": float(np.sqrt(np.mean((pr[after] - running[after])[5:-5] ** 2))),
            "front": {"T": T.tolist(), "deviation_pct": (100 * dev).tolist(),
                      "normalised_average_error": normalised_average_error(z_sph, z_exp)}}


def cost(dx: float, repeat: int = 2) -> dict:
    """CPU-us per particle-step of each scheme on the still tank (1 s), interleaved ``repeat``
    times in this process, the best of each (noise only adds time): pause other work first."""
    best = {}
    for name, values in SCHEMES.items():  # compile every scheme's pass first
        Simulation(build_preset("hydrostatic-tank", dx=0.05, t_end=0.01, scheme=_scheme("hydrostatic-tank", values)),
                   snapshots=False, progress_seconds=1e9).run()
    for _ in range(repeat):
        for name, values in SCHEMES.items():
            case = build_preset("hydrostatic-tank", dx=dx, t_end=1.0, scheme=_scheme("hydrostatic-tank", values))
            s = Simulation(case, snapshots=False, progress_seconds=1e9).run()
            best[name] = min(best.get(name, 1e9), s["cpu_us_per_particle_step"])
    return best


def _face_means(by_offset: dict, steps=(4, 8)) -> str:
    """'h, v / h, v' mean pressures (Pa) of the horizontal and vertical faces of ``steps``."""
    parts = []
    for step in steps:
        faces = {f["face"]: f for f in by_offset if f["step"] == step}
        vals = []
        for face in ("horizontal", "vertical"):
            p = [v for v in faces.get(face, {}).get("p_mean_pa", []) if v is not None]
            vals.append(f"{np.mean(p):.0f}" if p else "dry")
        parts.append(", ".join(vals))
    return " / ".join(parts)


def spillway_table(runs: list[Path]) -> list[str]:
    """Markdown rows comparing finished spillway runs (their analysis.json and summary.json)."""
    data = [(json.loads((r / "analysis.json").read_text()), json.loads((r / "summary.json").read_text()))
            for r in runs]
    rows = [("run", lambda a, s: f"`{a['case']}` {s['scheme'].get('boundary', 'dbc')}"
             f"{' + delta' if s['scheme'].get('diffusion') else ''}"),
            ("q at mid-crest (mass estimate), steady window (m²/s)", lambda a, s: f"{a['discharge']['q_mass_m2_per_s']:.5f}"),
            ("upstream total head H0 (m)", lambda a, s: f"{a['energy']['upstream_head_m']:.4f}"),
            ("depth at the critical section / h_c", lambda a, s: f"{a['crest']['d_critical_over_h_c']:.3f}"),
            ("cavity fill fraction, mean of the steps", lambda a, s: f"{a['cavities']['mean_fill_fraction']:.3f}"),
            ("cavities with a resolved eddy", lambda a, s: f"{a['cavities']['cavities_with_eddy']} of {len(a['cavities']['steps'])}"),
            ("lowest fluid over the treads' middle half (dx)", lambda a, s: f"{a['cavities']['mean_tread_gap_dx']:.2f}"),
            ("dissipation at the end of the chute", lambda a, s: f"{100 * a['energy']['efficiency_chute_end']:.1f} %")]
    for off in data[0][0]["step_pressures_by_offset"]["offsets_dx"]:
        rows.append((f"mean step-face pressure, steps 4 / 8, horizontal, vertical, probes {off:g} dx off (Pa)",
                     lambda a, s, off=off: _face_means(a["step_pressures_by_offset"]["by_offset_m"][
                         f"{off * a['dx_m']:.6g}"])))
    rows.append(("CPU-us per particle-step", lambda a, s: f"{s.get('cpu_us_per_particle_step', float('nan')):.3f}"))
    return [f"| {name} | " + " | ".join(fn(a, s) for a, s in data) + " |" for name, fn in rows]


def figures(results: dict, out: Path) -> list[Path]:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    paths = []
    fig, ax = plt.subplots(figsize=(6, 4.5), constrained_layout=True)
    for name, r in results.items():
        line, = ax.plot(100 * np.array(r["tank"]["deviation"]), r["tank"]["y_m"], "o-", ms=3, label=name)
        if r["scheme"].get("boundary") == "mdbc":
            ax.plot(100 * np.array(r["tank"]["wall_deviation"]), r["tank"]["wall_y_m"], "--", color=line.get_color(),
                    label=f"{name}: the wall particles' front layer")
    ax.axvspan(-2, 2, color="0.9", label="+-2 % (issue 17)")
    ax.axvline(100 * (1 / WENDLAND.lattice_gradient_factor(1.3) - 1), color="k", lw=0.8, ls=":",
               label="1 / kappa - 1: the SPH gradient's lattice factor")
    ax.set_xlim(-12, 15)  # the top three layers (off the goal) run off the plot
    ax.set_xlabel("first fluid column (wall layer): p / rho0 g (H - y) - 1 (%)")
    ax.set_ylabel("y (m)")
    ax.set_title("Hydrostatic tank, t = 1-3 s, next to the side walls")
    ax.legend(fontsize=8)
    paths.append(out / "wall_pressure_tank.png")
    fig.savefig(paths[-1], dpi=120)
    plt.close(fig)
    fig, ax = plt.subplots(figsize=(8, 4), constrained_layout=True)
    for name, r in results.items():
        ax.plot(r["dam_break"]["t_s"], np.array(r["dam_break"]["p_pa"]) / 1e3, lw=0.8, label=name)
    ax.set_xlabel("t (s)")
    ax.set_ylabel("p (kPa)")
    ax.set_title(f"Dam break: pressure on the downstream wall, {SENSOR_Y} m above the floor")
    ax.legend(fontsize=8)
    paths.append(out / "wall_pressure_dam_break.png")
    fig.savefig(paths[-1], dpi=120)
    plt.close(fig)
    return paths


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--dx", type=float, default=0.02)
    ap.add_argument("--out", type=Path, default=Path("docs/validation"))
    ap.add_argument("--cost", action="store_true", help="only the cost of each scheme (tank, 1 s, best of 2)")
    ap.add_argument("--spillway", type=Path, nargs="+", help="finished spillway run folders to compare")
    ap.add_argument("--schemes", nargs="+", choices=list(SCHEMES),
                    help="run only these schemes, replacing their entries in OUT/wall_pressure.json")
    args = ap.parse_args()
    if args.spillway:
        print("\n".join(spillway_table(args.spillway)))
        return 0
    if args.cost:
        costs = cost(args.dx)
        for name, us in costs.items():
            print(f"{name:22s} {us:.3f} CPU-us per particle-step ({us / costs['DBC']:.2f} x DBC)")
        return 0
    path = args.out / "wall_pressure.json"
    results = json.loads(path.read_text()) if args.schemes and path.exists() else {}
    for name, values in SCHEMES.items():
        if args.schemes and name not in args.schemes:
            continue
        results[name] = {"scheme": values, "tank": tank(values, args.dx), "dam_break": dam_break(values, args.dx)}
        r = results[name]
        print(f"{name:22s} tank: first column within {100 * r['tank']['max_abs_deviation_below_top3']:.2f} % "
              f"below the top 3 layers, noise {r['tank']['noise_over_rho_g_H']:.4f} rho g H, "
              f"{r['tank']['cpu_us_per_particle_step']:.3f} CPU-us/particle-step; dam break: wet at "
              f"{r['dam_break']['arrival_s']} s, peak {r['dam_break']['peak_pa'] / 1e3:.2f} kPa at "
              f"{r['dam_break']['peak_s']:.3f} s, noise {r['dam_break']['noise_pa'] / 1e3:.2f} kPa; front against "
              f"Koshizuka & Oka: {100 * r['dam_break']['front']['normalised_average_error']:.2f} %, deviation "
              f"{min(r['dam_break']['front']['deviation_pct']):+.1f} to {max(r['dam_break']['front']['deviation_pct']):+.1f} %",
              flush=True)
    args.out.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps({k: results[k] for k in SCHEMES if k in results}))
    for path in figures(results, args.out):
        print(path)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
