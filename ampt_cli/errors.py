"""Errors the user can act on.

Each subclass carries a ``slug`` (a stable machine name) and renders as one
line naming the file, the key / row / column and what was expected.  The CLI
catches only :class:`AmptError`, prints the line on stderr and exits with 2;
anything else is a bug and shows a traceback (with ``--debug`` always).
"""

from __future__ import annotations

__all__ = ["AmptError", "ConfigError", "LogError", "InputError", "RobotPluginError", "AmptWarning"]


class AmptError(Exception):
    """Base of every user-facing error: ``str(err)`` is the one-line message."""

    slug = "error"

    def __init__(self, message: str):
        super().__init__(message)
        self.message = message

    def __str__(self) -> str:  # one line, always
        return " ".join(self.message.split("\n"))


class ConfigError(AmptError):
    """A TOML configuration file is unusable (syntax, key, type, bounds)."""

    slug = "config"


class LogError(AmptError):
    """A recording is unusable (format, columns, values, sampling)."""

    slug = "log"


class InputError(AmptError):
    """Another unusable input: command-line value, expectation file, ..."""

    slug = "input"


class RobotPluginError(AmptError):
    """A robot (an ``ampt.robots`` entry point) is unusable: it does not import, lacks a hook, its members
    have the wrong shapes or its equations disagree with its own loop closure (``robots/registry.py``,
    ``robots/check.py``).  The line names the plugin and what is wrong."""

    slug = "robot-plugin"


class AmptWarning(UserWarning):
    """A value that is legal but unusual (a plausibility warning): the run goes on.

    Issued with :func:`warnings.warn`; the CLI prints each one as one line
    ``warning: <message>`` on stderr, and the pipeline keeps them in
    ``summary.json`` ``warnings``.
    """
