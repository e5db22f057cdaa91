"""Shared test fixtures (kept small and generic)."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import pytest

REPO_ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture
def repo_root() -> Path:
    """The repository checkout (where configs/ and sample_logs/ live)."""
    return REPO_ROOT


@pytest.fixture
def dextar_toml() -> Path:
    """The shipped DexTAR configuration."""
    return REPO_ROOT / "configs" / "dextar.toml"


@pytest.fixture
def write_file(tmp_path: Path) -> Callable[[str, str], Path]:
    """``write_file(name, text)`` writes ``text`` to ``tmp_path / name``."""

    def write(name: str, text: str) -> Path:
        path = tmp_path / name
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text, encoding="utf-8")
        return path

    return write


# --- every CPU rounding mode in turn, set with the C library's fesetround ----
from fenv import LIBM, MODES  # noqa: E402


@pytest.fixture(params=sorted(MODES))
def rounding(request):
    """The name of the rounding mode in force for the test (restored after)."""
    old = LIBM.fegetround()
    assert LIBM.fesetround(MODES[request.param]) == 0
    try:
        yield request.param
    finally:
        LIBM.fesetround(old)
