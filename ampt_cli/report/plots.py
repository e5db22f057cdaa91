"""Figures of a run: boxes over the workspace (the paper's Fig. 3), box widths
over time (Fig. 4) and contraction efficiency over time (Fig. 5); for a pose
with more coordinates than x, y (the 3-RPR's orientation φ), their boxes over
time, and the Type 2 locus of Fig. 3 drawn at the final orientation.

Every figure is built by a function that returns the matplotlib ``Figure``
(:func:`run_figures`, for the tests and for callers that want to restyle),
and written by :func:`plot_run` through :func:`save_figure`: atomically, in
PNG (``dpi``) or a vector format (PDF, SVG).

``boxes`` carries a legend (modes, Type 2 locus, truth, start, end, the time
the final mode became certain), filled boxes (undecided ones as faint
outlines), limits set to the data with a margin at equal aspect (the panel
at most 1:1.6, :data:`BOXES_MAX_RATIO`), and a zoomed inset around the
singularity crossing: the steps whose mode is undecided or changes (the
widest box when there are none), framed on the main view without leader
lines, and left out when it would zoom nothing (:data:`ZOOM_SKIP_SHARE`).
The locus is drawn at one orientation (a rotating platform's mean φ over the
zoomed steps) in both.  The true path is
drawn when a ``<log>.truth.parquet`` sits beside the log (read, never
written).
"""

from __future__ import annotations

import warnings
from pathlib import Path
from typing import Sequence

import matplotlib

matplotlib.use("Agg")  # files only, no screen
import numpy as np  # noqa: E402
from matplotlib.collections import PatchCollection  # noqa: E402
from matplotlib.colors import to_rgba  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402
from matplotlib.patches import Patch, Rectangle  # noqa: E402
from matplotlib.ticker import FuncFormatter, LogLocator, NullFormatter  # noqa: E402

from ampt_cli.errors import AmptWarning, InputError  # noqa: E402
from ampt_cli.report.atomic import atomic_path  # noqa: E402

__all__ = [
    "FIGURE_FORMATS", "DEFAULT_DPI", "check_figure_options", "save_figure", "read_truth_track",
    "run_figures", "plot_run", "boxes_figure", "widths_figure", "efficiency_figure", "orientation_figure",
    "WIDTHS_SIZE",
]

FIGURE_FORMATS = ("png", "pdf", "svg")
"""``--plot-format`` values: PNG (raster, at ``--dpi``) or a vector format."""
DEFAULT_DPI = 110
WIDTHS_SIZE = (8.0, 5.0)  # inches: widths.png (fixed, whatever the data)

MODE_COLOURS = {1: "tab:blue", -1: "tab:red", 0: "tab:gray"}
MODE_LABELS = {1: "mode +1", -1: "mode −1", 0: "undecided"}
_MODE_COLOURS = MODE_COLOURS  # the name compare_plot used
_FACE_ALPHA, _EDGE_ALPHA = 0.18, 0.85
_MAX_BOXES = 4000  # a long recording's boxes are thinned for the figure only
_SYMBOL = {"phi": "φ", "theta": "θ", "psi": "ψ"}


def check_figure_options(dpi: int, fmt: str) -> None:
    """Refuse a ``--dpi`` or ``--plot-format`` the figures cannot be written with (InputError)."""
    if fmt not in FIGURE_FORMATS:
        raise InputError(f"--plot-format: {fmt!r} is not a figure format (expected one of: {', '.join(FIGURE_FORMATS)})")
    if isinstance(dpi, bool) or not isinstance(dpi, int) or not 10 <= dpi <= 2400:
        raise InputError(f"--dpi: {dpi!r} is not a resolution in dots per inch between 10 and 2400")


def save_figure(fig: Figure, path: str | Path, dpi: int = DEFAULT_DPI) -> str:
    """Write ``fig`` atomically; the format is the file's suffix (png, pdf, svg). Returns the path."""
    path = Path(path)
    fmt = path.suffix.lstrip(".").lower() or "png"
    if fmt not in FIGURE_FORMATS:
        raise InputError(f"{path}: not a figure format (expected one of: {', '.join(FIGURE_FORMATS)})")
    with atomic_path(path) as tmp:
        fig.savefig(tmp, format=fmt, dpi=dpi)
    return str(path)


_save = save_figure  # the name this module used


def read_truth_track(log_path: str | Path | None, names: Sequence[str] = ("x", "y")) -> dict[str, np.ndarray] | None:
    """The true path beside a log (``<stem>.truth.parquet``: time and the pose ``names`` it has), or None.

    Read only; the file is found as :func:`ampt_cli.truth.load_truth` finds
    it.  An unreadable file is a warning (the figures go on without it).
    """
    if log_path is None:
        return None
    path = Path(f"{Path(log_path).with_suffix('')}.truth.parquet")
    if not path.exists():
        return None
    import pyarrow.parquet as pq

    try:
        have = pq.read_schema(path).names
        cols = [n for n in ("time", *names) if n in have]
        if "time" not in cols or "x" not in cols or "y" not in cols:
            raise ValueError("no time, x, y columns")
        table = pq.read_table(path, columns=cols)
    except Exception as exc:  # pyarrow raises several kinds; all mean "unusable"
        warnings.warn(f"{path}: truth not drawn: not a table with columns time, x, y ({exc})", AmptWarning,
                      stacklevel=2)
        return None
    return {c: table.column(c).to_numpy().astype(float) for c in cols}


# -- what the step table says about the modes ------------------------------------------------------

def _mode_changes(c) -> list[tuple[int, float, int, int]]:
    """``(row, time, from, to)`` where a certified mode follows a different certified one."""
    out, last = [], 0
    for k, m in enumerate(np.asarray(c["mode"], dtype=int)):
        if m != 0:
            if last != 0 and m != last:
                out.append((k, float(c["time"][k]), last, int(m)))
            last = int(m)
    return out


def _certain_row(mode) -> int | None:
    """First row of the final stretch of one certified mode (None when the last step is undecided)."""
    mode = np.asarray(mode, dtype=int)
    if not len(mode) or mode[-1] == 0:
        return None
    other = np.flatnonzero(mode != mode[-1])
    return int(other[-1] + 1) if len(other) else 0


def _undecided_spans(c) -> list[tuple[float, float]]:
    """Time intervals of the undecided steps (mode 0), each from the previous sample to its own."""
    t, mode = np.asarray(c["time"], float), np.asarray(c["mode"], int)
    spans, k = [], 0
    while k < len(mode):
        if mode[k] == 0:
            j = k
            while j + 1 < len(mode) and mode[j + 1] == 0:
                j += 1
            spans.append((float(t[k - 1] if k else t[k]), float(t[j])))
            k = j + 1
        else:
            k += 1
    return spans


def _crossing_rows(c) -> np.ndarray:
    """Rows around the singularity crossing: undecided, or where the mode differs from the row before."""
    mode = np.asarray(c["mode"], dtype=int)
    rows = set(np.flatnonzero(mode == 0).tolist())
    for k in np.flatnonzero(np.diff(mode) != 0):
        rows.update((int(k), int(k) + 1))
    return np.array(sorted(rows), dtype=int)


def _label(name: str, unit: str) -> str:
    return f"{_SYMBOL.get(name, name)} ({unit})"


def _units(robot) -> tuple[str, ...]:
    from ampt_cli.robots.base import pose_units

    try:
        return pose_units(robot)
    except AttributeError:  # a robot without n_pose: the five-bar's
        return ("m", "m")


def _sign(m: int) -> str:
    return {1: "+1", -1: "−1"}.get(int(m), "0")


def _time_axes(ax, c, changes, *, label_changes: bool) -> None:
    """Undecided steps as grey spans, mode changes as vertical lines."""
    for i, (t0, t1) in enumerate(_undecided_spans(c)):
        ax.axvspan(t0, t1, color="0.6", alpha=0.18, linewidth=0, label="undecided" if label_changes and not i else None)
    for _, t, a, b in changes:
        ax.axvline(t, color="tab:purple", linestyle="-.", linewidth=1.0, gid="mode_change",
                   label=f"mode {_sign(a)} → {_sign(b)} at {t:.3f} s" if label_changes else None)


def _log_ticks(ax) -> None:
    """Plain numbers on a log axis (1, 2, 5 × 10^k), no crowded minor labels."""
    ax.yaxis.set_major_locator(LogLocator(base=10, subs=(1.0, 2.0, 5.0)))
    ax.yaxis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:g}"))
    ax.yaxis.set_minor_formatter(NullFormatter())


# -- Fig. 3: boxes over the workspace --------------------------------------------------------------

UNDECIDED_FACE_ALPHA, UNDECIDED_EDGE_ALPHA = 0.0, 0.22
"""Undecided boxes are outlines only, faint: overlapping grey fills swamped the certified boxes (a 3-RPR
crossing has hundreds of undecided boxes, each wider than the certified ones)."""


def _add_boxes(ax, b, keep) -> None:
    """The boxes ``b[keep]`` as filled rectangles: undecided ones as faint outlines, beneath the certified ones."""
    modes = np.asarray(b["mode"]).astype(int)
    for undecided, zorder in ((True, 1.0), (False, 1.5)):
        idx = keep[(modes[keep] == 0) == undecided]
        if not len(idx):
            continue
        rects = [Rectangle((x0, y0), x1 - x0, y1 - y0)
                 for x0, x1, y0, y1 in zip(b["x_lo"][idx], b["x_hi"][idx], b["y_lo"][idx], b["y_hi"][idx])]
        face_alpha = UNDECIDED_FACE_ALPHA if undecided else _FACE_ALPHA
        face = [to_rgba(MODE_COLOURS[m], face_alpha) for m in modes[idx]]
        edge = [to_rgba(MODE_COLOURS[m], UNDECIDED_EDGE_ALPHA if undecided else _EDGE_ALPHA) for m in modes[idx]]
        ax.add_collection(PatchCollection(rects, facecolors=face, edgecolors=edge, linewidths=0.4 if undecided else 0.5,
                                          zorder=zorder,
                                          gid="undecided_boxes" if undecided else "certified_boxes"))


def _finite_boxes(b) -> np.ndarray:
    ok = np.ones(len(b["x_lo"]), dtype=bool)
    for k in ("x_lo", "x_hi", "y_lo", "y_hi"):
        ok &= np.isfinite(np.asarray(b[k], dtype=float))
    return ok


def _thin(idx: np.ndarray) -> np.ndarray:
    every = max(1, len(idx) // _MAX_BOXES)
    return idx[::every]


BOXES_MAX_RATIO = 1.6
"""The boxes panel is at most 1.6 times as tall as wide (or wide as tall): a near-vertical path gets room
on its sides (the workspace and the locus around it) instead of a narrow strip."""
ZOOM_SKIP_SHARE = 0.5
"""No inset when the zoomed steps are more than half the run, or their boxes span the view (the square that
holds them would be the whole view): it would zoom nothing."""


def _frame(lo: np.ndarray, hi: np.ndarray, margin: float = 0.08, max_ratio: float = 4.0):
    """Limits around the data: a margin of ``margin`` × the larger span, the aspect kept within 1:max_ratio."""
    span = np.maximum(hi - lo, 1e-9)
    pad = margin * float(np.max(span)) + 1e-4
    lo, hi = lo - pad, hi + pad
    w, h = hi - lo
    if h > max_ratio * w:
        extra = 0.5 * (h / max_ratio - w)
        lo, hi = lo - [extra, 0], hi + [extra, 0]
    elif w > max_ratio * h:
        extra = 0.5 * (w / max_ratio - h)
        lo, hi = lo - [0, extra], hi + [0, extra]
    return lo, hi


def _locus(ax, robot, lo, hi, rest, n=300) -> bool:
    """Draw the Type 2 locus (zero contour of ``robot.type2_field``) over the limits; True when drawn."""
    field = getattr(robot, "type2_field", None)
    if field is None:
        return False
    gx, gy = np.meshgrid(np.linspace(lo[0], hi[0], n), np.linspace(lo[1], hi[1], n))
    with np.errstate(all="ignore"):
        det = field(gx, gy, rest) if rest else field(gx, gy)
    if not np.isfinite(det).any() or not np.nanmin(det) < 0 < np.nanmax(det):
        return False
    ax.contour(gx, gy, det, levels=[0.0], colors="k", linewidths=1.2, zorder=2)
    return True


def _centre(c, k: int, names=("x", "y")) -> tuple[float, ...]:
    return tuple(0.5 * (float(c[f"{n}_lo"][k]) + float(c[f"{n}_hi"][k])) for n in names)


def boxes_figure(c: dict, robot, title: str, boxes_table: dict | None = None,
                 truth: dict | None = None, summary: dict | None = None) -> Figure:
    """Fig. 3: every box of the union (or each step's hull) over the workspace, with a zoomed inset.

    The returned figure's main axes carry the legend; the inset is its child
    axes (``ax.child_axes``, labelled ``"zoom"``).
    """
    from ampt_cli.robots.base import pose_names

    names = pose_names(robot)
    units = _units(robot)
    extra = names[2:]  # coordinates beyond the plane of Fig. 3
    n = len(c["time"])
    rest = tuple(0.5 * (float(c[f"{e}_lo"][-1]) + float(c[f"{e}_hi"][-1])) for e in extra)  # the last step's
    b = boxes_table if boxes_table is not None and len(boxes_table.get("step", ())) else c
    ok = _finite_boxes(b)
    okc = _finite_boxes(c)
    if not okc.any():
        ok = okc = np.ones(n, bool)
    pts = [np.array([[np.nanmin(c["x_lo"][okc]), np.nanmin(c["y_lo"][okc])],
                     [np.nanmax(c["x_hi"][okc]), np.nanmax(c["y_hi"][okc])]])]
    if truth is not None:
        pts.append(np.array([[np.nanmin(truth["x"]), np.nanmin(truth["y"])],
                             [np.nanmax(truth["x"]), np.nanmax(truth["y"])]]))
    allp = np.concatenate(pts)
    lo, hi = _frame(np.nanmin(allp, axis=0), np.nanmax(allp, axis=0), max_ratio=BOXES_MAX_RATIO)
    w, h = hi - lo
    tall = h >= 0.8 * w
    # the zoom: around the crossing (undecided / changing steps), or the widest box; skipped when it would
    # cover most of the run.  Its steps also give the one φ of the locus (legend, main axes and zoom alike).
    rows = _crossing_rows(c)
    rows = rows[okc[rows]] if len(rows) else rows
    if len(rows):
        span = f"steps {int(c['step'][rows[0]])}–{int(c['step'][rows[-1]])}"
        what = f"zoom: {span} (t = {c['time'][rows[0]]:.3f}–{c['time'][rows[-1]]:.3f} s)\nmode undecided or changing"
    else:
        widths = np.where(okc, np.asarray(c["pose_width"], float), -np.inf)
        rows = np.array([int(np.argmax(widths))])
        span = f"step {int(c['step'][rows[0]])}"
        what = f"zoom: the widest box (step {int(c['step'][rows[0]])}, t = {c['time'][rows[0]]:.3f} s)"
    if extra:  # one orientation for the locus everywhere: the mean over the zoomed steps (the crossing's)
        rest = tuple(float(np.mean([_centre(c, int(k), (e,))[0] for k in rows])) for e in extra)
    zlo = np.array([np.min(c["x_lo"][rows]), np.min(c["y_lo"][rows])])
    zhi = np.array([np.max(c["x_hi"][rows]), np.max(c["y_hi"][rows])])
    centres = np.array([_centre(c, int(k)) for k in rows])
    mid = np.median(centres, axis=0)
    need = 0.5 * float(np.max(zhi - zlo)) * 1.15 + 1e-4
    skip = None
    if len(rows) > ZOOM_SKIP_SHARE * n:
        skip = f"no zoom: the mode is undecided or\nchanging on most steps ({span} of {n})"
    elif need >= ZOOM_SKIP_SHARE * max(w, h):
        skip = f"no zoom: the boxes of {span}\n(mode undecided or changing) fill most of the view"
    # sizes in inches: the main axes take the data's aspect; the inset and legend sit beside (tall) or below (wide)
    left, bottom, top, right, zs = 0.85, 0.55, 0.8, 0.25, 2.4
    if tall:
        ah = 5.4
        aw = ah * w / h
        fw, fh = left + aw + (1.0 + zs if not skip else 0.35 + 2.9) + right, top + ah + bottom
        ax_box = (left, bottom, aw, ah)
        z_box = (left + aw + 0.95, bottom + ah - zs)
        leg_anchor = (left + aw + 0.75, bottom + ah - zs - 0.5) if not skip else (left + aw + 0.35, bottom + ah)
    else:
        aw = 6.0
        ah = aw * h / w
        below = zs + 0.5 if not skip else 1.8
        fw, fh = max(left + aw + right, left + zs + 3.4), top + ah + bottom + 0.35 + below
        ax_box = (left, bottom + below + 0.35, aw, ah)
        z_box = (left, 0.5)
        leg_anchor = (left + zs + 0.4, 0.5 + zs) if not skip else (left, 0.5 + below - 0.2)
    fig = Figure(figsize=(fw, fh))
    ax = fig.add_axes((ax_box[0] / fw, ax_box[1] / fh, ax_box[2] / fw, ax_box[3] / fh))
    idx = _thin(np.flatnonzero(ok))
    _add_boxes(ax, b, idx)
    handles = [Patch(facecolor=to_rgba(MODE_COLOURS[m], 0.35 if m else UNDECIDED_FACE_ALPHA),
                     edgecolor=to_rgba(MODE_COLOURS[m], 1.0 if m else 0.6), label=MODE_LABELS[m]) for m in (1, -1, 0)]
    if _locus(ax, robot, lo, hi, rest):
        at = "".join(f" at {_SYMBOL.get(e, e)} = {v:.3g}" for e, v in zip(extra, rest))
        if extra:
            how = f"mean over {span}" if len(rows) > 1 else f"at {span}"
            at += f"\n({how}, as in the zoom)" if not skip else f"\n({how})"
        handles.append(Line2D([], [], color="k", linewidth=1.2, label="Type 2 locus" + at))
    if truth is not None:
        ax.plot(truth["x"], truth["y"], color="k", linestyle="--", linewidth=0.9, zorder=5, gid="truth")
        handles.append(Line2D([], [], color="k", linestyle="--", linewidth=0.9, label="truth"))
    good = np.flatnonzero(okc)
    k0, k1 = int(good[0]), int(good[-1])
    start = _centre(c, k0)
    # the end: the centre of each box of the last step (a union of two branches has no single end)
    if b is not c:
        last = np.flatnonzero(ok & (np.asarray(b["step"]) == c["step"][k1]))[:24]
        end = (0.5 * (np.asarray(b["x_lo"])[last] + np.asarray(b["x_hi"])[last]),
               0.5 * (np.asarray(b["y_lo"])[last] + np.asarray(b["y_hi"])[last]))
    if b is c or not len(last):
        end = tuple(np.array([v]) for v in _centre(c, k1))
    marks = dict(markeredgecolor="k", zorder=6, linestyle="none")
    start_mark = dict(marker="o", markersize=10, markerfacecolor="tab:green", **marks)  # larger: seen around the end
    end_mark = dict(marker="X", markersize=7, markerfacecolor="gold", **marks)
    ax.plot(*start, gid="start", **start_mark)
    ax.plot(*end, gid="end", **end_mark)
    legend_marks = lambda d: {k: v for k, v in d.items() if k != "zorder"}  # noqa: E731
    handles.append(Line2D([], [], label=f"start (t = {c['time'][k0]:.3f} s)", **legend_marks(start_mark)))
    handles.append(Line2D([], [], label=f"end (t = {c['time'][k1]:.3f} s)", **legend_marks(end_mark)))
    kc = _certain_row(c["mode"])
    certain = None
    if kc is not None and np.isfinite(_centre(c, kc)).all():
        m = int(c["mode"][kc])
        t = float(c["time"][kc])
        certain = _centre(c, kc)
        text = f"{MODE_LABELS[m]} certain\n" + ("from the start" if kc == 0 else f"at t = {t:.3f} s")
        if kc:  # from the start: the start marker says where
            ax.plot(*certain, marker="D", markersize=8, markerfacecolor=MODE_COLOURS[m], gid="certain", **marks)
            handles.append(Line2D([], [], marker="D", markerfacecolor=MODE_COLOURS[m], markersize=7,
                                  markeredgecolor="k", linestyle="none", label=f"{MODE_LABELS[m]} certain at {t:.3f} s"))
        else:
            certain = None
        point = _centre(c, kc)
        fx = (point[0] - lo[0]) / w
        fy = (point[1] - lo[1]) / h
        ax.annotate(text, xy=point, xytext=(18 if fx < 0.65 else -18, 18 if fy < 0.5 else -18),
                    textcoords="offset points", ha="left" if fx < 0.65 else "right",
                    va="bottom" if fy < 0.5 else "top", fontsize=7, zorder=7, gid="certain_note",
                    bbox=dict(boxstyle="round,pad=0.25", facecolor="white", edgecolor="0.5", alpha=0.9),
                    arrowprops=dict(arrowstyle="->", color="0.2", linewidth=0.8))
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.set_aspect("equal", adjustable="box")
    ax.set_xlabel(_label(names[0], units[0]))
    ax.set_ylabel(_label(names[1], units[1]))
    ax.tick_params(labelsize=8)
    if tall and aw < 2.2:
        ax.xaxis.set_major_locator(matplotlib.ticker.MaxNLocator(3))
    if not skip:
        _zoom(ax, fig, c, b, ok, robot, rows, mid, need, lo, hi, w, h, ax_box, z_box, zs, rest, what, truth,
              start, end, start_mark, end_mark, certain, kc, marks, extra)
    leg = ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(leg_anchor[0] / fw, leg_anchor[1] / fh),
                    bbox_transform=fig.transFigure, fontsize=7.5, frameon=False, borderaxespad=0.0,
                    title=skip, title_fontsize=7)
    if skip:
        leg._legend_box.align = "left"
    what = "every box of the union" if b is not c else "the pose box of each step"
    verdict = ""
    if summary:
        fm = summary.get("final_mode")
        verdict = f" — {summary.get('verdict', '')}" + (f", final mode {_sign(fm)}" if fm else "")
    fig.suptitle(f"{title}{verdict}\n{what} (Fig. 3)", fontsize=9, y=1 - 0.12 / fh, va="top")
    return fig


def _zoom(ax, fig, c, b, ok, robot, rows, mid, need, lo, hi, w, h, ax_box, z_box, zs, rest, what, truth,
          start, end, start_mark, end_mark, certain, kc, marks, extra=()) -> None:
    """The inset of ``boxes_figure``: a square around ``rows``, framed in the main axes without leader lines
    (they crossed the call-out and the legend); the frame and the inset share a colour."""
    half = min(need, 0.5 * min(w, h), 0.2 * max(w, h))  # at most 0.4 of the longer side: it zooms
    mid = np.clip(mid, lo + half, hi - half)
    zlo, zhi = mid - half, mid + half
    zb = ((z_box[0] - ax_box[0]) / ax_box[2], (z_box[1] - ax_box[1]) / ax_box[3], zs / ax_box[2], zs / ax_box[3])
    zax = ax.inset_axes(zb)
    zax.set_label("zoom")
    inside = ok & (np.asarray(b["x_hi"]) >= zlo[0]) & (np.asarray(b["x_lo"]) <= zhi[0]) \
        & (np.asarray(b["y_hi"]) >= zlo[1]) & (np.asarray(b["y_lo"]) <= zhi[1])
    _add_boxes(zax, b, _thin(np.flatnonzero(inside)))
    _locus(zax, robot, zlo, zhi, rest, n=200)
    if truth is not None:
        zax.plot(truth["x"], truth["y"], color="k", linestyle="--", linewidth=0.9, zorder=5, gid="truth")
    zax.plot(*start, **start_mark)
    zax.plot(*end, **end_mark)
    if certain is not None:
        zax.plot(*certain, marker="D", markersize=8, markerfacecolor=MODE_COLOURS[int(c["mode"][kc])], **marks)
    zax.set_xlim(zlo[0], zhi[0])
    zax.set_ylim(zlo[1], zhi[1])
    zax.set_aspect("equal", adjustable="box")
    zax.tick_params(labelsize=7)
    zax.xaxis.set_major_locator(matplotlib.ticker.MaxNLocator(3))
    zax.yaxis.set_major_locator(matplotlib.ticker.MaxNLocator(4))
    if rest:
        what += "\nlocus at " + ", ".join(f"{_SYMBOL.get(e, e)} = {v:.3g}" for e, v in zip(extra, rest))
    zax.set_title(what, fontsize=7)
    for spine in zax.spines.values():
        spine.set_edgecolor(ZOOM_COLOUR)
        spine.set_linewidth(1.2)
    frame = Rectangle((zlo[0], zlo[1]), zhi[0] - zlo[0], zhi[1] - zlo[1], fill=False, edgecolor=ZOOM_COLOUR,
                      linewidth=1.2, zorder=4, gid="zoom_frame")
    ax.add_patch(frame)


ZOOM_COLOUR = "0.3"


# -- Fig. 4, 5 and the orientation ------------------------------------------------------------------

def widths_figure(c: dict, robot, title: str, success_width: float | None = None,
                  diverged_width: float | None = None) -> Figure:
    """Fig. 4: pose and velocity box widths over time, the success and divergence widths, mode changes."""
    fig = Figure(figsize=WIDTHS_SIZE, layout="constrained")
    a1, a2 = fig.subplots(2, 1, sharex=True)
    changes = _mode_changes(c)
    a1.semilogy(c["time"], c["pose_width"] * 1000, color="tab:blue", label="after contraction (hull of the union)")
    a1.semilogy(c["time"], c["pred_pose_width"] * 1000, color="tab:orange", alpha=0.6, label="predicted")
    if success_width is not None:
        a1.axhline(success_width * 1000, color="tab:green", linestyle=":", linewidth=1.4, gid="success_width",
                   label=f"success width {success_width * 1000:g} mm")
    if diverged_width is not None:
        a1.axhline(diverged_width * 1000, color="tab:red", linestyle="--", linewidth=1.2, gid="diverged_width",
                   label=f"divergence width {diverged_width * 1000:g} mm")
    _time_axes(a1, c, changes, label_changes=True)
    a1.set_ylabel("pose box width (mm)")
    a2.semilogy(c["time"], c["vel_width"], color="tab:blue", label="after contraction")
    a2.semilogy(c["time"], c["pred_vel_width"], color="tab:orange", alpha=0.6, label="predicted")
    _time_axes(a2, c, changes, label_changes=False)
    a2.set_ylabel("velocity box width (m/s)")
    a2.set_xlabel("time (s)")
    for a in (a1, a2):
        _log_ticks(a)
        a.grid(True, which="major", alpha=0.3)
        a.tick_params(labelsize=8)
        a.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0, frameon=False)
    fig.suptitle(f"{title}: box widths (Fig. 4)", fontsize=9)
    return fig


def efficiency_figure(c: dict, robot, title: str) -> Figure:
    """Fig. 5: the relative width reduction by the contraction, over time."""
    fig = Figure(figsize=(8.0, 3.6), layout="constrained")
    ax = fig.subplots()
    ax.plot(c["time"], 100 * c["pose_efficiency"], label="pose")
    ax.plot(c["time"], 100 * c["vel_efficiency"], label="velocity")
    _time_axes(ax, c, _mode_changes(c), label_changes=True)
    ax.set_ylabel("contraction efficiency (%)")
    ax.set_xlabel("time (s)")
    ax.grid(True, alpha=0.3)
    ax.tick_params(labelsize=8)
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0, frameon=False)
    ax.set_title(f"{title}: relative width reduction by the contraction (Fig. 5)", fontsize=9)
    return fig


def orientation_figure(c: dict, robot, title: str, truth: dict | None = None) -> Figure | None:
    """The pose coordinates beyond x, y (the 3-RPR's φ): the hull of the union over time; None without any."""
    from ampt_cli.robots.base import pose_names

    names, units = pose_names(robot), _units(robot)
    extra = names[2:]
    if not extra:
        return None
    fig = Figure(figsize=(8.0, 1.2 + 2.4 * len(extra)), layout="constrained")
    axes = np.atleast_1d(fig.subplots(len(extra), 1, sharex=True, squeeze=False)[:, 0])
    changes = _mode_changes(c)
    for ax, e, u in zip(axes, extra, units[2:]):
        ax.fill_between(c["time"], c[f"{e}_lo"], c[f"{e}_hi"], color="tab:blue", alpha=0.3, linewidth=0,
                        label="box (hull of the union)")
        ax.plot(c["time"], c[f"{e}_lo"], color="tab:blue", linewidth=0.6)
        ax.plot(c["time"], c[f"{e}_hi"], color="tab:blue", linewidth=0.6)
        if truth is not None and e in truth:
            ax.plot(truth["time"], truth[e], color="k", linestyle="--", linewidth=0.9, zorder=5, gid="truth",
                    label="truth")
        _time_axes(ax, c, changes, label_changes=True)
        ax.set_ylabel(_label(e, u))
        ax.grid(True, alpha=0.3)
        ax.tick_params(labelsize=8)
        ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0, frameon=False)
    axes[-1].set_xlabel("time (s)")
    fig.suptitle(f"{title}: orientation box (hull of the union) over time", fontsize=9)
    return fig


def run_figures(c: dict, robot, title: str, boxes_table: dict | None = None, *, truth: dict | None = None,
                success_width: float | None = None, diverged_width: float | None = None,
                summary: dict | None = None) -> dict[str, Figure]:
    """Every figure of a run, by name (``boxes``, ``widths``, ``efficiency``, and ``orientation`` beyond x, y)."""
    if not len(c.get("time", ())):
        return {}
    figs = {
        "boxes": boxes_figure(c, robot, title, boxes_table, truth, summary),
        "widths": widths_figure(c, robot, title, success_width, diverged_width),
        "efficiency": efficiency_figure(c, robot, title),
    }
    o = orientation_figure(c, robot, title, truth)
    if o is not None:
        figs["orientation"] = o
    return figs


def plot_run(out_dir: Path, c: dict[str, np.ndarray], robot, title: str,
             boxes_table: dict[str, np.ndarray] | None = None, *, log_path: str | Path | None = None,
             success_width: float | None = None, diverged_width: float | None = None,
             summary: dict | None = None, dpi: int = DEFAULT_DPI, fmt: str = "png") -> dict[str, str]:
    """Write the figures from the step table's columns; returns their paths.

    With ``boxes_table`` (``union.<fmt>``: every box of the union at every
    step) Fig. 3 draws each box, coloured by its own mode; without it, the
    hull of each step.  ``log_path``: the recording, whose
    ``<stem>.truth.parquet`` (when present) is drawn as the true path.
    ``success_width`` / ``diverged_width`` (m, ``[tracker]``) are drawn on
    ``widths``.  ``fmt`` is png, pdf or svg (``dpi`` applies to PNG and to
    the rasterised parts of the others).
    """
    check_figure_options(dpi, fmt)
    from ampt_cli.robots.base import pose_names

    truth = read_truth_track(log_path, pose_names(robot))
    figs = run_figures(c, robot, title, boxes_table, truth=truth, success_width=success_width,
                       diverged_width=diverged_width, summary=summary)
    return {name: save_figure(fig, Path(out_dir) / f"{name}.{fmt}", dpi) for name, fig in figs.items()}
