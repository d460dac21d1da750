"""The behaviour vocabulary as Python sees it: ``_core.behaviours()`` is the Rust registry
(crates/tdlkit-ir/src/vocabulary.rs), the lists kept in Python agree with it, and the
capability check ``tdl check --platform`` renders ``P0001`` like every other diagnostic."""

from __future__ import annotations

import json
from pathlib import Path

from click.testing import CliRunner

import tdlkit
from tdlkit import _core
from tdlkit import experiment as X
from tdlkit.behaviour import Behaviour, Observation, Step
from tdlkit.cli import main
from tdlkit.plots import DRIVER_COLOURS
from tdlkit.run import platforms, run

ROOT = Path(__file__).resolve().parents[1]
PAPER = ROOT / "examples" / "paper.tdl"


def test_behaviours_is_the_registry() -> None:
    specs = _core.behaviours()
    names = [b.name for b in specs]
    assert len(names) == len(set(names))
    assert {"Init", "GoTo", "Servo", "Plan", "Timeout", "Retreat"} <= set(names)
    goto = next(b for b in specs if b.name == "GoTo")
    assert [(p.name, p.type, p.default) for p in goto.params] == [
        ("goal", "point", '"heading"'),
        ("obstacles", "obstacles", '"none"'),
    ]
    assert [e.name for e in goto.events if e.controllable] == ["start"]
    assert [e.name for e in goto.events if e.shared] == ["obst"]
    assert goto.needs == ["drive"]
    servo = next(b for b in specs if b.name == "Servo")
    assert servo.needs == ["drive", "door_detector"]
    assert ("landmark_lost", "mistaken-doorway") in [(f.event, f.cause) for f in servo.failures]
    plan = next(b for b in specs if b.name == "Plan")
    assert plan.params[0].variadic
    causes = _core.failure_causes()
    for b in specs:
        assert _core.behaviour_requirements(b.name) == b.needs
        for f in b.failures:
            assert f.cause in causes
            assert f.event in {e.name for e in b.events if not e.controllable}


def test_platform_capabilities_use_the_vocabulary_names() -> None:
    known = platforms()
    needs = {c for b in _core.behaviours() for c in b.needs}
    assert "door_detector" in known["robuter"]["capabilities"]
    assert "door_detector" not in known["labmate"]["capabilities"]
    assert needs <= {c for p in known.values() for c in p["capabilities"]}


def test_plot_colours_name_vocabulary_behaviours() -> None:
    specs = _core.behaviours()
    names = {b.name for b in specs}
    assert set(DRIVER_COLOURS) - {""} <= names
    # Every behaviour that drives the base (needs a drive; Init only holds it still) has
    # its own colour.
    drivers = {b.name for b in specs if "drive" in b.needs} - {"Init"}
    assert drivers <= set(DRIVER_COLOURS)


def test_campaign_causes_come_from_the_codes() -> None:
    causes = set(_core.failure_causes())
    # The codes the campaign classification names exist in the registry.
    for code in ("mistaken-doorway", "leg-timeout", "stuck", "goal-unreachable"):
        assert code in causes
    summary = {"status": "failure", "failure_event": "Servo1.landmark_lost"}
    for code in causes:
        got = X.failure_cause(dict(summary, failure_cause=code), [])
        assert got == ("mistaken-doorway" if code == "mistaken-doorway" else "door-lost")


def test_check_platform_renders_p0001_like_other_diagnostics() -> None:
    chk = CliRunner().invoke(main, ["check", str(PAPER), "--platform", "labmate"])
    assert chk.exit_code == 1
    assert "error[P0001]: Servo needs door_detector, which the labmate platform lacks" in (
        chk.output
    )
    assert "paper.tdl:" in chk.output and "^^^^^" in chk.output
    assert "= help: run this task on a platform that has it: robuter" in chk.output
    js = CliRunner().invoke(
        main, ["check", str(PAPER), "--platform", "labmate", "--format", "json"]
    )
    assert js.exit_code == 1
    diags = json.loads(js.stdout)["diagnostics"]
    p = [d for d in diags if d["code"] == "P0001"]
    assert p and all(d["severity"] == "error" for d in p)
    # The shape of every other diagnostic: labels with file, line and column.
    others = [d for d in diags if d["code"] != "P0001"]
    assert others, "paper.tdl has its W0003"
    assert set(p[0]) == set(others[0])
    label = p[0]["labels"][0]
    assert label["file"].endswith("paper.tdl") and label["line"] > 0 and label["column"] > 0
    # One finding per leaf.
    spans = [(d["labels"][0]["line"], d["labels"][0]["column"]) for d in p]
    assert len(spans) == len(set(spans))
    ok = CliRunner().invoke(main, ["check", str(PAPER), "--platform", "robuter"])
    assert ok.exit_code == 0, ok.output
    bad = CliRunner().invoke(main, ["check", str(PAPER), "--platform", "pioneer"])
    assert bad.exit_code == 2 and "Traceback" not in bad.output


class StuckGoTo(Behaviour):
    """Gives up at once, saying why with a code (or, as ``Bad``, with a string that is none)."""

    process = "GoTo"
    events = ("at_goal", "goal_in_obstacle", "platform_failure")
    cause = "stuck"

    def step(self, obs: Observation, dt: float) -> Step:
        return Step(events=["goal_in_obstacle"], note="gave up", cause=self.cause)


class BadCauseGoTo(StuckGoTo):
    cause = "gave-up"


def test_a_python_behaviour_reports_a_cause_code() -> None:
    prog = tdlkit.parse("Go := Init ; GoTo((1.0, -4.0));")
    r = run(prog, world="grasp-lab", seed=0, behaviours=[StuckGoTo], max_time=30)
    assert r.status == "failure"
    last = r.trace[-1]
    assert last["event"] == "GoTo1.goal_in_obstacle" and last["cause"] == "stuck"
    assert r.summary["failure_cause"] == "stuck"
    assert X.failure_cause(r.summary, r.trace) == "stuck"
    bad = run(prog, world="grasp-lab", seed=0, behaviours=[BadCauseGoTo], max_time=30)
    assert bad.status == "failure"
    (fault,) = bad.summary["faults"]
    assert "'gave-up', which is no failure-cause code" in fault["note"]
    assert fault["cause"] == "behaviour-fault"
