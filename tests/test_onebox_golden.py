"""``[tracker] max_boxes = 1`` reproduces the one-box tracker of the first round, float for float.

``golden/onebox.json`` was written by ``golden/make_onebox_golden.py`` at the
commit it names, before set tracking existed: for each run the sha256 of
its per-step rows (every column, floats as IEEE bytes) and its summary.
Set tracking added columns (``boxes``, ``refuted``); the digest here is taken
over the columns the golden rows had.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import pytest

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE / "golden"))

from make_onebox_golden import SUMMARY_KEYS, row_digest  # noqa: E402

from ampt_cli.pipeline import track_log  # noqa: E402

GOLDEN = json.loads((HERE / "golden" / "onebox.json").read_text())
ROOT = HERE.parent
CONFIG = ROOT / "configs" / "dextar.toml"
NEW_COLUMNS = {"boxes", "refuted", "_boxes"}
ONE_BOX = {"tracker": {"max_boxes": 1}}


def _log(key: str, recordings: Path) -> Path:
    """The shipped sample logs, and the simulated cases pinned as files in golden/sim.

    The simulated cases are no longer made by this session's simulator: its
    floats moved with the environment (a dependency's release), so the same
    seed gave other recordings and the digests failed on the tracker's
    behalf.  ``onebox.json`` ``sim_recordings`` says where their digests come from.
    """
    where, stem = key.split("|")[0].split("/")
    return (ROOT / "sample_logs" if where == "sample_logs" else HERE / "golden" / "sim") / f"{stem}.csv"


def _check(key: str, recordings: Path, backend: str | None = None) -> None:
    want = GOLDEN["runs"][key]
    _, method, tau = key.split("|")
    overrides = dict(ONE_BOX)
    res = track_log(_log(key, recordings), CONFIG, tau_percent=float(tau), method=method, overrides=overrides,
                    **({} if backend is None else {"backend": backend}))
    rows = [{k: v for k, v in r.items() if k not in NEW_COLUMNS} for r in res.outcome.rows]
    got = {"rows": row_digest(rows), "n_rows": len(rows), **{k: res.summary[k] for k in SUMMARY_KEYS}}
    assert got == want, f"{key}: differs from the one-box tracker of {GOLDEN['commit']}"


@pytest.mark.parametrize(
    "key", sorted(k for k in GOLDEN["runs"] if "|dynamics|" in k or k.endswith("|10"))
)
def test_one_box_is_the_first_round_tracker(key, recordings):
    """The dynamics runs through the default (compiled) backend; the baselines (numpy, unchanged) at one ετ."""
    _check(key, recordings)


NUMPY_SAMPLE = "sample_logs/cross_a060_v0974|dynamics|10"  # the fast tier's one numpy run (docs/testing.md)


@pytest.mark.parametrize("key", [k if k == NUMPY_SAMPLE else pytest.param(k, marks=pytest.mark.slow)
                                 for k in sorted(GOLDEN["runs"]) if k.endswith("|dynamics|10")])
def test_one_box_numpy_reference_is_the_first_round_tracker(key, recordings):
    """The numpy reference too (one ετ: it is slow)."""
    _check(key, recordings, backend="numpy")
