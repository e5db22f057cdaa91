"""Many runs at once: ``ampt sweep`` (recordings × ετ), ``ampt batch``
(recordings against expectations), ``ampt calibrate`` (ετ by bisection).

Every run goes through the batched tracker: the runs of a chunk are tracked
by one :func:`~ampt_cli.tracker.track_batch` call, the chunks spread over
local processes or a Dask cluster (:mod:`ampt_cli.sweep.execute`).
See docs/sweep.md.
"""

from ampt_cli.sweep.plan import PAPER_TAUS, find_recordings, layout, load_logs, parse_taus
from ampt_cli.sweep.results import COLUMNS, SCHEMA
from ampt_cli.sweep.run import SweepResult, run_sweep

__all__ = [
    "COLUMNS",
    "PAPER_TAUS",
    "SCHEMA",
    "SweepResult",
    "find_recordings",
    "layout",
    "load_logs",
    "parse_taus",
    "run_sweep",
]
