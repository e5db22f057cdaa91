"""The ``ampt`` command: a typer app whose verbs live one per module.

Each verb module exposes ``register(app)``; the list below is the whole
command surface.  The CLI is thin: every verb calls a library function that
returns a result object and only formats it.
"""

from __future__ import annotations

import importlib
import sys

from ampt_cli.cli.main import app

__all__ = ["app"]

# verb modules, in the order they appear in --help; a missing module is a bug
_VERBS = (
    "ampt_cli.cli.config_cmd",
    "ampt_cli.cli.simulate_cmd",
    "ampt_cli.cli.model_cmd",
    "ampt_cli.cli.track_cmd",
    "ampt_cli.cli.stream_cmd",
    "ampt_cli.cli.compare_cmd",
    "ampt_cli.cli.sweep_cmd",
    "ampt_cli.cli.batch_cmd",
    "ampt_cli.cli.calibrate_cmd",
    "ampt_cli.cli.warmup_cmd",
)



def _verbs_to_load(argv: list[str]) -> tuple[str, ...]:
    """The verb modules this process needs: the one named on the command line of ``ampt``, else every one.

    ``ampt track LOG`` needs the track verb only: importing the nine others
    (their options, rich tables and progress bars, the simulator's settings)
    cost a cold start about 0.1-0.2 s.  Each module is named after its verb
    (``track_cmd`` for ``ampt track``).  Anything else (``ampt --help``, a
    mistyped verb, the library imported by tests or another program) loads
    every verb, so that help and errors list them all.
    """
    import os

    if not argv or os.path.basename(argv[0]) != "ampt":
        return _VERBS
    words = [a for a in argv[1:] if not a.startswith("-")]  # the root options (--debug, --version) take no value
    if not words or any(a in ("--help", "--version") for a in argv[1: argv.index(words[0])]):
        return _VERBS
    wanted = f"ampt_cli.cli.{words[0]}_cmd"
    return (wanted,) if wanted in _VERBS else _VERBS


for _name in _verbs_to_load(sys.argv):
    try:
        _module = importlib.import_module(_name)
    except ModuleNotFoundError as exc:  # verbs still being written
        if exc.name != _name:
            raise
        continue
    _module.register(app)
