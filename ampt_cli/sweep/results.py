"""The results table of a sweep: one row per run, saved chunk by chunk.

Layout of the output folder::

    DIR/parts/part-<16 hex>.parquet   one file per finished chunk (atomic)
    DIR/results.parquet, results.csv  every run of the sweep, combined
    DIR/heatmap.png                   the grid (ampt_cli.sweep.heatmap; .pdf / .svg with --plot-format)
    DIR/sweep.json                    the summary (SweepResult.to_dict)

A chunk's part is written as soon as the chunk returns, through a temporary
name and ``os.replace``, so an interruption keeps every finished run.  With
``--resume`` the parts are read back and a run whose key (absolute path,
ετ, configuration hash, log digest: :func:`~ampt_cli.sweep.plan.run_key`)
is already there is not tracked again.  Runs of recordings that could not
be read are never saved as parts: a resumed sweep tries them again.
"""

from __future__ import annotations

import hashlib
from pathlib import Path
from typing import Any, Iterable, Sequence

import pyarrow as pa
import pyarrow.csv as pacsv
import pyarrow.parquet as pq

from ampt_cli.report import atomic_path

__all__ = ["COLUMNS", "SCHEMA", "outcome_row", "error_row", "ResultStore", "row_key", "write_table"]

SCHEMA = pa.schema(
    [
        ("recording", pa.string()),
        ("name", pa.string()),
        ("alpha_deg", pa.float64()),
        ("v_sing", pa.float64()),
        ("tau_percent", pa.float64()),
        ("verdict", pa.string()),
        ("reason", pa.string()),
        ("start_mode", pa.int8()),
        ("final_mode", pa.int8()),
        ("last_certified_mode", pa.int8()),
        ("mode_changes", pa.int32()),
        ("detection_time", pa.float64()),
        ("stop_step", pa.int32()),
        ("stop_time", pa.float64()),
        ("steps", pa.int32()),
        ("max_pose_width", pa.float64()),
        ("max_vel_width", pa.float64()),
        ("final_pose_width", pa.float64()),
        ("boxes_max", pa.int32()),
        ("refuted", pa.int32()),
        ("refine_pass", pa.int8()),
        ("seconds", pa.float64()),
        ("chunk", pa.string()),
        ("config_hash", pa.string()),
        ("log_digest", pa.string()),
    ]
)
"""Columns of ``results.parquet`` / ``results.csv`` (documented in docs/sweep.md).

``detection_time`` is the time of the first certified mode change (null
when none); ``final_mode`` is 0 unless the verdict is success; ``seconds``
is the wall time of the run's chunk divided by its number of runs (runs of a
batch share every step, so a run has no time of its own); ``boxes_max`` is
the largest union of boxes the run held and ``refuted`` the number of boxes
it dropped (set tracking); ``refine_pass`` the refinement pass that decided
the run (``[tracker] refine_passes``; 0: the configuration as written)."""

COLUMNS = tuple(SCHEMA.names)


def _float(v: Any) -> float | None:
    if v is None:
        return None
    v = float(v)
    return None if v != v else v


def outcome_row(summary: dict, entry, chunk: str = "", seconds: float | None = None) -> dict[str, Any]:
    """A results row from ``RunOutcome.to_dict()`` and the run's recording entry."""
    changes = summary.get("mode_changes") or []
    return {
        "recording": entry.path,
        "name": entry.label,
        "alpha_deg": entry.alpha_deg,
        "v_sing": entry.v_sing,
        "tau_percent": float(summary["tau_percent"]),
        "verdict": summary["verdict"],
        "reason": summary.get("reason", ""),
        "start_mode": int(summary["start_mode"]),
        "final_mode": int(summary["final_mode"]),
        "last_certified_mode": int(summary["last_certified_mode"]),
        "mode_changes": len(changes),
        "detection_time": _float(changes[0]["time"]) if changes else None,
        "stop_step": int(summary["stop_step"]),
        "stop_time": _float(summary["stop_time"]),
        "steps": int(summary["steps"]),
        "max_pose_width": _float(summary["max_pose_width"]),
        "max_vel_width": _float(summary["max_vel_width"]),
        "final_pose_width": _float(summary["final_pose_width"]),
        "boxes_max": int(summary.get("boxes_max", 1)),
        "refuted": int(sum(r["boxes"] for r in summary.get("refutations", ()))),
        "refine_pass": int((summary.get("refinement") or {}).get("pass", 0)),
        "seconds": _float(seconds),
        "chunk": chunk,
        "config_hash": entry.config_hash,
        "log_digest": entry.digest,
    }


def error_row(entry, tau: float | None) -> dict[str, Any]:
    """The row of a run whose recording could not be read (verdict ``error``)."""
    row = {c: None for c in COLUMNS}
    row.update(
        recording=entry.path, name=entry.label, alpha_deg=entry.alpha_deg, v_sing=entry.v_sing,
        tau_percent=tau, verdict="error", reason=entry.error, config_hash=entry.config_hash,
        log_digest=entry.digest, chunk="",
    )
    return row


def row_key(row: dict) -> tuple:
    """The :func:`~ampt_cli.sweep.plan.run_key` of a saved row."""
    return (str(Path(row["recording"]).resolve()), float(row["tau_percent"]), row["config_hash"], row["log_digest"])


def write_table(rows: Sequence[dict], parquet: Path | None = None, csv: Path | None = None) -> None:
    """Write rows (in :data:`SCHEMA`) as Parquet and / or CSV, atomically."""
    table = pa.Table.from_pylist(list(rows), schema=SCHEMA)
    if parquet is not None:
        with atomic_path(parquet) as tmp:
            pq.write_table(table, tmp)
    if csv is not None:
        with atomic_path(csv) as tmp:
            pacsv.write_csv(table, tmp)


class ResultStore:
    """The parts folder of a sweep's output (see the module docstring).

    Parameters
    ----------
    out_dir : path
        The sweep's ``--out`` folder (created when missing).
    resume : bool
        Keep the parts already there; without it they are removed first.
    """

    def __init__(self, out_dir: str | Path, resume: bool = False):
        self.out_dir = Path(out_dir)
        self.parts = self.out_dir / "parts"
        self.parts.mkdir(parents=True, exist_ok=True)
        if not resume:
            for p in self.parts.glob("part-*.parquet"):
                p.unlink()

    def saved(self) -> dict[tuple, dict]:
        """Rows already saved, by run key (a later part wins)."""
        out: dict[tuple, dict] = {}
        for p in sorted(self.parts.glob("part-*.parquet")):
            try:
                rows = pq.read_table(p, schema=SCHEMA).to_pylist()
            except (pa.ArrowInvalid, OSError):
                continue  # not one of ours or damaged: its runs are simply done again
            for row in rows:
                out[row_key(row)] = row
        return out

    def save(self, rows: Iterable[dict]) -> Path:
        """Write one chunk's rows as a new part; returns its path."""
        rows = list(rows)
        name = hashlib.sha256(repr(sorted(map(row_key, rows))).encode()).hexdigest()[:16]
        path = self.parts / f"part-{name}.parquet"
        write_table(rows, parquet=path)
        return path

    def write(self, rows: Sequence[dict]) -> dict[str, str]:
        """The combined ``results.parquet`` and ``results.csv``; returns their paths."""
        files = {"parquet": self.out_dir / "results.parquet", "csv": self.out_dir / "results.csv"}
        write_table(rows, parquet=files["parquet"], csv=files["csv"])
        return {k: str(v) for k, v in files.items()}
