"""Reports of a run: per-step table, summary.json and plots, written atomically."""

from __future__ import annotations

from pathlib import Path

from ampt_cli.report.atomic import atomic_path, write_json, write_text
from ampt_cli.report.steps import BOX_COLUMNS, STEP_COLUMNS, StepWriter, read_boxes, read_steps

__all__ = [
    "atomic_path", "write_json", "write_text", "StepWriter", "STEP_COLUMNS", "BOX_COLUMNS", "read_steps",
    "read_boxes", "write_reports", "finish_reports",
]


def write_reports(out_dir: Path, outcome, summary: dict, robot, fmt: str = "parquet", plot: bool = False) -> dict:
    """Write ``steps.<fmt>`` from the rows kept in ``outcome``, then the rest."""
    out_dir.mkdir(parents=True, exist_ok=True)
    steps = out_dir / f"steps.{fmt}"
    from ampt_cli.robots.base import pose_names

    with StepWriter(steps, fmt, pose_names=pose_names(robot)) as w:
        w.add(outcome.rows)
    return finish_reports(out_dir, steps, summary, robot, outcome.name, plot)


def finish_reports(out_dir: Path, steps: Path, summary: dict, robot, name: str, plot: bool = False,
                   boxes: Path | None = None, plot_options: dict | None = None) -> dict:
    """``summary.json`` (and the figures with ``plot``) for a step table (and boxes table) already written.

    ``plot_options`` are passed to :func:`ampt_cli.report.plots.plot_run`
    (``log_path``, ``success_width``, ``diverged_width``, ``dpi``, ``fmt``).
    """
    files = {"steps": str(steps)}
    if boxes is not None:
        files["union"] = str(boxes)
    if plot:
        from ampt_cli.report.plots import plot_run

        box_cols = read_boxes(boxes) if boxes is not None else None
        files.update(plot_run(out_dir, read_steps(steps), robot, name, box_cols, summary=summary,
                              **(plot_options or {})))
    summary_path = out_dir / "summary.json"
    files["summary"] = str(summary_path)
    write_json(summary_path, {**summary, "files": files})
    return files
