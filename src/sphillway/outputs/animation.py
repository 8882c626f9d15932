"""Animations of a run's particle snapshots: ``sphillway animate DIR`` writes
``animation.mp4`` (H.264 through the ffmpeg that imageio-ffmpeg packages) and
``animation.gif`` (smaller, for the HTML report), fluid coloured by speed (m/s) or pressure
(kPa), walls grey, an inlet's buffer light blue, with the time stamp, a scale bar and a colour bar.

The snapshots stream from ``snapshots.h5`` one frame at a time (two passes: the colour
limits over the whole series first, so a colour means the same in every frame); no more
than one frame's particles and one rendered image are in memory. A run with a Froude scale
(the ``spillway`` preset's ``scale``) shows prototype time and lengths beside the model's.
"""
from __future__ import annotations

import logging
import math
from contextlib import ExitStack
from pathlib import Path

import numpy as np

from ..io.atomic import atomic_path
from ..io.hdf5 import iter_snapshots, read_snapshots, snapshot_times
from ..core.state import BUFFER, FLUID

log = logging.getLogger(__name__)

COLOURS = {"speed": ("speed (m/s)", "viridis"), "pressure": ("pressure (kPa)", "coolwarm")}
MP4, GIF = "animation.mp4", "animation.gif"
MACRO_BLOCK = 16  # H.264 frames in multiples of 16 pixels
GIF_WIDTH = 640   # px: the report's copy


class AnimationError(ValueError):
    """A run folder that cannot be animated (no or one snapshot, a bad option)."""


def _values(arrays: dict, color: str) -> np.ndarray:
    if color == "speed":
        return np.hypot(arrays["u"], arrays["v"])
    return arrays["p"] / 1e3


def colour_limits(path: Path, color: str) -> tuple[float, float]:
    """Limits over every frame's fluid: speed 0 to the largest 99.5th percentile, pressure
    the lowest 1st to the highest 99th percentile (a few spiking particles would otherwise
    wash the colours out)."""
    lo, hi = math.inf, -math.inf
    fields = ("u", "v", "kind") if color == "speed" else ("p", "kind")
    for _, a in iter_snapshots(path, fields):
        values = _values(a, color)[a["kind"] == FLUID]
        if values.size:
            if color == "speed":
                lo, hi = 0.0, max(hi, float(np.percentile(values, 99.5)))
            else:
                lo, hi = min(lo, float(np.percentile(values, 1))), max(hi, float(np.percentile(values, 99)))
    if not math.isfinite(hi) or hi <= lo:
        lo, hi = (0.0, 1.0) if not math.isfinite(lo) else (lo, lo + 1.0)
    return lo, hi


def _nice_length(span: float) -> float:
    """A round length near a fifth of ``span`` (1, 2 or 5 x 10^k m)."""
    target = span / 5.0
    k = math.floor(math.log10(target))
    return min((m * 10.0 ** k for m in (1, 2, 5, 10)), key=lambda v: abs(v - target))


def write_animation(run_dir, color: str = "speed", fps: float = 10.0, gif: bool = True, width: int = 1280,
                    scale: float = 1.0) -> list[Path]:
    """Write ``animation.mp4`` (and ``animation.gif``) into ``run_dir`` from its snapshots;
    returns the paths. ``scale``: the Froude length ratio prototype/model (1: model only)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    from mpl_toolkits.axes_grid1.anchored_artists import AnchoredSizeBar

    if color not in COLOURS:
        raise AnimationError(f"--color {color!r}: allowed {' or '.join(map(repr, COLOURS))}")
    if not (math.isfinite(fps) and 1.0 <= fps <= 60.0):
        raise AnimationError(f"--fps {fps}: allowed range 1 to 60 frames a second")
    run_dir = Path(run_dir)
    path = run_dir / "snapshots.h5"
    if not path.is_file():
        raise AnimationError(f"{run_dir}: no snapshots.h5 (the run was made with --no-snapshots?)")
    times = snapshot_times(path)
    if len(times) < 2:
        raise AnimationError(f"{run_dir}: {len(times)} snapshot(s); an animation needs at least 2 (a longer run, "
                             f"or a shorter snapshot interval: the spillway preset's snapshot_every)")
    lim = colour_limits(path, color)
    first = read_snapshots(path, indices=[0])[0][1]
    x0, x1 = float(first["x"].min()), float(first["x"].max())
    y0, y1 = float(first["y"].min()), float(first["y"].max())
    pad = 0.02 * max(x1 - x0, y1 - y0)
    x0, x1, y0, y1 = x0 - pad, x1 + pad, y0 - pad, y1 + pad
    axes_w = 0.86  # of the figure: the rest for the colour bar
    height = int(math.ceil(max(width * (y1 - y0) / (x1 - x0) / axes_w + 60, 240) / MACRO_BLOCK) * MACRO_BLOCK)
    width = int(math.ceil(width / MACRO_BLOCK) * MACRO_BLOCK)
    dpi = 100
    fig = Figure(figsize=(width / dpi, height / dpi), dpi=dpi)
    canvas = FigureCanvasAgg(fig)
    ax = fig.add_axes((0.075, 0.07, axes_w - 0.075, 0.88))
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    ax.set_aspect("equal", adjustable="box")
    ax.set_xlabel("x (m, model)" if scale != 1.0 else "x (m)")
    ax.set_ylabel("y (m)")
    dx_px = width * axes_w / (x1 - x0)  # pixels a metre
    with_dx = _dx(path)
    size = max(0.3, (with_dx * dx_px * 72.0 / dpi) ** 2)
    label, cmap = COLOURS[color]
    walls = ax.scatter([], [], s=size, c="0.6", marker="s", linewidths=0)
    feed = ax.scatter([], [], s=size, c="lightsteelblue", linewidths=0)
    fluid = ax.scatter([], [], s=size, c=[], cmap=cmap, vmin=lim[0], vmax=lim[1], linewidths=0)
    cax = fig.add_axes((axes_w + 0.01, 0.15, 0.015, 0.7))
    fig.colorbar(fluid, cax=cax, label=label)
    stamp = ax.text(0.01, 0.97, "", transform=ax.transAxes, va="top", fontsize=11,
                    bbox=dict(facecolor="white", alpha=0.8, edgecolor="none"))
    bar = _nice_length(x1 - x0)
    bar_label = f"{bar:g} m" + (f" (prototype {bar * scale:g} m)" if scale != 1.0 else "")
    ax.add_artist(AnchoredSizeBar(ax.transData, bar, bar_label, "lower right", pad=0.4, frameon=True,
                                  size_vertical=(y1 - y0) * 0.006))
    out = [run_dir / MP4] + ([run_dir / GIF] if gif else [])
    with ExitStack() as files:  # each written to a temporary name, renamed only when complete
        tmp = [files.enter_context(atomic_path(p)) for p in out]
        _write_frames(tmp, path, times, canvas, walls, feed, fluid, stamp, color, scale, width, height, fps)
    log.info("animation: %d frames at %g fps: %s", len(times), fps, ", ".join(str(p) for p in out))
    return out


def _write_frames(paths, snapshots, times, canvas, walls, feed, fluid, stamp, color, scale, width, height, fps):
    """Every snapshot drawn into the figure's artists and sent to the MP4 (``paths[0]``) and
    the GIF (``paths[1]``, if any)."""
    import imageio.v2 as imageio
    import imageio_ffmpeg
    mp4 = imageio_ffmpeg.write_frames(str(paths[0]), (width, height), fps=fps, codec="libx264",
                                      pix_fmt_in="rgb24", pix_fmt_out="yuv420p", macro_block_size=MACRO_BLOCK,
                                      ffmpeg_log_level="error")
    mp4.send(None)
    step = max(1, int(round(width / GIF_WIDTH)))
    gif_writer = imageio.get_writer(paths[1], mode="I", duration=1000.0 / fps, loop=0) if len(paths) > 1 else None
    try:
        for k, (t, a) in enumerate(iter_snapshots(snapshots, ("x", "y", "u", "v", "p", "kind"))):
            is_fluid, is_buffer = a["kind"] == FLUID, a["kind"] == BUFFER
            is_wall = ~is_fluid & ~is_buffer
            walls.set_offsets(np.column_stack([a["x"][is_wall], a["y"][is_wall]]))
            feed.set_offsets(np.column_stack([a["x"][is_buffer], a["y"][is_buffer]]))
            fluid.set_offsets(np.column_stack([a["x"][is_fluid], a["y"][is_fluid]]))
            fluid.set_array(_values(a, color)[is_fluid])
            stamp.set_text(f"t = {t:.2f} s" + (f"  (prototype {t * math.sqrt(scale):.1f} s)" if scale != 1.0 else ""))
            canvas.draw()
            frame = np.ascontiguousarray(np.asarray(canvas.buffer_rgba())[:, :, :3])
            mp4.send(frame)
            if gif_writer is not None:
                gif_writer.append_data(frame[::step, ::step])
            log.debug("frame %d / %d (t = %.3f s)", k + 1, len(times), t)
    finally:
        mp4.close()
        if gif_writer is not None:
            gif_writer.close()


def _dx(path: Path) -> float:
    import h5py
    with h5py.File(path, "r") as f:
        return float(f.attrs.get("dx", 0.01))
