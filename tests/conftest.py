"""Shared pytest setup: the test helpers beside this file are importable as top-level modules
(``import faudes_bridge``, ``import strategies``) whatever pytest's import mode, and the run's
header says which libFAUDES is the oracle and how many random cases each oracle test runs."""

from __future__ import annotations

import os
import sys
from pathlib import Path

import pytest

_HERE = str(Path(__file__).resolve().parent)
if _HERE not in sys.path:
    sys.path.insert(0, _HERE)


def pytest_report_header(config: pytest.Config) -> list[str]:
    """One header line: the oracle's version and the examples per differential test."""
    try:
        import faudes_bridge

        oracle = str(faudes_bridge.faudes.Version()).split()[1]
    except Exception as exc:  # the header must never break collection
        oracle = f"unavailable ({exc.__class__.__name__})"
    examples = os.environ.get("TDLKIT_FUZZ_EXAMPLES", "default")
    return [f"tdlkit oracle: libFAUDES {oracle}; TDLKIT_FUZZ_EXAMPLES={examples}"]
