"""The intermediate table every reader returns, and text-to-number parsing.

A reader only decodes its format: it returns a :class:`Table` whose columns
are converted to float64 *lazily* (only the columns the configuration names
are ever parsed, so text in an unused column is not an error).  The mapping of
columns to time / joints / torques and every check on values live in
:mod:`ampt_cli.io.columns` and :mod:`ampt_cli.io.checks`.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

__all__ = ["Column", "Table", "parse_cells", "describe_text"]


@dataclass(frozen=True)
class Column:
    """One column converted to numbers.

    ``values`` is ``(N,)`` float64, NaN where a cell holds no number;
    ``problem`` is ``(index, description)`` of the first such cell that is
    *not* a written NaN (empty cell, text, null), or ``None``.
    """

    values: np.ndarray
    problem: tuple[int, str] | None = None


@dataclass(frozen=True)
class Table:
    """What a reader found in a file, before any mapping or check.

    Parameters
    ----------
    source : str
        The file as the user named it (first word of every message).
    names : tuple of str or None
        Column names, or ``None`` when the columns are only positional
        (header-less CSV, MAT matrix): column 0 is then time, followed by the
        joints and the torques in the order of the configuration.
    soft_names : bool
        Names that may be used but need not match (``signals.label`` of a
        MAT structure): when a configured name is missing, the table is
        mapped by position instead of raising.
    n_rows, n_columns : int
        Number of samples and of columns.
    column : callable
        ``column(j) -> Column`` for ``0 <= j < n_columns``.
    column_label : callable
        ``column_label(j) -> str`` for messages: ``"column 'q1'"``,
        ``"column 3"``, ``"row 2 of 'data'"``.
    row_label : callable
        ``row_label(i) -> str`` for the 0-based sample ``i``: ``"row 12"``
        (CSV: the line of the file), ``"sample 12"`` (MAT).
    layout : str
        What the positional columns are, for count errors
        (``"the header-less CSV"``, ``"matrix 'data'"``).
    unit : str
        What a positional column is called in ``layout`` (``"columns"``,
        ``"rows"``, ``"signals"``).
    units : tuple of str or None
        The unit the file states for each column (a CSV units row; ``""``
        where a cell is empty), or ``None`` when it states none.
    """

    source: str
    names: tuple[str, ...] | None
    n_rows: int
    n_columns: int
    column: Callable[[int], Column]
    column_label: Callable[[int], str]
    row_label: Callable[[int], str]
    layout: str = "the file"
    unit: str = "columns"
    soft_names: bool = False
    units: tuple[str, ...] | None = None
    notes: tuple[str, ...] = ()  # what the reader dropped (a cut-off last line): warnings of the recording


def describe_text(text: str, limit: int = 40) -> str:
    """Quote a cell for a one-line message (shortened, control chars escaped)."""
    if len(text) > limit:
        text = text[: limit - 3] + "..."
    return repr(text)


def _is_written_nan(text: str) -> bool:
    return text.strip().lower().lstrip("+-") in ("nan", "nan(ind)", "nan(snan)")


def parse_cells(cells: Sequence[object], decimal_comma: bool = False) -> Column:
    """Convert cells (text, numbers or ``None``) to float64.

    The fast path is numpy's conversion; on failure every cell is parsed with
    ``float`` to find the bad ones.  Written ``nan`` / ``inf`` become NaN /
    inf (rejected later with their own message); an empty cell, a ``None``
    (null) or any other text is a *problem* reported with its position.

    Parameters
    ----------
    cells : sequence, length N
    decimal_comma : bool
        Replace ``,`` by ``.`` first (``;``-separated files from European
        locales).
    """
    if decimal_comma:
        cells = [c.replace(",", ".") if isinstance(c, str) else c for c in cells]
    arr = np.empty(len(cells), dtype=object)
    arr[:] = list(cells)
    try:
        with np.errstate(all="ignore"):
            return Column(arr.astype(np.float64))
    except (ValueError, TypeError, OverflowError):
        pass
    values = np.full(len(cells), np.nan)
    problem: tuple[int, str] | None = None
    for i, cell in enumerate(cells):
        try:
            values[i] = float(cell)  # type: ignore[arg-type]
            continue
        except (ValueError, TypeError, OverflowError):
            pass
        if problem is None:
            if cell is None:
                problem = (i, "missing value (null)")
            elif isinstance(cell, str) and not cell.strip():
                problem = (i, "empty cell")
            elif isinstance(cell, str) and _is_written_nan(cell):
                continue
            else:
                problem = (i, f"non-numeric text {describe_text(str(cell))}")
    return Column(values, problem)
