"""The two-step tracker: prediction by Algorithm 1, contraction by sub-paving."""

from ampt_cli.tracker.contraction import CellContraction, contract_cells
from ampt_cli.tracker.run import RunSpec, TrackOptions, track_batch
from ampt_cli.tracker.step import StepInput, StepResult, acceleration_enclosure, generic_step
from ampt_cli.tracker.verdict import EXIT_CODES, SYMBOLS, VERDICTS, RunOutcome

__all__ = [
    "CellContraction", "contract_cells", "RunSpec", "TrackOptions", "acceleration_enclosure",
    "track_batch", "StepInput", "StepResult", "generic_step", "RunOutcome", "VERDICTS", "SYMBOLS", "EXIT_CODES",
]
