"""The compiled task shipped without its source: ``tdl compile --format ir`` writes it,
``tdl run TASK.json`` runs it in a directory where the source is not, with the trace the
source gives; a damaged task file is a clear error naming the file, never a traceback."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest
from click.testing import CliRunner, Result
from hypothesis import given

from tdlkit import _core
from tdlkit.cli import main
from tdlkit.errors import RunError
from tdlkit.run import load_compiled_task
from test_fuzz_readers import FUZZ, mutated

ROOT = Path(__file__).resolve().parent.parent


def tdl(*args: str) -> Result:
    return CliRunner().invoke(main, list(args), catch_exceptions=False)


@pytest.mark.parametrize(
    ("file", "task", "world", "platform", "run_flags"),
    [
        ("examples/paper.tdl", "Agent", "grasp-lab", "labmate", []),
        # Beyond the state limit the automatic choice is the hybrid form: it ships too.
        ("bench/network.tdl", "Quick", "grasp-lab", "labmate", ["--hybrid"]),
    ],
)
def test_a_compiled_task_runs_without_its_source(
    tmp_path: Path,
    monkeypatch: pytest.MonkeyPatch,
    file: str,
    task: str,
    world: str,
    platform: str,
    run_flags: list[str],
) -> None:
    ir = tmp_path / "build" / "task.json"
    ir.parent.mkdir()
    r = tdl("compile", str(ROOT / file), "--task", task, "--format", "ir", "-o", str(ir))
    assert r.exit_code == 0, r.output
    doc = json.loads(ir.read_text())
    assert doc["format"] == "tdlkit-compiled-task" and doc["task"] == task
    # The robot's side: only the task file, in a directory of its own.
    robot = tmp_path / "robot"
    robot.mkdir()
    shutil.copy(ir, robot / "task.json")
    monkeypatch.chdir(robot)
    common = ["--world", world, "--platform", platform, "--seed", "5", "--no-figure"]
    shipped = tdl("run", "task.json", *common, "--out", "shipped", "--exit-zero")
    assert shipped.exit_code == 0, shipped.output
    monkeypatch.chdir(tmp_path)
    here = tdl(
        "run", str(ROOT / file), "--task", task, *common, *run_flags, "--out", "src", "--exit-zero"
    )
    assert here.exit_code == 0, here.output
    a = (robot / "shipped" / "trace.jsonl").read_text()
    b = (tmp_path / "src" / "trace.jsonl").read_text()
    assert len(a.splitlines()) > 5
    assert a == b
    summary = json.loads((robot / "shipped" / "summary.json").read_text())
    assert summary["provenance"]["task"] == task
    assert list(summary["provenance"]["files"]) == ["task.json"]


def test_a_damaged_task_file_is_a_clear_error(tmp_path: Path) -> None:
    ir = tmp_path / "t.json"
    assert tdl("compile", str(ROOT / "examples/paper.tdl"), "--task", "Agent", "--format", "ir",
               "-o", str(ir)).exit_code == 0  # fmt: skip
    doc = json.loads(ir.read_text())
    doc["instances"][0]["events"][0] = 10**6
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps(doc))
    r = CliRunner().invoke(main, ["run", str(bad), "--world", "grasp-lab"])
    assert r.exit_code == 1
    assert "bad.json" in r.output and "instances[0].events[0]" in r.output
    assert "Traceback" not in r.output
    with pytest.raises(RunError, match="is `Agent`, not `Other`"):
        from tdlkit.run import run

        run(ir, "Other", world="grasp-lab")


IR_TEXT = _core.CompiledTask.compile(
    __import__("tdlkit").load(ROOT / "examples" / "paper.tdl")._inner, "Agent"
).to_json()


@FUZZ
@given(text=mutated(IR_TEXT))
def test_compiled_task_files(tmp_path_factory: pytest.TempPathFactory, text: str) -> None:
    p = tmp_path_factory.mktemp("ir") / "fuzz.json"
    p.write_bytes(text.encode("utf-8", "surrogatepass"))
    try:
        load_compiled_task(p)
    except RunError as e:
        assert "fuzz.json" in str(e), str(e)
