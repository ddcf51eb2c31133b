"""Exceptions that carry the location of bad input (file, line, key)."""

from __future__ import annotations


class RtvError(Exception):
    """Base class for every error rtvcore raises on purpose."""


class InputError(RtvError):
    """Bad input data: a file, a line in it, and what is allowed.

    Parameters
    ----------
    message : str
        What is wrong and what is allowed.
    path : str, optional
        The file the bad input came from.
    line : int, optional
        1-based line number in ``path``.
    """

    def __init__(self, message: str, path: str | None = None, line: int | None = None):
        self.path = path
        self.line = line
        self.reason = message
        where = ""
        if path is not None:
            where = f"{path}:{line}: " if line is not None else f"{path}: "
        super().__init__(where + message)


class ConfigError(RtvError):
    """A configuration key or value that the schema does not allow."""
