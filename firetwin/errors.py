"""The package-wide error hierarchy.

Every error a user can cause derives from :class:`FiretwinError`; the CLI maps it to a one-line message and exit
code 2 (bad input) in one place (:func:`firetwin.cli.main`). Subclasses also mix in the matching builtin so that
callers who catch ``ValueError`` keep working.
"""
from __future__ import annotations


class FiretwinError(Exception):
    """Base of every error Firetwin raises for a user mistake or an impossible request."""


class ConfigError(FiretwinError, ValueError):
    """A parameter value is invalid (names the parameter and the value)."""
