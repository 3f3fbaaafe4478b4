"""Exception hierarchy: one root, :class:`CurvedFoldError`.

Errors that a user's input causes also derive from :class:`ValueError`, so
``except ValueError`` keeps working for callers that do not know this library.
"""

from __future__ import annotations

__all__ = ["CurvedFoldError", "SpecError", "GeometryError", "ExportError", "OutputError"]


class CurvedFoldError(Exception):
    """Root of every error this library raises on purpose."""


class SpecError(CurvedFoldError, ValueError):
    """A spec file or spec mapping is invalid.

    ``source`` is the file (or ``"<spec>"``), ``path`` the field path such as
    ``crease[0].alpha_deg[2]``; ``str(err)`` is one line naming both.
    """

    def __init__(self, message: str, *, source: str = "<spec>", path: str = "") -> None:
        self.source = source
        self.path = path
        self.detail = message
        where = f"{source}: {path}: " if path else f"{source}: "
        super().__init__(where + message)


class GeometryError(CurvedFoldError, ValueError):
    """The parameters describe no foldable geometry (e.g. k sin(alpha) = 0).

    ``field`` names the offending parameter where one can be named.
    """

    def __init__(self, message: str, *, field: str = "") -> None:
        self.field = field
        self.detail = message
        super().__init__(f"{field}: {message}" if field else message)


class ExportError(CurvedFoldError, ValueError):
    """An object cannot be written in the requested format."""


class OutputError(ExportError):
    """An output cannot be written where it was asked for: its folder is a file or cannot be
    made, it is not writable, the disk is full. ``str(err)`` names the path; the CLI treats
    it as bad input (exit 2)."""
