"""Package layout rules (docs/architecture.md): import boundaries and ``__all__``."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "ampt_cli"


def _modules(sub: str) -> list[Path]:
    return sorted((PACKAGE / sub).rglob("*.py"))


def _imports(tree: ast.Module, module_path: Path) -> list[str]:
    """Absolute names of everything a module imports (relative imports resolved)."""
    parts = module_path.relative_to(PACKAGE.parent).with_suffix("").parts
    package = parts[:-1]  # x/__init__.py and x/y.py both live in package x
    names = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names.extend(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level == 0:
                names.append(node.module or "")
                continue
            if node.level > len(package):
                names.append("<above ampt_cli>")
                continue
            base = package[: len(package) - node.level + 1]
            names.append(".".join([*base, *([node.module] if node.module else [])]))
    return names


def test_import_resolver():
    fake = PACKAGE / "interval" / "fake.py"
    tree = ast.parse("import numpy\nfrom . import _round\nfrom ..errors import AmptError\nfrom ... import x\n")
    assert _imports(tree, fake) == ["numpy", "ampt_cli.interval", "ampt_cli.errors", "<above ampt_cli>"]


def _outside_interval(name: str) -> bool:
    return name == "<above ampt_cli>" or (
        (name == "ampt_cli" or name.startswith("ampt_cli.")) and not (name + ".").startswith("ampt_cli.interval.")
    )


@pytest.mark.parametrize("path", _modules("interval"), ids=lambda p: p.name)
def test_interval_imports_nothing_from_ampt(path):
    tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
    bad = [name for name in _imports(tree, path) if _outside_interval(name)]
    assert not bad, f"{path.relative_to(PACKAGE.parent)} imports {bad} (interval/ must stand alone)"


def _defines_all(tree: ast.Module) -> bool:
    for node in tree.body:
        targets = node.targets if isinstance(node, ast.Assign) else [node.target] if isinstance(node, ast.AnnAssign) else []
        if any(isinstance(t, ast.Name) and t.id == "__all__" for t in targets):
            return True
    return False


@pytest.mark.parametrize("path", _modules("interval") + _modules("config"), ids=lambda p: f"{p.parent.name}/{p.name}")
def test_module_declares_all(path):
    tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
    assert _defines_all(tree), f"{path.relative_to(PACKAGE.parent)} has no __all__"


def test_layout_checks_see_modules():
    assert _modules("interval") and _modules("config")


_ROBOT_FOLDERS = sorted(p.parent.name for p in (PACKAGE / "robots").glob("*/spec.py"))


@pytest.mark.parametrize("path", sorted((PACKAGE / "robots").glob("*.py")), ids=lambda p: p.name)
def test_generic_robot_modules_import_no_robot(path):
    """robots/*.py is the machinery: a robot is its folder, found through the registry (docs/architecture.md)."""
    tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
    bad = [n for n in _imports(tree, path) if any(n.startswith(f"ampt_cli.robots.{r}") for r in _ROBOT_FOLDERS)]
    assert not bad, f"{path.relative_to(PACKAGE.parent)} imports {bad}"


def test_every_robot_is_one_folder():
    assert _ROBOT_FOLDERS == ["fivebar", "rpr3"]
    for name in _ROBOT_FOLDERS:
        have = {p.name for p in (PACKAGE / "robots" / name).glob("*.py")}
        assert {"spec.py", "equations.py", "point.py", "model.py"} <= have, name


@pytest.mark.parametrize("path", _modules("config") + [PACKAGE / "preflight.py"], ids=lambda p: p.name)
def test_no_robot_kind_branches_outside_the_robots(path):
    import re

    text = path.read_text(encoding="utf-8")
    assert not re.search(r'robot\.kind [!=]= "', text), f"{path.name} branches on a robot kind"
