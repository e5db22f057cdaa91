"""Robot models, registered by their config key (``[robot] kind``)."""

from __future__ import annotations

from ampt_cli.robots.base import RobotModel
from ampt_cli.robots.fivebar import FiveBar

__all__ = ["RobotModel", "FiveBar", "ROBOTS", "make_robot"]

ROBOTS = {"fivebar": FiveBar}


def make_robot(settings) -> RobotModel:
    """The model named by ``settings.kind`` (``config.schema.RobotSettings``)."""
    return ROBOTS[settings.kind].from_settings(settings)
