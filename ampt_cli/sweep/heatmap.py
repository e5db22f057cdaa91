"""The sweep grid as a PNG heat-map (matplotlib, Agg backend).

One panel per block of the layout (one per v_sing, as the paper's
Table III), rows the recordings (labelled by α when known), columns the ετ
levels; a cell is coloured by verdict and carries its symbol (✓ × ∅, ``!``
for a recording that could not be read, blank for a run not done).
"""

from __future__ import annotations

from pathlib import Path
from typing import Sequence

__all__ = ["VERDICT_COLORS", "grid_cells", "write_heatmap"]

VERDICT_COLORS = {
    "success": "#4caf50",
    "diverged": "#ff9800",
    "empty": "#9e9e9e",
    "error": "#e53935",
    "": "#ffffff",
}
_SYMBOLS = {"success": "✓", "diverged": "×", "empty": "∅", "error": "!", "": ""}


def grid_cells(block, taus: Sequence[float], verdicts: dict[tuple[str, float], str]) -> list[list[str]]:
    """Verdicts of one block: ``cells[row][column]`` ("" when not run).

    ``verdicts`` maps ``(recording path, ετ)`` to a verdict.
    """
    return [[verdicts.get((e.path, float(t)), "") for t in taus] for e in block.entries]


def _row_label(entry) -> str:
    return entry.label if entry.alpha_deg is None else f"{entry.alpha_deg:g}°"


def write_heatmap(path: str | Path, blocks: Sequence, taus: Sequence[float], verdicts: dict) -> str:
    """Draw the grid into ``path`` (written atomically); returns the path.

    Parameters
    ----------
    path : path
        The PNG file.
    blocks : sequence of Block
        :func:`ampt_cli.sweep.plan.layout` of the recordings.
    taus : sequence of float
        The column ετ levels (% of τmax).
    verdicts : dict
        ``(recording path, ετ) -> verdict``.
    """
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.colors import ListedColormap
    from matplotlib.figure import Figure
    from matplotlib.patches import Patch

    from ampt_cli.report import atomic_path

    order = list(VERDICT_COLORS)
    cmap = ListedColormap([VERDICT_COLORS[v] for v in order])
    heights = [max(1, len(b.entries)) for b in blocks]
    fig = Figure(figsize=(1.2 + 0.55 * len(taus) + 1.6, 0.9 + 0.32 * sum(heights) + 0.5 * len(blocks)))
    gs = fig.add_gridspec(len(blocks), 1, height_ratios=heights)
    for i, block in enumerate(blocks):
        ax = fig.add_subplot(gs[i])
        cells = grid_cells(block, taus, verdicts)
        data = [[order.index(v if v in VERDICT_COLORS else "error") for v in row] for row in cells]
        ax.imshow(data, cmap=cmap, vmin=-0.5, vmax=len(order) - 0.5, aspect="auto", interpolation="nearest")
        for r, row in enumerate(cells):
            for c, v in enumerate(row):
                ax.text(c, r, _SYMBOLS.get(v, "!"), ha="center", va="center", fontsize=9)
        ax.set_yticks(range(len(block.entries)), [_row_label(e) for e in block.entries], fontsize=8)
        ax.set_xticks(range(len(taus)), [f"{t:g}" for t in taus], fontsize=8)
        ax.set_xticks([x - 0.5 for x in range(1, len(taus))], minor=True)
        ax.set_yticks([y - 0.5 for y in range(1, len(block.entries))], minor=True)
        ax.grid(which="minor", color="white", linewidth=1.0)
        ax.tick_params(which="minor", length=0)
        ax.set_title(block.title, fontsize=9, loc="left")
        ax.set_ylabel("α (deg)" if block.v_sing is not None else "recording", fontsize=8)
        if i == len(blocks) - 1:
            ax.set_xlabel("ετ (% of τmax)", fontsize=8)
    handles = [Patch(color=VERDICT_COLORS[v], label=f"{_SYMBOLS[v]} {v}") for v in order if v]
    fig.legend(handles=handles, loc="upper right", fontsize=7, frameon=False)
    fig.tight_layout(rect=(0, 0, 0.82, 1))
    with atomic_path(path) as tmp:
        fig.savefig(tmp, format="png", dpi=110)
    return str(path)
