"""The TDL front end from Python: parse, load, errors with diagnostics, compile, provenance."""

from __future__ import annotations

from pathlib import Path

import pytest

import tdlkit
from tdlkit import TdlCheckError, TdlkitIOError, TdlSyntaxError
from tdlkit import automata as A

ROOT = Path(__file__).resolve().parent.parent
DELIVERY = "Agent := Init ; (Bumper # (Plan<goal> ; (GoTo(goal) # Detect)));"


def test_parse_lists_tasks_and_the_prelude() -> None:
    prog = tdlkit.parse(DELIVERY, "delivery.tdl")
    assert [t.name for t in prog.tasks] == ["Agent"]
    names = {p.name for p in prog.processes if p.from_prelude}
    # The prelude is the behaviour vocabulary's (tests/test_vocabulary.py for the rest).
    assert names == {b.name for b in tdlkit._core.behaviours() if b.in_prelude}
    assert {"Init", "GoTo", "Servo", "Timeout"} <= names


def test_syntax_error_carries_structured_diagnostics() -> None:
    with pytest.raises(TdlSyntaxError) as info:
        tdlkit.parse("Agent := Init ; (Bumper # ;", "b.tdl")
    diags = info.value.diagnostics()
    assert diags and diags[0]["code"] == "E0004"
    label = diags[0]["labels"][0]
    assert (label["file"], label["line"], label["column"]) == ("b.tdl", 1, 27)
    assert str(info.value).startswith("error[E0004]")
    assert isinstance(info.value, ValueError)


def test_check_error_for_unknown_process_and_arity() -> None:
    with pytest.raises(TdlCheckError) as info:
        tdlkit.parse("Agent := Nope ; GoTo(1, 2, 3, 4);", "c.tdl")
    codes = {d["code"] for d in info.value.diagnostics()}
    assert "E0006" in codes and "E0007" in codes


def test_check_false_returns_the_program_with_its_errors() -> None:
    prog = tdlkit.parse("Agent := Nope;", check=False)
    assert prog.has_errors
    assert "E0006" in prog.render_diagnostics()
    with pytest.raises(TdlCheckError):
        prog.task("Agent").compile()


def test_load_reads_real_files_and_reports_missing_ones(tmp_path: Path) -> None:
    prog = tdlkit.load(ROOT / "examples" / "paper.tdl")
    assert len(prog.tasks) >= 9
    with pytest.raises(TdlkitIOError):
        tdlkit.load(tmp_path / "absent.tdl")


def test_invalid_utf8_is_a_syntax_error_not_a_crash() -> None:
    with pytest.raises(TdlSyntaxError) as info:
        tdlkit.parse(b"Agent := Init\xff;")
    assert info.value.diagnostics()[0]["code"] == "E0001"


def test_compiled_states_know_their_live_instances() -> None:
    c = tdlkit.parse(DELIVERY, "d.tdl").task().compile()
    a = c.automaton
    assert a.initial is not None
    assert c.describe_state(a.initial) == "Init1:idle"
    names = [i.name for i in c.instances]
    assert names[:2] == ["Init1", "Bumper1"]
    goto = next(i for i in c.instances if i.process == "GoTo")
    assert (goto.file, goto.line) == ("d.tdl", 1) and goto.col == DELIVERY.index("GoTo") + 1
    live_sets = [c.active(s) for s in range(a.num_states)]
    assert any(
        act and {i.process for i, _ in act} >= {"Bumper", "GoTo", "Detect"} for act in live_sets
    ), "GoTo and Detect run under Bumper"
    assert a.success and a.failure


def test_minimized_compile_keeps_the_language_and_drops_provenance() -> None:
    task = tdlkit.parse(DELIVERY).task()
    full, small = task.compile(), task.compile(minimize=True)
    assert small.automaton.num_states < full.automaton.num_states
    assert A.language_equal(full.automaton, small.automaton)
    assert not small.has_provenance and small.active(0) is None


def test_copies_bound_the_recurrent_task() -> None:
    prog = tdlkit.load(ROOT / "examples" / "paper.tdl")
    one = prog.task("MultiRoom").compile(1).automaton
    three = prog.task("MultiRoom").compile(3).automaton
    assert one.bound and three.bound, "the :: bound state is reachable"
    assert one.num_states < three.num_states


def test_format_source_round_trips() -> None:
    text = tdlkit.format_source("Agent:=Init;(Bumper#Detect);")
    assert tdlkit.format_source(text) == text
    with pytest.raises(TdlSyntaxError):
        tdlkit.format_source("Agent := (")


def test_task_selection_errors_list_the_tasks() -> None:
    prog = tdlkit.load(ROOT / "examples" / "paper.tdl")
    with pytest.raises(TdlCheckError, match="MultiRoom"):
        prog.task(None)
    with pytest.raises(TdlCheckError):
        prog.task("NoSuchTask")


def test_lang_docstring_example() -> None:
    import doctest

    from tdlkit import lang

    failures, tried = doctest.testmod(lang)
    assert tried > 0 and failures == 0
