"""One PNG of several methods' pose tracks over the workspace (``ampt compare --plot``).

One panel per method, on common axes: the pose boxes of an interval method
(coloured by their certified mode, as ``boxes.png``) or the points of the
newton tracker (coloured by the sign of det A it claims), the true path when
a truth file is known (black dashes, drawn over the boxes), and the Type 2
locus (black line, the zero contour of ``robot.type2_field``).  The file's
suffix picks the format (png, pdf, svg; ``dpi`` for PNG), written atomically
by :func:`ampt_cli.report.plots.save_figure`.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # files only, no screen
import numpy as np  # noqa: E402
from matplotlib.collections import PatchCollection  # noqa: E402
from matplotlib.colors import to_rgba  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402
from matplotlib.patches import Patch, Rectangle  # noqa: E402

from ampt_cli.report.plots import DEFAULT_DPI, MODE_COLOURS, MODE_LABELS, save_figure  # noqa: E402

__all__ = ["plot_compare", "plot_tracks", "tracks_figure"]

_MODE_COLOURS = MODE_COLOURS
_MARGIN = 0.03  # m around the paths: wider boxes are cut at the frame


def _centres(rows: list[dict], boxes: bool) -> np.ndarray:
    if boxes:
        return np.array([[0.5 * (r["x_lo"] + r["x_hi"]), 0.5 * (r["y_lo"] + r["y_hi"])] for r in rows])
    return np.array([[r["x"], r["y"]] for r in rows])


def _limits(panels, truth) -> tuple[np.ndarray, np.ndarray]:
    pts = [_centres(rows, boxes) for _, rows, boxes in panels if rows]
    if truth is not None and truth.x is not None:
        pts.append(np.stack([truth.x, truth.y], axis=-1))
    allp = np.concatenate(pts) if pts else np.zeros((1, 2))
    allp = allp[np.all(np.isfinite(allp), axis=1)]
    # newton may wander far off: frame the middle 98 % of the points
    lo = np.percentile(allp, 1, axis=0) - _MARGIN
    hi = np.percentile(allp, 99, axis=0) + _MARGIN
    half = 0.5 * np.max(hi - lo)  # a square frame: equal axes without thin panels
    centre = 0.5 * (lo + hi)
    return centre - half, centre + half


def _final_rest(panels, extra, truth) -> tuple[float, ...]:
    """The pose coordinates beyond x, y at the end (the locus is drawn there): the first method's last row."""
    if not extra:
        return ()
    for _, rows, boxes in panels:
        if rows:
            r = rows[-1]
            return tuple(0.5 * (r[f"{n}_lo"] + r[f"{n}_hi"]) if boxes else r[n] for n in extra)
    return (0.0,) * len(extra)


def plot_tracks(path: Path, panels, robot, title: str, truth=None, subtitles=None, dpi: int = DEFAULT_DPI) -> str:
    """Write one figure, one panel per ``(label, rows, boxes)``; returns its path.

    ``rows`` are an interval tracker's step rows (``boxes=True``: ``x_lo ..
    y_hi, mode``) or the newton rows (``x, y, mode``); ``truth`` a
    ``compare.Truth`` or None.  The format is ``path``'s suffix.
    """
    return save_figure(tracks_figure(panels, robot, title, truth, subtitles), path, dpi)


def tracks_figure(panels, robot, title: str, truth=None, subtitles=None) -> Figure:
    """The figure of :func:`plot_tracks` (not written)."""
    n = len(panels)
    ncols = 1 if n == 1 else 2
    nrows = (n + ncols - 1) // ncols
    fig = Figure(figsize=(5.2 * ncols, 4.6 * nrows + 0.5), layout="constrained")
    axes = fig.subplots(nrows, ncols, squeeze=False, sharex=True, sharey=True)
    lo, hi = _limits(panels, truth)
    gx, gy = np.meshgrid(np.linspace(lo[0], hi[0], 240), np.linspace(lo[1], hi[1], 240))
    field = getattr(robot, "type2_field", None)
    from ampt_cli.robots.base import pose_names

    from ampt_cli.report.plots import _units

    extra = pose_names(robot)[2:]
    units = _units(robot)
    rest = _final_rest(panels, extra, truth)
    det = (field(gx, gy, rest) if extra else field(gx, gy)) if field is not None else None
    for k, (label, rows, boxes) in enumerate(panels):
        ax = axes[k // ncols][k % ncols]
        if rows and boxes:
            rects = [Rectangle((r["x_lo"], r["y_lo"]), r["x_hi"] - r["x_lo"], r["y_hi"] - r["y_lo"]) for r in rows]
            modes = [int(r["mode"]) for r in rows]
            ax.add_collection(PatchCollection(
                rects, facecolors=[to_rgba(_MODE_COLOURS[m], 0.15) for m in modes],
                edgecolors=[to_rgba(_MODE_COLOURS[m], 0.85) for m in modes], linewidths=0.5, zorder=1,
            ))
        elif rows:
            c = _centres(rows, False)
            ax.plot(c[:, 0], c[:, 1], color="0.7", linewidth=0.6, zorder=1)
            ax.scatter(c[:, 0], c[:, 1], s=6, c=[_MODE_COLOURS[int(r["mode"])] for r in rows], zorder=2)
        if truth is not None and truth.x is not None:  # over the boxes: the path they should hold
            ax.plot(truth.x, truth.y, "k--", linewidth=0.9, zorder=5, gid="truth")
        if det is not None and np.nanmin(det) < 0 < np.nanmax(det):
            ax.contour(gx, gy, det, levels=[0.0], colors="k", linewidths=1.2, zorder=3)
        ax.set_xlim(lo[0], hi[0])
        ax.set_ylim(lo[1], hi[1])
        ax.set_aspect("equal")
        ax.set_title(subtitles[k] if subtitles else label, fontsize=8)
        ax.set_xlabel(f"x ({units[0]})")
        ax.set_ylabel(f"y ({units[1]})")
    for k in range(n, nrows * ncols):
        axes[k // ncols][k % ncols].set_visible(False)
    handles = [Patch(facecolor=to_rgba(_MODE_COLOURS[m], 0.35), edgecolor=_MODE_COLOURS[m], label=MODE_LABELS[m])
               for m in (1, -1, 0)]
    if det is not None and np.nanmin(det) < 0 < np.nanmax(det):
        handles.append(Line2D([], [], color="k", linewidth=1.2, label="Type 2 locus"))
    if truth is not None and truth.x is not None:
        handles.append(Line2D([], [], color="k", linestyle="--", linewidth=0.9, label="truth"))
    fig.legend(handles=handles, loc="outside lower center", ncols=len(handles), fontsize=8, frameon=False)
    fig.suptitle(f"{title}: the methods' pose tracks over the workspace", fontsize=9)
    return fig


def _mode(m: int) -> str:
    return {1: "+1", -1: "-1"}.get(int(m), "none")


def plot_compare(path: Path, result, robot, dpi: int = DEFAULT_DPI) -> str:
    """The figure of a ``compare.CompareResult``: one panel per method (format: ``path``'s suffix)."""
    panels, subtitles = [], []
    for m in result.methods:
        panels.append((m.method, m.rows, m.certified))
        right = "" if m.mode_right is None else (", right" if m.mode_right else ", WRONG")
        subtitles.append(f"{m.method}: {m.verdict}, final mode {_mode(m.final_mode)}{right}")
    return plot_tracks(path, panels, robot, Path(result.log).stem, result.truth, subtitles, dpi)
