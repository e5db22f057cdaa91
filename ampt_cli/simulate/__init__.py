"""Synthetic recordings with ground truth (point/float models of the robot).

``simulate(kind, config, out_dir, name, seed, alpha_deg, v_sing, fmt)``
writes a log (as a real acquisition would), its overlay, and the truth
apart; ``simulate_grid`` writes the paper's 27 crossings.  The models and
defaults are described in docs/simulator.md.
"""

from __future__ import annotations

from ampt_cli.simulate.grid import GRID_ALPHAS, GRID_SPEEDS, GridCase, GridResult, grid_cases, simulate_grid
from ampt_cli.simulate.model_error import model_error, residuals
from ampt_cli.simulate.recording import SimResult, simulate
from ampt_cli.simulate.run import SimData, run_simulation
from ampt_cli.simulate.settings import KINDS, QUANTIZATIONS, SimSettings, simulator_settings
from ampt_cli.simulate.writer import FORMATS, TRUTH_COLUMNS

__all__ = [
    "FORMATS",
    "GRID_ALPHAS",
    "GRID_SPEEDS",
    "GridCase",
    "GridResult",
    "KINDS",
    "QUANTIZATIONS",
    "SimData",
    "SimResult",
    "SimSettings",
    "TRUTH_COLUMNS",
    "grid_cases",
    "model_error",
    "residuals",
    "run_simulation",
    "simulate",
    "simulate_grid",
    "simulator_settings",
]
