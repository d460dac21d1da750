"""Fuzzing of every file reader: TDL sources, world files, series files, automaton JSON,
libFAUDES ``.gen`` and BehaviorTree.CPP tree files (``tdl import``). Real files of the
repository are mutated (bytes cut, inserted, duplicated, numbers replaced by hostile
tokens); each reader must either accept the result or raise its typed ``tdlkit`` error
naming the file — never another exception, never a panic of the Rust core.
``TDLKIT_FUZZ_EXAMPLES`` scales the cases (``make fuzz``).
"""

from __future__ import annotations

import contextlib
import os
import re
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import tdlkit
from tdlkit import _core, data
from tdlkit import automata as A
from tdlkit.btcpp import import_tree
from tdlkit.errors import AutomatonFormatError, BehaviorTreeError, TdlkitError, WorldError
from tdlkit.experiment import ExperimentError, load_series

ROOT = Path(__file__).resolve().parent.parent
EXAMPLES = int(os.environ.get("TDLKIT_FUZZ_EXAMPLES", "60"))
FUZZ = settings(
    max_examples=EXAMPLES,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture],
)

HOSTILE = [
    "",
    "-1",
    "0",
    "1e308",
    "-1e308",
    "nan",
    "inf",
    '"x"',
    "[]",
    "[1]",
    "{}",
    "true",
    "99999999999999999999",
    "\u2225",
    "\x00",
    "((((",
]


@st.composite
def mutated(draw: st.DrawFn, text: str) -> str:
    """``text`` after one to four random edits."""
    for _ in range(draw(st.integers(1, 4))):
        kind = draw(st.sampled_from(["cut", "insert", "number", "duplicate", "truncate"]))
        n = len(text)
        i = draw(st.integers(0, max(0, n - 1)))
        if kind == "cut":
            j = draw(st.integers(i, min(n, i + 40)))
            text = text[:i] + text[j:]
        elif kind == "insert":
            text = (
                text[:i]
                + draw(st.sampled_from([*HOSTILE, "\n", "=", "]", "[[", "-e->"]))
                + text[i:]
            )
        elif kind == "number":
            nums = list(re.finditer(r"-?\d+(\.\d+)?", text))
            if nums:
                m = nums[draw(st.integers(0, len(nums) - 1))]
                text = text[: m.start()] + draw(st.sampled_from(HOSTILE)) + text[m.end() :]
        elif kind == "duplicate":
            lines = text.splitlines(keepends=True)
            if lines:
                k = draw(st.integers(0, len(lines) - 1))
                lines.insert(k, lines[k])
                text = "".join(lines)
        else:
            text = text[:i]
    return text


def _write(tmp: Path, name: str, text: str) -> Path:
    p = tmp / name
    p.write_bytes(text.encode("utf-8", "surrogatepass"))
    return p


WORLD = (data.worlds_dir() / "aalborg-d1.toml").read_text()
SERIES = (
    (data.series_dir() / "series2.toml")
    .read_text()
    .replace(
        'task_file = "campaigns.tdl"',
        f'task_file = "{data.series_dir() / "campaigns.tdl"}"',
    )
)
PAPER = (ROOT / "examples" / "paper.tdl").read_text()
AUTOMATON = tdlkit.load(ROOT / "examples" / "paper.tdl").task("Agent").compile().automaton
# `.gen` has no ε: the deterministic equivalent is what a user would write out.
GEN = A.determinize(AUTOMATON).write_faudes()


@FUZZ
@given(text=mutated(WORLD))
def test_world_files(tmp_path_factory: pytest.TempPathFactory, text: str) -> None:
    tmp = tmp_path_factory.mktemp("w")
    p = _write(tmp, "w.toml", text)
    try:
        _core.world_geometry(str(p))
    except WorldError as e:
        assert str(p) in str(e) or "w.toml" in str(e), str(e)


def test_a_binary_series_file_is_a_clear_error(tmp_path: Path) -> None:
    p = tmp_path / "bin.toml"
    p.write_bytes(bytes(range(256)) * 2)
    with pytest.raises(ExperimentError, match="not UTF-8"):
        load_series(p)


@FUZZ
@given(text=mutated(SERIES))
def test_series_files(tmp_path_factory: pytest.TempPathFactory, text: str) -> None:
    tmp = tmp_path_factory.mktemp("s")
    p = _write(tmp, "s.toml", text)
    try:
        s = load_series(p)
        for name in s.presets:
            s.preset(name)
    except ExperimentError as e:
        assert "s.toml" in str(e), str(e)


@FUZZ
@given(text=mutated(PAPER))
def test_tdl_sources(text: str) -> None:
    try:
        prog = tdlkit.parse(text, "fuzz.tdl")
    except TdlkitError as e:
        assert "fuzz.tdl" in str(e), str(e)
        return
    for t in prog.tasks[:3]:
        with contextlib.suppress(TdlkitError):
            t.compile(1)


@FUZZ
@given(text=mutated(AUTOMATON.to_json()))
def test_automaton_json(text: str) -> None:
    try:
        tdlkit.Automaton.from_json(text, path="fuzz.json")
    except AutomatonFormatError as e:
        assert "fuzz.json" in str(e), str(e)


@FUZZ
@given(text=mutated(GEN))
def test_faudes_gen(tmp_path_factory: pytest.TempPathFactory, text: str) -> None:
    p = _write(tmp_path_factory.mktemp("g"), "g.gen", text)
    try:
        tdlkit.Automaton.read_faudes(p)
    except AutomatonFormatError as e:
        assert "g.gen" in str(e), str(e)


XML_HOSTILE = [
    "<",
    ">",
    "&",
    "&amp;",
    "&x;",
    '"',
    "</Sequence>",
    "<Inverter>",
    "<Sequence/>",
    '<SubTree ID="MainTree"/>',
    '<SubTree ID="DoorClosed"/>',
    '<RetryUntilSuccessful num_attempts="-1">',
    '<!DOCTYPE r [<!ENTITY a "b">]>',
    "<![CDATA[x]]>",
    "<?pi x?>",
    "\x00",
    "\udcff",
]


@st.composite
def xml_mutated(draw: st.DrawFn, text: str) -> str:
    """``text`` after ``mutated``'s edits and up to three XML-specific insertions."""
    text = draw(mutated(text))
    for _ in range(draw(st.integers(0, 3))):
        i = draw(st.integers(0, len(text)))
        text = text[:i] + draw(st.sampled_from(XML_HOSTILE)) + text[i:]
    return text


TREES = [
    (ROOT / "tests" / "btcpp" / n).read_text() for n in ("door_subtree.xml", "format3_ports.xml")
]


@FUZZ
@given(text=st.sampled_from(TREES).flatmap(xml_mutated), approximate=st.booleans())
def test_behavior_tree_files(text: str, approximate: bool) -> None:
    data = text.encode("utf-8", "surrogatepass")
    try:
        imported = import_tree(data, "fuzz.xml", approximate=approximate)
    except BehaviorTreeError as e:
        assert "fuzz.xml" in str(e), str(e)
        assert "internal error" not in str(e), str(e)
        return
    # What was imported is checked TDL with one task per tree, the main one first.
    prog = tdlkit.parse(imported.text, "imported.tdl")
    assert {t.name for t in prog.tasks} == set(imported.tasks)
    assert imported.tasks[0] == imported.main
