"""Robots as plugins (``robots/registry.py``, ``robots/check.py``): the recipe of docs/robot-model.md followed,
and a bad plugin's one line.

The recipe's test writes a robot package into ``tmp_path`` with a
``*.dist-info/entry_points.txt`` beside it, and runs ``ampt track`` in a
subprocess whose ``PYTHONPATH`` holds that folder: ``importlib.metadata``
finds the entry point there exactly as it finds an installed package's (a
``pip install`` into the test's venv would change it for every later test).
The bad plugins are loaded in process, through the registry's entry points
replaced by the test's own.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap
from importlib.metadata import EntryPoint
from pathlib import Path

import pytest
from typer.testing import CliRunner

from ampt_cli.cli import app
from ampt_cli.config import load_config
from ampt_cli.errors import RobotPluginError
from ampt_cli.robots import registry

ROOT = Path(__file__).resolve().parent.parent
DEXTAR = ROOT / "configs" / "dextar.toml"
LOG = ROOT / "sample_logs" / "cross_a090_v0779.csv"
runner = CliRunner()

# The plugin of the recipe: a five-bar of another lab, under its own kind.  It reuses the DexTAR's
# equations and point model (a new robot writes its own, steps 2-3 of the recipe; reusing them keeps
# the test off a numba compile), with its own spec and model class.
SPEC_PY = '''
"""A lab's five-bar: its spec (step 1 of docs/robot-model.md, 'Adding a robot')."""
import dataclasses

from ampt_cli.robots.fivebar.spec import SPEC as FIVEBAR

SPEC = dataclasses.replace(FIVEBAR, kind="labbar", label="lab five-bar", model="labbar_robot.model:LabBar",
                           config="labbar.toml")
'''
MODEL_PY = '''
"""Its model (step 4): an EquationsRobot subclass on its equations, with its spec."""
from ampt_cli.robots.fivebar.model import FiveBar
from labbar_robot.spec import SPEC


class LabBar(FiveBar):
    SPEC = SPEC
'''
ENTRY_POINTS = "[ampt.robots]\nlabbar = labbar_robot.spec:SPEC\n"


def _write_plugin(root: Path, package: str = "labbar_robot", spec: str = SPEC_PY, model: str = MODEL_PY,
                  entry_points: str = ENTRY_POINTS) -> Path:
    """The plugin's package and its distribution metadata in ``root`` (what ``pip install`` would write)."""
    pkg = root / package
    pkg.mkdir(parents=True)
    (pkg / "__init__.py").write_text('"""A robot for ampt."""\n')
    (pkg / "spec.py").write_text(textwrap.dedent(spec))
    (pkg / "model.py").write_text(textwrap.dedent(model))
    dist = root / f"{package}-0.1.dist-info"
    dist.mkdir()
    (dist / "METADATA").write_text(f"Metadata-Version: 2.1\nName: {package}\nVersion: 0.1\n")
    (dist / "entry_points.txt").write_text(entry_points)
    return root


def _config(tmp_path: Path, kind: str) -> Path:
    """The DexTAR's configuration with ``[robot] kind`` naming the plugin (step 5)."""
    text = DEXTAR.read_text(encoding="utf-8")
    assert text.count('kind = "fivebar"') == 1
    path = tmp_path / f"{kind}.toml"
    path.write_text(text.replace('kind = "fivebar"', f'kind = "{kind}"'), encoding="utf-8")
    return path


def test_builtin_robots_are_entry_points():
    """pyproject.toml registers the built-in robots the way a plugin registers (make install)."""
    from importlib.metadata import entry_points

    names = {ep.name: ep.value for ep in entry_points(group=registry.GROUP)}
    assert names == registry.BUILTIN
    assert registry.kinds()[:2] == ("fivebar", "3rpr")


def test_recipe_plugin_tracks_end_to_end(tmp_path):
    """Steps 1-6 of the recipe: the plugin package found through its entry point, tracked by ``ampt track``."""
    plugins = _write_plugin(tmp_path / "site")
    config = _config(tmp_path, "labbar")
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(plugins), os.environ.get("PYTHONPATH", "")])}
    ampt = [sys.executable, "-m", "ampt_cli.cli"] if not (Path(sys.executable).parent / "ampt").exists() else \
        [str(Path(sys.executable).parent / "ampt")]
    check = subprocess.run([*ampt, "config", "check", str(config)], capture_output=True, text=True, env=env,
                           timeout=300)
    assert check.returncode == 0, check.stderr
    assert "robot labbar: shapes and derivatives agree" in check.stdout
    outs = {}
    for kind, cfg in (("labbar", config), ("fivebar", DEXTAR)):
        out = tmp_path / f"out_{kind}"
        r = subprocess.run([*ampt, "track", str(LOG), "--config", str(cfg), "--out", str(out)], capture_output=True,
                           text=True, env=env, timeout=300)
        assert r.returncode == 0, r.stderr
        outs[kind] = json.loads((out / "summary.json").read_text())
    lab, ref = outs["labbar"], outs["fivebar"]
    assert "labbar.toml" in lab["config"]
    assert lab["verdict"] == ref["verdict"] == "success"
    for key in ("start_mode", "final_mode", "steps", "max_pose_width", "final_pose_width", "boxes_max", "branches",
                "refutations"):
        assert lab[key] == ref[key], key  # the same robot under another name: the same floats
    import pandas as pd

    pd.testing.assert_frame_equal(pd.read_parquet(tmp_path / "out_labbar" / "steps.parquet"),
                                  pd.read_parquet(tmp_path / "out_fivebar" / "steps.parquet"))


# -- bad plugins: one line each ------------------------------------------------------------------------
@pytest.fixture
def plugins(tmp_path, monkeypatch):
    """Install entry points of the test's choosing (``{kind: "module:attr"}``) with ``tmp_path`` on sys.path."""
    monkeypatch.syspath_prepend(str(tmp_path))

    def install(points: dict[str, str]):
        eps = [EntryPoint(name=k, value=v, group=registry.GROUP) for k, v in points.items()]
        monkeypatch.setattr(registry, "_entry_points", lambda: eps)
        registry.reset()

    yield install
    registry.reset()


def _bad_model(tmp_path: Path, package: str, body: str, kind: str) -> str:
    """A plugin whose model is a FiveBar with ``body`` in its class (its spec names it)."""
    spec = SPEC_PY.replace("labbar_robot", package).replace('kind="labbar"', f'kind="{kind}"')
    model = (f"from ampt_cli.robots.fivebar.model import FiveBar\nfrom {package}.spec import SPEC\n\n\n"
             f"class LabBar(FiveBar):\n    SPEC = SPEC\n" + textwrap.indent(textwrap.dedent(body), "    "))
    _write_plugin(tmp_path, package, spec, model, "")
    return f"{package}.spec:SPEC"


def _cli_line(config: Path) -> str:
    r = runner.invoke(app, ["config", "check", str(config)])
    assert r.exit_code == 2, r.output
    lines = [l for l in r.stderr.splitlines() if not l.startswith("warning: ")]
    assert len(lines) == 1 and "Traceback" not in r.output, r.stderr
    return lines[0]


def test_plugin_that_does_not_import(tmp_path, plugins):
    plugins({"ghost": "ghost_robot.spec:SPEC"})
    with pytest.raises(RobotPluginError, match=r"robot plugin 'ghost' .*cannot import its spec 'ghost_robot.spec:SPEC': "
                                               r"ModuleNotFoundError"):
        registry.spec("ghost")
    line = _cli_line(_config(tmp_path, "ghost"))
    assert "robot plugin 'ghost'" in line and "ModuleNotFoundError" in line
    assert load_config(DEXTAR).robot.kind == "fivebar"  # the other robots still work


def test_plugin_whose_spec_is_wrong(tmp_path, plugins):
    value = _bad_model(tmp_path, "mixed_robot", "", "other")  # the spec says kind "other", the entry point "mixed"
    plugins({"mixed": value})
    with pytest.raises(RobotPluginError, match=r"robot plugin 'mixed'.*its spec's kind is 'other' \(expected the "
                                               r"entry point's name, 'mixed'\)"):
        registry.spec("mixed")


def test_plugin_missing_a_hook(tmp_path, plugins):
    value = _bad_model(tmp_path, "nohook_robot", "ik_point = None\n", "nohook")
    plugins({"nohook": value})
    line = _cli_line(_config(tmp_path, "nohook"))
    assert "robot plugin 'nohook' (" in line
    assert "has no ik_point (expected the members of the recipe)" in line


def test_plugin_equations_missing_a_function(tmp_path, plugins):
    body = '''
    import types as _t
    from ampt_cli.robots.fivebar import equations as _e
    EQUATIONS_MODULE = _t.ModuleType("noeq_robot.equations")
    vars(EQUATIONS_MODULE).update({k: v for k, v in vars(_e).items() if k != "b_diag" and not k.startswith("__")})
    '''
    plugins({"noeq": _bad_model(tmp_path, "noeq_robot", body, "noeq")})
    with pytest.raises(RobotPluginError, match=r"its equations noeq_robot.equations have no b_diag"):
        registry.robot_class("noeq")


def test_plugin_with_wrong_shapes(tmp_path, plugins):
    body = '''
    def lce(self, x, q, xi):
        return super().lce(x, q, xi)[..., :1]
    '''
    plugins({"short": _bad_model(tmp_path, "short_robot", body, "short")})
    line = _cli_line(_config(tmp_path, "short"))
    assert line.startswith("error: robot plugin 'short' (ampt.robots entry point short = 'short_robot.spec:SPEC'")
    assert ": lce returns shape (2, 1) (expected (2, 2))" in line


def test_plugin_whose_equations_disagree_with_finite_differences(tmp_path, plugins):
    body = '''
    def jac_x(self, x, q, xi):
        from ampt_cli.interval import scale
        return scale(super().jac_x(x, q, xi), 1.5)
    '''
    plugins({"skew": _bad_model(tmp_path, "skew_robot", body, "skew")})
    line = _cli_line(_config(tmp_path, "skew"))
    assert "robot plugin 'skew' (" in line and ": jac_x (A) disagrees with finite differences of lce at x = (" in line


def test_plugin_whose_b_disagrees(tmp_path, plugins):
    body = '''
    def fkm2_rhs(self, x, v, q, qd, xi):
        from ampt_cli.interval import scale
        return scale(super().fkm2_rhs(x, v, q, qd, xi), -1.0)
    '''
    plugins({"flip": _bad_model(tmp_path, "flip_robot", body, "flip")})
    line = _cli_line(_config(tmp_path, "flip"))
    assert "robot plugin 'flip' (" in line and ": fkm2_rhs (b) disagrees with the second derivative of lce" in line


def test_two_plugins_with_one_kind(tmp_path, monkeypatch):
    eps = [EntryPoint(name="twin", value=f"{p}.spec:SPEC", group=registry.GROUP) for p in ("a_robot", "b_robot")]
    monkeypatch.setattr(registry, "_entry_points", lambda: eps)
    registry.reset()
    try:
        with pytest.raises(RobotPluginError, match="robot kind 'twin' is registered by several distributions"):
            registry.spec("twin")
    finally:
        registry.reset()


def test_plugin_whose_dynamics_disagree_with_its_idm(tmp_path, plugins):
    body = '''
    def ddm_acc(self, x, q, qd, qdd, tau, xi, platform_force):
        from ampt_cli.interval import scale
        return scale(super().ddm_acc(x, q, qd, qdd, tau, xi, platform_force), 2.0)
    '''
    plugins({"heavy": _bad_model(tmp_path, "heavy_robot", body, "heavy")})
    line = _cli_line(_config(tmp_path, "heavy"))
    assert "robot plugin 'heavy' (" in line and ": ddm_acc does not enclose the acceleration" in line
