"""The exceptions tdlkit raises.

Every error the engine reports arrives as one of these classes, raised from a single
translation point in the extension module. Each carries structured fields (``path``,
``line``, ``field``) besides its message, so callers can point at the bad input without
parsing text.
"""

from __future__ import annotations

import json
from typing import Any


class TdlkitError(Exception):
    """Base class of every tdlkit error.

    Attributes:
        message: the human-readable text (also ``str(exc)``).
        path: the file the bad input came from, if any.
        line: the 1-based line in that file, if known.
        field: the field or construct concerned (``transitions[3][1]``), if known.
    """

    def __init__(
        self,
        message: str,
        *,
        path: str | None = None,
        line: int | None = None,
        field: str | None = None,
    ) -> None:
        super().__init__(message)
        self.message = message
        self.path = path
        self.line = line
        self.field = field


class AutomatonFormatError(TdlkitError, ValueError):
    """Malformed automaton input: bad JSON or ``.gen`` text, ids out of range, two initial
    states."""


class AlphabetError(TdlkitError, ValueError):
    """Events that cannot be combined: conflicting controllability, a specification event the
    plant lacks."""


class StateLimitError(TdlkitError):
    """A construction would exceed the configured state limit (``max_states``)."""


class TdlkitIOError(TdlkitError, OSError):
    """A file could not be read or written."""


class TdlError(TdlkitError):
    """A TDL program was rejected; carries the front end's diagnostics.

    ``str(exc)`` is the rustc-like rendering (no colour); :meth:`diagnostics` gives the same
    findings as data.
    """

    def __init__(self, message: str, *, diagnostics_json: str = "[]") -> None:
        super().__init__(message)
        self._diagnostics_json = diagnostics_json

    def diagnostics(self) -> list[dict[str, Any]]:
        """Each finding: ``severity``, ``code``, ``message``, ``file``, ``line``, ``col``,
        ``labels``, ``notes``, ``help``."""
        result: list[dict[str, Any]] = json.loads(self._diagnostics_json)
        return result


class TdlSyntaxError(TdlError, ValueError):
    """The text is not TDL: bad bytes, an unknown character, a parse error."""


class TdlCheckError(TdlError):
    """The program parses but the checker or the compiler rejects it."""


class WorldError(TdlkitError, ValueError):
    """A world file cannot be read or is malformed (with its line and field)."""


class RobotDescriptionError(TdlkitError, ValueError):
    """A robot description file (``tdl check --robot``) that cannot be read: ``str(exc)`` is
    ``path:line:col: field: reason``."""


class BehaviorTreeError(TdlkitError, ValueError):
    """A BehaviorTree.CPP tree file cannot be imported (or a task exported): malformed or
    hostile XML, an unknown node, a cycle of SubTrees, a node TDL has no exact counterpart
    for (without ``approximate``). The message lists every finding, one
    ``file:line:col: severity: message`` per line."""


class RunError(TdlkitError):
    """A run cannot start: an unknown platform, a missing robot, a behaviour the platform
    cannot carry, a process without a behaviour."""


class Terminated(KeyboardInterrupt):
    """SIGTERM arrived (the handler :func:`on_sigterm` installs raises it). A
    ``KeyboardInterrupt``, so it stops a run the way Ctrl-C does and no ``except Exception``
    swallows it."""


class RunInterrupted(KeyboardInterrupt):
    """A run was stopped by Ctrl-C or SIGTERM; ``run`` is what it recorded so far (status
    ``interrupted``), ``signal`` the signal's number."""

    def __init__(self, run: Any, signal: int) -> None:
        super().__init__(f"the run was interrupted (signal {signal})")
        self.run = run
        self.signal = signal


def on_sigterm() -> None:
    """Makes SIGTERM raise :class:`Terminated` in the main thread (a no-op elsewhere)."""
    import signal
    import threading

    if threading.current_thread() is not threading.main_thread():
        return

    def handler(signum: int, frame: object) -> None:
        raise Terminated(f"signal {signum}")

    signal.signal(signal.SIGTERM, handler)


__all__ = [
    "AlphabetError",
    "AutomatonFormatError",
    "BehaviorTreeError",
    "RunError",
    "RunInterrupted",
    "StateLimitError",
    "TdlCheckError",
    "TdlError",
    "TdlSyntaxError",
    "TdlkitError",
    "TdlkitIOError",
    "Terminated",
    "WorldError",
    "on_sigterm",
]
