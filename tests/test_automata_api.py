"""The Python facade of the engine: constructors, I/O, errors, witnesses and the docs' examples."""

from __future__ import annotations

import doctest
import json
import re
from pathlib import Path

import pytest

import tdlkit
from tdlkit import Automaton, AutomatonFormatError, StateLimitError, TdlkitIOError
from tdlkit import automata as A
from tdlkit.errors import AlphabetError, TdlkitError

ROOT = Path(__file__).resolve().parent.parent

ISSUE_EXAMPLE = {
    "states": 3,
    "initial": 0,
    "events": [
        {
            "name": "A.obst",
            "controllable": False,
            "label": "obst",
            "process": "GoTo",
            "instance": None,
            "copy": None,
            "agent": "A",
            "scope": "shared",
        }
    ],
    "transitions": [[0, 0, 1], [1, None, 2]],
    "marked": [2],
    "success": [2],
    "failure": [],
    "bound": [],
}


def machine() -> Automaton:
    return Automaton.from_dict(
        {
            "states": 3,
            "initial": 0,
            "events": [
                {"name": "start", "controllable": True},
                {"name": "finish"},
                {"name": "break"},
            ],
            "transitions": [[0, 0, 1], [1, 1, 0], [1, 2, 2]],
            "marked": [0],
        }
    )


def test_the_issue_json_example_round_trips_exactly() -> None:
    a = Automaton.from_dict(ISSUE_EXAMPLE)
    out = a.to_dict()
    for key in ("states", "initial", "events", "transitions", "marked", "success", "failure"):
        assert out[key] == ISSUE_EXAMPLE[key], key
    assert a.transitions() == [(0, "A.obst", 1), (1, None, 2)]
    assert a.status(2) == "success" and a.status(0) is None
    assert Automaton.from_json(a.to_json()) == a


def test_minimal_input_gets_documented_defaults() -> None:
    a = Automaton.from_dict(
        {
            "states": 2,
            "initial": 0,
            "events": [{"name": "e"}],
            "transitions": [[0, 0, 1]],
            "failure": [1],
        }
    )
    assert a.events[0]["controllable"] is False
    assert a.events[0]["scope"] == "local"
    assert a.marked == [1], "marked defaults to success ∪ failure"


@pytest.mark.parametrize(
    ("text", "field", "pattern"),
    [
        ('{"states": 2', None, r"bad\.json:1:\d+: invalid json"),
        (
            '{"states": 2, "initial": 0, "events": [{"name": "a"}], "transitions": [[0, 5, 1]]}',
            "transitions[0][1]",
            r"event index 5 out of range",
        ),
        (
            '{"states": 2, "initial": 0, "events": [{"name": "a"}], "transitions": [[0, 0, 9]]}',
            "transitions[0][2]",
            r"state 9 out of range",
        ),
        ('{"states": 2, "initial": 7, "events": [], "transitions": []}', "initial", r"state 7"),
        ('{"states": "x", "initial": 0, "events": [], "transitions": []}', "states", r"integer"),
        ('{"initial": 0, "events": [], "transitions": []}', "states", r"states"),
    ],
)
def test_malformed_json_names_the_file_and_field(
    text: str, field: str | None, pattern: str
) -> None:
    with pytest.raises(AutomatonFormatError) as info:
        Automaton.from_json(text, path="bad.json")
    err = info.value
    assert err.path == "bad.json"
    assert str(err).startswith("bad.json")
    assert re.search(pattern, str(err)), str(err)
    if field is not None:
        assert err.field == field


def test_two_initial_states_are_refused() -> None:
    with pytest.raises(AutomatonFormatError, match="initial"):
        Automaton.from_json('{"states": 2, "initial": [0, 1], "events": [], "transitions": []}')


def test_errors_are_value_errors_and_tdlkit_errors() -> None:
    with pytest.raises(ValueError):
        Automaton.from_json("[]")
    with pytest.raises(TdlkitError):
        Automaton.from_json("[]")


def test_unserialisable_dict_is_a_format_error() -> None:
    with pytest.raises(AutomatonFormatError, match="JSON-serialisable"):
        Automaton.from_dict({"states": object()})


def test_read_json_and_faudes_files(tmp_path: Path) -> None:
    a = machine()
    (tmp_path / "m.json").write_text(a.to_json())
    assert Automaton.read_json(tmp_path / "m.json") == a
    gen = tmp_path / "m.gen"
    a.write_faudes(gen, name="machine")
    back = Automaton.read_faudes(gen)
    assert A.language_equal(back, a) and A.language_equal(back, a, generated=True)
    assert sorted(back.controllable_events) == ["start"]
    assert Automaton.read_faudes(gen.read_text()).num_states == 3


def test_missing_and_non_utf8_files_raise_typed_errors(tmp_path: Path) -> None:
    with pytest.raises(TdlkitIOError) as info:
        Automaton.read_faudes(tmp_path / "nope.gen")
    assert info.value.path is not None and info.value.path.endswith("nope.gen")
    bad = tmp_path / "bad.gen"
    bad.write_bytes(b"<Generator>\xff\xfe")
    with pytest.raises(AutomatonFormatError, match="UTF-8"):
        Automaton.read_faudes(bad)


def test_malformed_gen_reports_the_line(tmp_path: Path) -> None:
    path = tmp_path / "broken.gen"
    path.write_text('<Generator>\n"g"\n<Alphabet>\n"a"\n</Alphabet>\n<States>\n1 2\n<TransRel>\n')
    with pytest.raises(AutomatonFormatError) as info:
        Automaton.read_faudes(path)
    assert info.value.path == str(path)
    assert info.value.line is not None and info.value.line >= 1
    assert str(info.value).startswith(str(path))


def test_failed_write_leaves_no_partial_file(tmp_path: Path) -> None:
    eps = Automaton.from_dict(
        {"states": 2, "initial": 0, "events": [], "transitions": [[0, None, 1]], "marked": [1]}
    )
    target = tmp_path / "eps.gen"
    with pytest.raises(AutomatonFormatError, match=r"ε|epsilon"):
        eps.write_faudes(target)
    assert not target.exists()
    with pytest.raises(TdlkitIOError):
        machine().write_faudes(tmp_path / "no-such-dir" / "m.gen")
    assert list(tmp_path.iterdir()) == []


def test_blocking_witness_and_deadlocks() -> None:
    m = machine()
    assert not A.is_nonblocking(m)
    assert A.blocking_witness(m) == (2, ["start", "break"])
    assert A.deadlock_witness(m) == (2, ["start", "break"])
    assert A.deadlocks(m) == [2]
    t = A.trim(m)
    assert t.num_states == 2 and A.is_nonblocking(t)


def test_supcon_on_machine_and_buffer() -> None:
    def unit(name: str, start: str, finish: str) -> Automaton:
        return Automaton.from_dict(
            {
                "states": 2,
                "initial": 0,
                "events": [{"name": start, "controllable": True}, {"name": finish}],
                "transitions": [[0, 0, 1], [1, 1, 0]],
                "marked": [0],
            }
        )

    plant = A.product(unit("M1", "s1", "f1"), unit("M2", "s2", "f2"))
    buffer = Automaton.from_dict(
        {
            "states": 2,
            "initial": 0,
            "events": [{"name": "f1"}, {"name": "s2", "controllable": True}],
            "transitions": [[0, 0, 1], [1, 1, 0]],
            "marked": [0],
        }
    )
    closed = A.product(plant, buffer)
    violation = A.controllability_violation(plant, closed)
    assert violation is not None
    trace, event = violation
    assert event == "f1" and trace[-1] == "s1"
    sup = A.supcon(plant, buffer)
    assert A.is_controllable(plant, sup) and A.is_nonblocking(sup)
    assert A.language_included(sup, closed) and not A.language_equal(sup, closed)
    assert A.minimize(sup).num_states <= sup.num_states


def test_supcon_with_foreign_spec_event_is_an_alphabet_error() -> None:
    spec = Automaton.from_dict(
        {"states": 1, "initial": 0, "events": [{"name": "zz"}], "transitions": [], "marked": [0]}
    )
    with pytest.raises(AlphabetError, match="zz"):
        A.supcon(machine(), spec)


def test_conflicting_controllability_is_an_alphabet_error() -> None:
    other = Automaton.from_dict(
        {"states": 1, "initial": 0, "events": [{"name": "start"}], "transitions": [], "marked": [0]}
    )
    with pytest.raises(AlphabetError, match="start"):
        A.product(machine(), other)


def test_runaway_product_hits_the_state_limit() -> None:
    toggles = [
        Automaton.from_dict(
            {
                "states": 2,
                "initial": 0,
                "events": [{"name": f"t{i}"}],
                "transitions": [[0, 0, 1], [1, 0, 0]],
                "marked": [0],
            }
        )
        for i in range(24)
    ]
    with pytest.raises(StateLimitError, match="state limit of 5000"):
        A.product(*toggles, max_states=5000)
    assert A.product(*toggles[:10]).num_states == 1024


def test_project_and_inverse_project() -> None:
    m = machine()
    p = A.project(m, ["start", "finish"])
    assert sorted(p.event_names) == ["finish", "start"] and p.is_deterministic()
    with pytest.raises(ValueError, match="nope"):
        A.project(m, ["nope"])
    q = A.inverse_project(p, ["break"])
    assert q.num_transitions == p.num_transitions + p.num_states


def test_dot_output_mentions_every_event() -> None:
    dot = machine().to_dot("machine")
    assert dot.lstrip().startswith("digraph")
    for name in ("start", "finish", "break"):
        assert name in dot


def test_operations_type_check_their_arguments() -> None:
    with pytest.raises(TypeError):
        A.product(machine(), "not an automaton")  # type: ignore[arg-type]


@pytest.mark.parametrize("module", [tdlkit.automata, tdlkit.automaton])
def test_docstring_examples_run(module: object) -> None:
    failures, tried = doctest.testmod(module, raise_on_error=False)  # type: ignore[arg-type]
    assert tried > 0 and failures == 0


def test_readme_engine_example_runs() -> None:
    text = (ROOT / "README.md").read_text()
    block = text.split("## The automata engine", 1)[1].split("```python", 1)[1].split("```", 1)[0]
    namespace: dict[str, object] = {}
    lines = [ln.split("#", 1)[0].rstrip() for ln in block.splitlines()]
    exec("\n".join(lines), namespace)
    m = namespace["machine"]
    assert isinstance(m, Automaton)
    assert A.blocking_witness(m) == (2, ["start", "break"])


def test_demo_runs(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    from tdlkit import demo

    assert demo.main(["--max-time", "40", "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "supervisor: 20255 states" in out and "run:" in out
    for name in ("summary.json", "trace.jsonl", "run.mcap", "figure.png", "figure.pdf"):
        assert (tmp_path / name).exists(), name


def test_json_of_product_keeps_metadata() -> None:
    a = Automaton.from_dict(ISSUE_EXAMPLE)
    b = Automaton.from_dict(
        {"states": 2, "initial": 0, "events": [{"name": "x"}], "transitions": [[0, 0, 1]]}
    )
    p = A.product(a, b)
    d = json.loads(p.to_json())
    names = {e["name"]: e for e in d["events"]}
    assert names["A.obst"]["agent"] == "A" and names["A.obst"]["scope"] == "shared"
