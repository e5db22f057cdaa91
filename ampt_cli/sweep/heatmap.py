"""The sweep grid as a heat-map (matplotlib, Agg backend; PNG, PDF or SVG).

The paper's Table III first: one panel per v_sing, rows the crossings
(labelled by recording name, α on the right), columns the ετ levels.  Then,
in a panel of its own below, the recordings outside that grid: those without
α / v_sing and those whose truth or listing says they are not a single
crossing (bounces, moves on one side of the locus, cross-backs).  A cell is
coloured by verdict and carries its symbol (✓ × ∅, ``!`` for a recording
that could not be read, blank for a run not done).

The kind of a recording comes from ``<stem>.truth.json`` (``kind``, as
``ampt simulate`` writes it) or from the ``manifest.csv`` / ``index.csv``
listing beside it; with neither, a recording with α and v_sing is taken as a
crossing.  Block titles show v_sing as the listing writes it (else as the
overlay's number, unrounded).
"""

from __future__ import annotations

import csv
import json
from dataclasses import dataclass
from pathlib import Path
from typing import Sequence

__all__ = ["VERDICT_COLORS", "grid_cells", "heatmap_panels", "heatmap_figure", "write_heatmap", "recording_kind",
           "Panel"]

VERDICT_COLORS = {
    "success": "#4caf50",
    "diverged": "#ff9800",
    "empty": "#9e9e9e",
    "error": "#e53935",
    "": "#ffffff",
}
_SYMBOLS = {"success": "✓", "diverged": "×", "empty": "∅", "error": "!", "": ""}
_GRID_KINDS = ("crossing",)  # what the paper's Table III holds: one crossing of the Type 2 locus
_LISTINGS = ("manifest.csv", "index.csv")


def grid_cells(block, taus: Sequence[float], verdicts: dict[tuple[str, float], str]) -> list[list[str]]:
    """Verdicts of one block: ``cells[row][column]`` ("" when not run).

    ``verdicts`` maps ``(recording path, ετ)`` to a verdict.
    """
    return [[verdicts.get((e.path, float(t)), "") for t in taus] for e in block.entries]


def _listing(folder: str) -> dict[str, dict[str, str]]:
    """``manifest.csv`` / ``index.csv`` of a folder, by recording name (the raw text of each cell)."""
    rows: dict[str, dict[str, str]] = {}
    for name in _LISTINGS:
        path = Path(folder) / name
        try:
            with open(path, newline="", encoding="utf-8") as fh:
                for row in csv.DictReader(fh):
                    if row.get("name"):
                        rows.setdefault(row["name"].strip(), {k: (v or "").strip() for k, v in row.items() if k})
        except (OSError, UnicodeDecodeError, csv.Error):
            continue
    return rows


def _listed(path: str) -> dict[str, str]:
    p = Path(path)
    return _listing(str(p.parent)).get(p.with_suffix("").name, {})


def recording_kind(path: str) -> str | None:
    """``crossing``, ``bounce``, ``inside``, ``cross-back``…: from the truth file or the listing beside the log."""
    jpath = Path(f"{Path(path).with_suffix('')}.truth.json")
    try:
        kind = json.loads(jpath.read_text(encoding="utf-8")).get("kind")
        if isinstance(kind, str) and kind:
            return kind
    except (OSError, ValueError, AttributeError):
        pass
    return _listed(path).get("kind") or None


def _v_sing_text(entries) -> str:
    """v_sing of a block as the listing writes it (one value), else the overlay's number, unrounded."""
    written = {_listed(e.path).get("v_sing") for e in entries} - {None, ""}
    if len(written) == 1:
        return written.pop()
    return repr(float(entries[0].v_sing))


@dataclass(frozen=True)
class Panel:
    """One panel of the heat-map: a title, its rows (LogEntry), the right-hand note of each row."""

    title: str
    entries: tuple
    notes: tuple[str, ...]
    in_grid: bool


def heatmap_panels(blocks: Sequence) -> list[Panel]:
    """The Table III panels (one per v_sing, crossings only), then the recordings outside the grid."""
    grid, outside = [], []
    for block in blocks:
        if block.v_sing is None:
            outside.extend(block.entries)
            continue
        rows = [e for e in block.entries if (recording_kind(e.path) or "crossing") in _GRID_KINDS]
        kept = {id(e) for e in rows}
        outside.extend(e for e in block.entries if id(e) not in kept)
        if rows:
            grid.append(Panel(f"Table III: v_sing = {_v_sing_text(rows)} m/s", tuple(rows),
                              tuple(f"α {e.alpha_deg:g}°" for e in rows), True))
    if outside:
        outside.sort(key=lambda e: e.label)
        notes = []
        for e in outside:
            kind = recording_kind(e.path)
            meta = "no α / v_sing" if e.alpha_deg is None or e.v_sing is None else \
                f"α {e.alpha_deg:g}°, v {_v_sing_text([e])}"
            notes.append("unreadable" if e.error else (f"{kind}, {meta}" if kind else meta))
        grid.append(Panel("outside the Table III grid (no α / v_sing, or not a single crossing)", tuple(outside),
                          tuple(notes), False))
    return grid


def heatmap_figure(blocks: Sequence, taus: Sequence[float], verdicts: dict, effort_max: str = "τmax"):
    """The heat-map as a matplotlib ``Figure`` (not written); its row labels are the recording names."""
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.colors import ListedColormap
    from matplotlib.figure import Figure
    from matplotlib.patches import Patch

    order = list(VERDICT_COLORS)
    cmap = ListedColormap([VERDICT_COLORS[v] for v in order])
    panels = heatmap_panels(blocks) or [Panel("no recording", (), (), True)]
    heights = [max(1, len(p.entries)) for p in panels]
    label_w = 0.075 * max([len(e.label) for p in panels for e in p.entries] + [8])
    note_w = 0.065 * max([len(n) for p in panels for n in p.notes] + [6])
    width = 0.5 + label_w + 0.5 * max(len(taus), 1) + note_w + 1.3
    height = 0.9 + 0.3 * sum(heights) + 0.55 * len(panels)
    fig = Figure(figsize=(width, height), layout="constrained")
    gs = fig.add_gridspec(len(panels), 1, height_ratios=heights)
    for i, panel in enumerate(panels):
        ax = fig.add_subplot(gs[i])
        ax.set_label("table3" if panel.in_grid else "outside")
        cells = [[verdicts.get((e.path, float(t)), "") for t in taus] for e in panel.entries]
        data = [[order.index(v if v in VERDICT_COLORS else "error") for v in row] for row in cells] or [[order.index("")]]
        ax.imshow(data, cmap=cmap, vmin=-0.5, vmax=len(order) - 0.5, aspect="auto", interpolation="nearest")
        for r, row in enumerate(cells):
            for c, v in enumerate(row):
                ax.text(c, r, _SYMBOLS.get(v, "!"), ha="center", va="center", fontsize=9)
        n = len(panel.entries)
        ax.set_yticks(range(n), [e.label for e in panel.entries], fontsize=8)
        ax.set_xticks(range(len(taus)), [f"{t:g}" for t in taus], fontsize=8)
        ax.set_xticks([x - 0.5 for x in range(1, len(taus))], minor=True)
        ax.set_yticks([y - 0.5 for y in range(1, n)], minor=True)
        ax.grid(which="minor", color="white", linewidth=1.0)
        ax.tick_params(which="minor", length=0)
        if n:
            right = ax.secondary_yaxis("right")
            right.set_yticks(range(n), list(panel.notes), fontsize=7, color="0.3")
            right.tick_params(length=0)
        ax.set_title(panel.title, fontsize=9, loc="left")
        if i == len(panels) - 1 or panel.in_grid != panels[i + 1].in_grid:  # under each group of panels
            ax.set_xlabel(f"ετ (% of {effort_max})", fontsize=8)
    handles = [Patch(color=VERDICT_COLORS[v], label=f"{_SYMBOLS[v]} {v}") for v in order if v]
    fig.legend(handles=handles, loc="outside right upper", fontsize=7, frameon=False)
    return fig


def write_heatmap(path: str | Path, blocks: Sequence, taus: Sequence[float], verdicts: dict, dpi: int = 110,
                  effort_max: str = "τmax") -> str:
    """Draw the grid into ``path`` (written atomically; png, pdf or svg by its suffix); returns the path.

    Parameters
    ----------
    path : path
        The figure file.
    blocks : sequence of Block
        :func:`ampt_cli.sweep.plan.layout` of the recordings.
    taus : sequence of float
        The column ετ levels (% of τmax).
    verdicts : dict
        ``(recording path, ετ) -> verdict``.
    dpi : int
        Resolution of a PNG.
    effort_max : str
        What ετ is a share of, in the axis label: ``τmax`` (motors), ``f_max`` (linear actuators).
    """
    from ampt_cli.report.plots import save_figure

    return save_figure(heatmap_figure(blocks, taus, verdicts, effort_max), path, dpi)
