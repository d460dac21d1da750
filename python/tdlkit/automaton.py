"""The :class:`Automaton` facade: a finite-state generator held by the Rust engine.

An automaton is immutable. Build one from the JSON format (:meth:`Automaton.from_dict`,
:meth:`Automaton.from_json`), from libFAUDES ``.gen`` text (:meth:`Automaton.read_faudes`),
or as the result of an operation in :mod:`tdlkit.automata`.

The JSON format::

    {"states": 3, "initial": 0,
     "events": [{"name": "A.obst", "controllable": false, "label": "obst",
                 "process": "GoTo", "instance": null, "copy": null, "agent": "A",
                 "scope": "shared"}],
     "transitions": [[0, 0, 1], [1, null, 2]],
     "marked": [2], "success": [2], "failure": [], "bound": []}

A transition is ``[source, event index or null for ε, target]``. On input only ``states``,
``initial``, ``events[].name`` and ``transitions`` are required.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any, Literal, TypedDict

from tdlkit import _core
from tdlkit.errors import AutomatonFormatError, TdlkitIOError


class EventDict(TypedDict):
    """One event of an automaton, as in the JSON format."""

    name: str
    """The unique name, e.g. ``A.obst``."""
    controllable: bool
    """Issued by the supervisor (True) or reported by a behaviour (False)."""
    label: str | None
    """The name inside the process declaration, before renaming."""
    process: str | None
    """The declaring process."""
    instance: str | None
    """The instance (parse-tree leaf) the event belongs to."""
    copy: int | None
    """The ``::`` slot, if any."""
    agent: str | None
    """The agent the event is scoped to."""
    scope: Literal["local", "shared", "global"]
    """Visibility of the event."""


Status = Literal["success", "failure", "bound"]


def _read_text(path: str | os.PathLike[str]) -> str:
    try:
        data = Path(path).read_bytes()
    except OSError as exc:
        raise TdlkitIOError(f"{path}: {exc.strerror or exc}", path=str(path)) from None
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise AutomatonFormatError(
            f"{path}: not UTF-8 text (byte {exc.start})", path=str(path)
        ) from None


def _looks_like_gen(text: str) -> bool:
    return "<" in text or "\n" in text or "[" in text


class Automaton:
    """A finite-state generator with TDL statuses.

    Example:
        >>> from tdlkit import Automaton
        >>> a = Automaton.from_dict({"states": 2, "initial": 0,
        ...     "events": [{"name": "go", "controllable": True}],
        ...     "transitions": [[0, 0, 1]], "success": [1]})
        >>> a.num_states, a.num_transitions, a.marked
        (2, 1, [1])
    """

    __slots__ = ("_inner",)

    def __init__(self, inner: _core.Automaton) -> None:
        """Wraps an engine automaton; use the ``from_*`` constructors instead."""
        self._inner = inner

    # ----- construction and I/O -------------------------------------------------------

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> Automaton:
        """Builds an automaton from the JSON format as a Python dict.

        Raises:
            AutomatonFormatError: a missing or malformed field, naming it.
        """
        try:
            text = json.dumps(data)
        except (TypeError, ValueError) as exc:
            raise AutomatonFormatError(f"not JSON-serialisable: {exc}") from None
        return cls(_core.Automaton.from_json(text))

    @classmethod
    def from_json(cls, text: str, *, path: str | None = None) -> Automaton:
        """Parses the JSON format. ``path`` only names the source in errors.

        Raises:
            AutomatonFormatError: malformed JSON, a missing field, an id out of range.
        """
        return cls(_core.Automaton.from_json(text, path))

    @classmethod
    def read_json(cls, path: str | os.PathLike[str]) -> Automaton:
        """Reads a JSON file.

        Raises:
            TdlkitIOError: the file cannot be read.
            AutomatonFormatError: its content is malformed (the message names the file).
        """
        return cls(_core.Automaton.from_json(_read_text(path), str(path)))

    @classmethod
    def read_faudes(cls, path_or_text: str | os.PathLike[str]) -> Automaton:
        """Reads a libFAUDES ``.gen`` file, or parses ``.gen`` text given directly.

        A plain ``Generator`` or a ``System`` (with controllable events) is accepted.

        Raises:
            TdlkitIOError: the file cannot be read.
            AutomatonFormatError: malformed text (with the line), several initial states.
        """
        if isinstance(path_or_text, str) and (path_or_text == "" or _looks_like_gen(path_or_text)):
            return cls(_core.Automaton.from_gen(path_or_text))
        return cls(_core.Automaton.from_gen(_read_text(path_or_text), str(path_or_text)))

    def to_dict(self) -> dict[str, Any]:
        """The JSON format as a dict (every key present)."""
        result: dict[str, Any] = json.loads(self._inner.to_json())
        return result

    def to_json(self) -> str:
        """The JSON format as compact text."""
        return self._inner.to_json()

    def write_faudes(
        self, path: str | os.PathLike[str] | None = None, *, name: str = "generator"
    ) -> str:
        """The libFAUDES ``.gen`` text; also written to ``path`` when given.

        Raises:
            AutomatonFormatError: the automaton has ε-transitions (``.gen`` cannot say ε).
            TdlkitIOError: the file cannot be written.
        """
        text = self._inner.to_gen(name)
        if path is not None:
            _write_text(path, text)
        return text

    def to_dot(self, name: str = "G") -> str:
        """Graphviz DOT text: marked states double-circled, statuses coloured."""
        return self._inner.to_dot(name)

    # ----- inspection -------------------------------------------------------------------

    @property
    def num_states(self) -> int:
        """The number of states."""
        return self._inner.num_states

    @property
    def num_transitions(self) -> int:
        """The number of transitions (ε included)."""
        return self._inner.num_transitions

    @property
    def initial(self) -> int | None:
        """The initial state, None for the empty generator."""
        return self._inner.initial

    @property
    def events(self) -> list[EventDict]:
        """The alphabet with full metadata, in id order."""
        events: list[EventDict] = self.to_dict()["events"]
        return events

    @property
    def event_names(self) -> list[str]:
        """Event names in id order."""
        return self._inner.event_names

    @property
    def controllable_events(self) -> list[str]:
        """Names of the controllable events."""
        return self._inner.controllable_events

    @property
    def marked(self) -> list[int]:
        """Marked states, ascending."""
        return self._inner.marked

    @property
    def success(self) -> list[int]:
        """Successful final states, ascending."""
        return self._inner.success

    @property
    def failure(self) -> list[int]:
        """Unsuccessful final states, ascending."""
        return self._inner.failure

    @property
    def bound(self) -> list[int]:
        """Bound states of a bounded ``::``, ascending."""
        return self._inner.bound

    def transitions(self) -> list[tuple[int, str | None, int]]:
        """``(source, event name or None for ε, target)`` for every transition, sorted."""
        return self._inner.transitions()

    def status(self, state: int) -> Status | None:
        """The TDL status of ``state``."""
        return self._inner.status(state)  # type: ignore[return-value]

    def is_deterministic(self) -> bool:
        """No ε and at most one successor per (state, event)."""
        return self._inner.is_deterministic()

    def __repr__(self) -> str:
        return self._inner.__repr__()

    def __eq__(self, other: object) -> bool:
        """Structural equality (same numbering); use ``automata.language_equal`` for languages."""
        return isinstance(other, Automaton) and self._inner == other._inner

    def __hash__(self) -> int:
        return hash((self.num_states, self.num_transitions))


def read_supervisors(path: str | os.PathLike[str]) -> list[Automaton]:
    """The supervisors of a ``tdl synth -o`` file: one automaton (the monolithic supervisor),
    or every member of a modular set (``{"method": "modular", "supervisors": [...]}``,
    ``tdl synth --modular``), in order.

    Raises:
        TdlkitIOError: the file cannot be read.
        AutomatonFormatError: its content is malformed (the message names the file).
    """
    text = _read_text(path)
    try:
        data = json.loads(text)
    except ValueError:
        data = None
    if not (isinstance(data, dict) and "supervisors" in data):
        return [Automaton.read_json(path)]
    members = data["supervisors"]
    if not isinstance(members, list):
        raise AutomatonFormatError(f"{path}: `supervisors` must be a list of automata")
    return [
        Automaton.from_json(json.dumps(m), path=f"{path} (supervisor {i + 1})")
        for i, m in enumerate(members)
    ]


def _write_text(path: str | os.PathLike[str], text: str) -> None:
    """Writes atomically: a failed write never leaves a half-written file behind."""
    target = Path(path)
    tmp = target.with_name(f".{target.name}.tmp-{os.getpid()}")
    try:
        tmp.write_text(text, encoding="utf-8")
        os.replace(tmp, target)
    except OSError as exc:
        tmp.unlink(missing_ok=True)
        raise TdlkitIOError(f"{path}: {exc.strerror or exc}", path=str(path)) from None
