"""The ceiling oracle (bench/ceiling.py) on one short simulated five-bar crossing.

* the true hypothesis (true geometry, true encoder offsets, true modes) passes every window
  within the slack the simulator's model error explains;
* the "no crossing" alternative needs an ε* > 0 (the run is decidable at small ετ);
* a hypothesis with the wrong torque scale (the log's torques halved) fails.
"""

from __future__ import annotations

import sys

import numpy as np
import pytest

from pathlib import Path

REPO_ROOT = Path(__file__).resolve().parents[1]

sys.path.insert(0, str(REPO_ROOT / "bench"))
ceiling = pytest.importorskip("ceiling")

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def crossing(tmp_path_factory):
    from ampt_cli.config import load_config
    from ampt_cli.simulate import simulate

    np.seterr(all="ignore")
    config = REPO_ROOT / "configs" / "dextar.toml"
    cfg = load_config(config)
    out = tmp_path_factory.mktemp("ceiling")
    res = simulate("crossing", cfg, out, "c90", seed=5, alpha_deg=90.0, v_sing=0.779, fmt="csv")
    ad = ceiling.Adapter("fivebar", cfg)
    run = ceiling.load_run(ad, __import__("pathlib").Path(res.files["log"]), "crossing", 90.0, 0.779)
    return ad, run


def test_truth_passes_every_window(crossing):
    ad, run = crossing
    eps_truth, cells = ceiling.truth_need(ceiling.Windows(ad, run))
    assert cells <= 1.0 + 1e-9  # the true offsets lie in the configured reading cell (pm1)
    assert eps_truth <= run.model_error_percent / 100.0  # here it even passes at ετ = 0
    assert eps_truth <= 0.0


def test_no_crossing_alternative_needs_torque(crossing):
    ad, run = crossing
    win = ceiling.Windows(ad, run)
    n = len(run.time)
    free = np.arange(run.k_pass - 10, run.k_pass + 10)
    res = ceiling.search(win, np.full(n, run.start_mode), free, [np.array(ceiling.FIVEBAR_CORNER, float)],
                         maxiter=25, polish=5)
    assert res[0]["infeasible"] <= ceiling.FEAS_TOL
    assert res[0]["eps"] > 0.10  # a fast perpendicular crossing: far above the configured 10 %


def test_wrong_torque_scale_fails(crossing):
    import copy

    ad, run = crossing
    bad = copy.copy(run)
    bad.tau = 0.5 * run.tau
    eps_bad, _ = ceiling.truth_need(ceiling.Windows(ad, bad))
    eps_truth, _ = ceiling.truth_need(ceiling.Windows(ad, run))
    assert eps_bad > eps_truth + 0.05
    assert eps_bad > run.model_error_percent / 100.0
