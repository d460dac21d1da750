"""tdlkit: robot tasks as process expressions, compiled into discrete-event supervisors.

The package is a typed facade over a Rust core (``tdlkit._core``):

* :class:`Automaton` and :mod:`tdlkit.automata`: generators, products, supervisory control;
* :mod:`tdlkit.errors`: the exceptions every layer raises.
"""

from __future__ import annotations

from tdlkit import automata
from tdlkit._core import __version__
from tdlkit.automaton import Automaton, EventDict
from tdlkit.errors import (
    AlphabetError,
    AutomatonFormatError,
    StateLimitError,
    TdlkitError,
    TdlkitIOError,
)

__all__ = [
    "AlphabetError",
    "Automaton",
    "AutomatonFormatError",
    "EventDict",
    "StateLimitError",
    "TdlkitError",
    "TdlkitIOError",
    "__version__",
    "automata",
]
