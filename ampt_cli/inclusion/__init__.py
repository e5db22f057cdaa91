"""Enclosures of differential inclusions (Algorithm 1)."""

from ampt_cli.inclusion.second_order import FlowResult, enclose_flow

__all__ = ["FlowResult", "enclose_flow"]
