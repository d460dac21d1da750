"""The data shipped inside the package, so an installed wheel runs without the source checkout.

This package owns the files the names of the command line resolve to:

* ``worlds/``: the simulator's worlds (``--world grasp-lab``, ``world = "aalborg-d1"``);
* ``series/``: the experiment series of ``tdl experiment series1 …`` and the task file
  they run (``campaigns.tdl``, named relative to the series files);
* ``profiles/``: the hardware profiles (``profile = "hw1996"``);
* ``prelude.tdl``: a read-only copy of the standard prelude, for reading. The engine
  embeds its own (``crates/tdlkit-lang/src/prelude.tdl``, the one source); this copy is
  checked byte-identical to it by ``tests/test_package.py``.

Invariant: everything here is found with :mod:`importlib.resources`, never relative to the
checkout, and explicit paths given by a user always win over these names.
"""

from __future__ import annotations

from importlib.resources import files
from pathlib import Path

from tdlkit.errors import TdlkitIOError


def root() -> Path:
    """The directory of the shipped data.

    Raises:
        TdlkitIOError: the package is not on the file system (a zipped install): the
            engine reads worlds and tasks by path, so the data must be real files.
    """
    d = files(__name__)
    if not isinstance(d, Path):
        raise TdlkitIOError(
            f"tdlkit's data is inside an archive ({d}); install tdlkit unpacked", path=str(d)
        )
    return d


def worlds_dir() -> Path:
    """The shipped worlds (``grasp-lab.toml``, ``aalborg-d1.toml``)."""
    return root() / "worlds"


def series_dir() -> Path:
    """The shipped experiment series and their task file."""
    return root() / "series"


def profiles_dir() -> Path:
    """The shipped hardware profiles."""
    return root() / "profiles"


def prelude_path() -> Path:
    """The read-only copy of the standard prelude."""
    return root() / "prelude.tdl"


__all__ = ["prelude_path", "profiles_dir", "root", "series_dir", "worlds_dir"]
