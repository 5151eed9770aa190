"""Errors of the CAD importer."""
from __future__ import annotations

from firetwin.errors import FiretwinError


class CadImportError(FiretwinError, ValueError):
    """A drawing or image cannot be turned into a Layout; the message names the file (and entity/layer when known)."""
