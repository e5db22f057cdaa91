"""Robot models, registered by their config key (``[robot] kind``) as ``ampt.robots`` plugins.

``ROBOTS`` (config key -> model class) and :func:`make_robot` come from
``robots/registry.py``, which imports a robot only when it is asked for.
Each robot is a folder of its own (``robots/<name>/``: spec, equations,
point model, model); the modules here are the generic machinery.
"""

from __future__ import annotations

from ampt_cli.robots.base import RobotModel
from ampt_cli.robots.registry import ROBOTS, make_robot

__all__ = ["RobotModel", "ROBOTS", "make_robot"]
