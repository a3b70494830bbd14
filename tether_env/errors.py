"""Exception hierarchy for tether_env: catch ``TetherEnvError`` to catch everything the package
raises on purpose."""

from __future__ import annotations


class TetherEnvError(Exception):
    """Base class of every error raised deliberately by tether_env."""


class InfeasibleConfigurationError(TetherEnvError, ValueError):
    """Parameters that individually are valid but admit no taut steady spin (a tether slack or
    infinitely stretched, or three lengths that cannot close a triangle)."""
