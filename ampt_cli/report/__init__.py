"""Reports of a run: per-step table, summary.json and plots, written atomically."""

from __future__ import annotations

from pathlib import Path

from ampt_cli.report.atomic import atomic_path, write_json, write_text
from ampt_cli.report.steps import STEP_COLUMNS, StepWriter, read_steps

__all__ = [
    "atomic_path", "write_json", "write_text", "StepWriter", "STEP_COLUMNS", "read_steps", "write_reports",
    "finish_reports",
]


def write_reports(out_dir: Path, outcome, summary: dict, robot, fmt: str = "parquet", plot: bool = False) -> dict:
    """Write ``steps.<fmt>`` from the rows kept in ``outcome``, then the rest."""
    out_dir.mkdir(parents=True, exist_ok=True)
    steps = out_dir / f"steps.{fmt}"
    with StepWriter(steps, fmt) as w:
        w.add(outcome.rows)
    return finish_reports(out_dir, steps, summary, robot, outcome.name, plot)


def finish_reports(out_dir: Path, steps: Path, summary: dict, robot, name: str, plot: bool = False) -> dict:
    """``summary.json`` (and the PNGs with ``plot``) for a step table already written."""
    files = {"steps": str(steps)}
    if plot:
        from ampt_cli.report.plots import plot_run

        files.update(plot_run(out_dir, read_steps(steps), robot, name))
    summary_path = out_dir / "summary.json"
    files["summary"] = str(summary_path)
    write_json(summary_path, {**summary, "files": files})
    return files
