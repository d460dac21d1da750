"""tdlkit: robot tasks as process expressions, compiled into discrete-event supervisors.

The package is a typed facade over a Rust core (``tdlkit._core``):

* :class:`Automaton` and :mod:`tdlkit.automata`: generators, products, supervisory control;
* :func:`parse`, :func:`load` and :mod:`tdlkit.lang`: the Task Description Language;
* :mod:`tdlkit.errors`: the exceptions every layer raises;
* ``tdl`` (:mod:`tdlkit.cli`): the command line.
"""

from __future__ import annotations

from tdlkit import automata
from tdlkit._core import __version__
from tdlkit.automaton import Automaton, EventDict
from tdlkit.errors import (
    AlphabetError,
    AutomatonFormatError,
    StateLimitError,
    TdlCheckError,
    TdlError,
    TdlkitError,
    TdlkitIOError,
    TdlSyntaxError,
)
from tdlkit.lang import Compiled, Program, Task, format_source, load, parse

__all__ = [
    "AlphabetError",
    "Automaton",
    "AutomatonFormatError",
    "Compiled",
    "EventDict",
    "Program",
    "StateLimitError",
    "Task",
    "TdlCheckError",
    "TdlError",
    "TdlSyntaxError",
    "TdlkitError",
    "TdlkitIOError",
    "__version__",
    "automata",
    "format_source",
    "load",
    "parse",
]
