"""The sweep's comparison page ``sweep.html``: the table of runs, the best variant by the
sweep's criterion (stated on the page), and figures of the results against the varied key
(with the Dahua chutes the paper's dissipation values beside them)."""
from __future__ import annotations

import html
import math
from pathlib import Path

import numpy as np

from ..outputs.plotting import save_figure, plt
from ..io.atomic import write_text_atomic
from ..outputs.report import STYLE, SCRIPT, figure_html, html_table
from ..core.reference import GU_DAHUA_DISSIPATION_PCT, GU_SOURCE
from .runner import COLUMNS
from .spec import RANKINGS, SweepSpec, Variant


def ranking(rows: dict, rank_by: str) -> list[str]:
    """Finished variants from best to worst by ``rank_by``."""
    scored = [(r[rank_by], name) for name, r in rows.items()
              if r.get("status") == "finished" and r.get(rank_by) is not None and math.isfinite(r[rank_by])]
    return [name for _, name in sorted(scored, reverse=True)]


def best_variant(rows: dict, rank_by: str) -> str | None:
    """The finished variant with the highest ``rank_by`` value, or None."""
    order = ranking(rows, rank_by)
    return order[0] if order else None


def paper_ranking_text(variants: list[Variant], rows: dict, rank_by: str) -> str:
    """For the Dahua chutes: this sweep's order of the step counts beside the paper's."""
    steps = {v.name: rows.get(v.name, {}).get("steps") for v in variants}
    if not rank_by.startswith("efficiency") or not all(s in GU_DAHUA_DISSIPATION_PCT for s in steps.values()):
        return ""
    ours = " > ".join(f"{steps[n]} steps" for n in ranking(rows, rank_by))
    paper = {kind: " > ".join(f"{s} steps" for s in sorted(set(steps.values()),
                                                              key=lambda s: -GU_DAHUA_DISSIPATION_PCT[s][kind]))
             for kind in ("exp", "sph")}
    return (f"<p>Dissipation ranking, this sweep: {html.escape(ours) or '-'}; Gu et al. (2017): experiment "
            f"{html.escape(paper['exp'])}, SPH {html.escape(paper['sph'])}.</p>")


def _x_axis(variants: list[Variant], rows: dict):
    """(label, x values, tick labels): the number of steps when it differs, else the first
    varied key (by position for categories)."""
    steps = [rows.get(v.name, {}).get("steps") for v in variants]
    if all(s is not None for s in steps) and len(set(steps)) > 1:
        return "number of steps", np.array(steps, float), [str(s) for s in steps]
    keys = list(variants[0].options) if variants and variants[0].options else []
    if not keys or any(keys[0] not in v.options for v in variants):
        return "variant", np.arange(len(variants), dtype=float), [v.name for v in variants]
    vals = [v.options[keys[0]] for v in variants]
    if all(isinstance(x, (int, float)) for x in vals):
        return keys[0], np.array(vals, float), [f"{x:g}" for x in vals]
    return keys[0], np.arange(len(vals), dtype=float), [str(x) for x in vals]


def comparison_figure(variants: list[Variant], rows: dict, best: str | None, path: Path) -> Path:
    label, x, ticks = _x_axis(variants, rows)
    fig, (ax_e, ax_p) = plt.subplots(1, 2, figsize=(11, 4.2), constrained_layout=True)

    def col(key):
        return np.array([np.nan if rows.get(v.name, {}).get(key) is None else rows[v.name][key] for v in variants],
                        float)
    ax_e.plot(x, 100 * col("efficiency_chute_end"), "o-", label="this sweep: end of the chute")
    ax_e.plot(x, 100 * col("efficiency_toe"), "s--", label="this sweep: toe (incl. the jump)")
    steps = [rows.get(v.name, {}).get("steps") for v in variants]
    if label == "number of steps" and all(s in GU_DAHUA_DISSIPATION_PCT for s in steps):
        ax_e.plot(x, [GU_DAHUA_DISSIPATION_PCT[s]["exp"] for s in steps], "k*", ms=10, label="Gu et al. 2017 experiment")
        ax_e.plot(x, [GU_DAHUA_DISSIPATION_PCT[s]["sph"] for s in steps], "kx", ms=8, label="Gu et al. 2017 SPH")
    p_min = col("min_vertical_pressure_pa") / 1e3
    ax_p.plot(x, p_min, "o-")
    if not np.isfinite(p_min).any():
        ax_p.text(0.5, 0.5, "not resolved in any run:\nthe vertical-face probes are wet\nin < 50 % of the samples",
                  ha="center", va="center", transform=ax_p.transAxes)
    for ax in (ax_e, ax_p):
        ax.set_xticks(x, ticks)
        ax.set_xlabel(label)
        if best is not None:
            k = [v.name for v in variants].index(best)
            ax.axvline(x[k], color="tab:green", alpha=0.3, lw=6, label=f"best: {best}")
    ax_e.set_ylabel("energy dissipation efficiency (%)")
    ax_e.set_title("Energy dissipation")
    ax_e.legend(fontsize=7)
    ax_p.set_ylabel("minimum mean pressure on the vertical faces (kPa)")
    ax_p.set_title("Vertical step faces")
    return save_figure(fig, path)


def write_page(spec: SweepSpec, variants: list[Variant], rows: dict, out_dir: Path,
               sessions: list[dict] | None = None) -> Path:
    best = best_variant(rows, spec.rank_by)
    fig = comparison_figure(variants, rows, best, out_dir / "sweep_comparison.png")
    keys = sorted({k for v in variants for k in v.options})
    header = ["variant", *keys, *COLUMNS[1:]]
    table_rows = [[v.name, *[v.options.get(k, "") for k in keys],
                   *[rows.get(v.name, {}).get(c) for c in COLUMNS[1:]]] for v in variants]
    done = sum(r.get("status") == "finished" for r in rows.values())
    verdict = (f"<p class='ok'>Best variant: <b>{html.escape(best)}</b> — criterion: "
               f"{html.escape(RANKINGS[spec.rank_by])} (<code>{spec.rank_by}</code>) among the finished runs.</p>"
               if best else "<p class='warn'>No finished run to rank.</p>")
    across = {v.name: rows.get(v.name, {}).get("particles_across_flow") for v in variants}
    thin = [name for name, n in across.items() if n is not None and not n >= 4]
    if thin:
        verdict += (f"<p class='warn'>Under-resolved (fewer than 4 particles across the chute flow): "
                    f"{html.escape(', '.join(thin))}. The ranking may follow the resolution rather than the "
                    f"design; refine dx before choosing.</p>")
    body = [f"<h1>sphillway sweep: {html.escape(spec.base)}</h1>",
            f"<p>{len(variants)} variants, {done} finished"
            + (f"; wall time {sum(x['wall_s'] for x in sessions):.0f} s over {len(sessions)} invocation(s) "
               f"of the sweep" if sessions else "") + ". Each run's own report is "
            "<code>VARIANT/report.html</code>.</p>", verdict, paper_ranking_text(variants, rows, spec.rank_by),
            html_table(header, table_rows),
            f"<p class='small'>Paper values: {html.escape(GU_SOURCE)} §5.4.</p>",
            "<h2>Figures</h2>", figure_html(fig)]
    page = (f"<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'><title>sweep {html.escape(spec.base)}</title>"
            f"<style>{STYLE}</style><script>{SCRIPT}</script></head><body>" + "\n".join(body) + "</body></html>")
    path = out_dir / "sweep.html"
    write_text_atomic(path, page)
    return path
