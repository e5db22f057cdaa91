"""refused_imports.refused: a package refused for the time of a call, and only when it is not loaded yet."""

from __future__ import annotations

import importlib
import sys

import pytest

from ampt_cli.refused_imports import refused


def test_a_package_not_loaded_is_refused_inside_and_importable_after():
    name = "mailbox"  # a standard-library package nothing in ampt or its tests imports
    if name in sys.modules:
        pytest.skip(f"{name} is loaded already in this process")
    with refused(name, "for this test"), pytest.raises(ImportError, match="not needed for this test"):
        importlib.import_module(name)
    assert name not in sys.modules
    assert importlib.import_module(name).__name__ == name  # the finder is gone after the block
    assert not any(type(f).__name__ == "_Refuse" for f in sys.meta_path)


def test_a_loaded_package_is_left_alone_and_the_finder_goes_on_error():
    with refused("json", "here"):  # loaded already (pytest imports it): nothing to refuse
        assert importlib.import_module("json.decoder")
    with pytest.raises(RuntimeError), refused("mailbox_never", "here"):
        raise RuntimeError("the block fails")
    assert not any(type(f).__name__ == "_Refuse" for f in sys.meta_path)
