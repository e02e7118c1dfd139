"""The exceptions of aehrl: every bad input becomes one of these, with a one-line message.

The command line prints ``str(error)`` and exits with status 2; the Python API lets the
typed exception through so callers can catch exactly what they expect.
"""

from __future__ import annotations


class AehrlError(Exception):
    """Base of every error aehrl reports to a user (bad input, not a bug)."""


class ConfigError(AehrlError):
    """A file (or in-memory document) that does not satisfy its schema.

    ``str()`` is one line: ``FILE:LINE:COL KEY: MESSAGE`` with whatever of the position is known.
    """

    def __init__(self, message: str, *, source: str | None = None, line: int | None = None,
                 column: int | None = None, key: str | None = None) -> None:
        self.message = message
        self.source = source
        self.line = line
        self.column = column
        self.key = key
        super().__init__(self._render())

    def _render(self) -> str:
        where = self.source or ""
        if where and self.line is not None:
            where += f":{self.line}"
            if self.column is not None:
                where += f":{self.column}"
        head = " ".join(part for part in (where, self.key) if part)
        text = " ".join(self.message.split())  # always one line
        return f"{head}: {text}" if head else text


class PlanError(ConfigError):
    """A plan that does not fit its context (unknown, missing or repeated ids, bad routes)."""


class ContextError(ConfigError):
    """A context that cannot be simulated (coinciding POIs, unknown robot type, ...)."""


class RegistryError(AehrlError):
    """An unknown or duplicated registry key (a ``type:`` in YAML, a plugin part)."""


class ArgumentError(AehrlError, ValueError):
    """A bad argument to a command or an API function (a negative seed, a zero budget, an unknown split).

    Still a ``ValueError``, as these were before they had a type of their own.
    """


class CheckpointError(AehrlError):
    """A checkpoint directory that is missing, incomplete or unsafe to load."""


class LocatedValueError(ValueError):
    """Raised inside pydantic validators to point an error at a sub-key.

    ``loc`` is relative to the model being validated, e.g. ``("tasks", 3, "x")``; the YAML
    loader maps it to the file position of that key.
    """

    def __init__(self, loc: tuple[str | int, ...], message: str) -> None:
        self.loc = tuple(loc)
        super().__init__(message)
