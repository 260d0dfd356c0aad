"""Adapters to other libraries; each imports its library lazily (optional extras)."""

from .control import to_control_system

__all__ = ["to_control_system"]
