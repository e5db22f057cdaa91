"""Configuration: TOML files and log overlays into validated :class:`Config` objects.

``load_config`` reads the main file (and an optional overlay and
command-line overrides), ``config_for_log`` finds the overlay of a log by
itself, ``derived_quantities`` gives the figures ``ampt config check`` shows.
The file layout is documented in ``docs/configuration.md``.
"""

from __future__ import annotations

from ampt_cli.config.derived import (
    ConfigCheck,
    check_config,
    derived_quantities,
)
from ampt_cli.config.loader import (
    config_for_log,
    jsonable,
    load_config,
    overlay_path_for,
    parse_overrides,
)
from ampt_cli.config.schema import (
    Bounds,
    Config,
    EncoderSettings,
    InitialSettings,
    LogSettings,
    RobotSettings,
    SamplingSettings,
    TrackerSettings,
    UncertaintySettings,
)

__all__ = [
    "Bounds",
    "Config",
    "ConfigCheck",
    "EncoderSettings",
    "InitialSettings",
    "KNOWN_ROBOT_KINDS",
    "LogSettings",
    "RobotSettings",
    "SamplingSettings",
    "TrackerSettings",
    "UncertaintySettings",
    "check_config",
    "config_for_log",
    "derived_quantities",
    "jsonable",
    "load_config",
    "overlay_path_for",
    "parse_overrides",
]


def __getattr__(name: str):
    if name == "KNOWN_ROBOT_KINDS":  # the registered robots (robots/registry.py), read when asked for
        from ampt_cli.config.loader import __getattr__ as loader_attr

        return loader_attr(name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
