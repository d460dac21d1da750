"""Hardware profiles in campaigns: the shipped `hw1996` profile, preset and --profile
selection, clear errors for bad profiles, and the cause table's root causes."""

from __future__ import annotations

import csv
from pathlib import Path

import pytest
from click.testing import CliRunner

from tdlkit import _core
from tdlkit import experiment as X
from tdlkit import series as S
from tdlkit.cli import main

ROOT = Path(__file__).resolve().parent.parent


def test_the_shipped_profile_is_package_data_and_valid() -> None:
    f = S.PROFILES_DIR / "hw1996.toml"
    assert f.is_file()
    assert _core.check_profile(str(f)) == "hw1996"
    for name in ("series1", "series2", "series3"):
        s = X.load_series(name)
        for preset in s.presets:
            assert Path(s.preset(preset).profile) == f.resolve(), (name, preset)
    # Series without a profile keep the platforms' own values.
    assert X.load_series("explore").preset("paper").profile == ""


def test_a_bad_profile_names_its_file_line_and_column(tmp_path: Path) -> None:
    bad = tmp_path / "bad.toml"
    bad.write_text('[profile]\nname = "b"\n[sonar]\ncone_deg = 400\n')
    with pytest.raises(X.ExperimentError) as e:
        X.profile_path(str(bad), tmp_path, "s.toml", "presets.paper.profile")
    assert "bad.toml:4:1: sonar.cone_deg" in str(e.value)
    with pytest.raises(X.ExperimentError, match="shipped: hw1996"):
        X.profile_path("hw2525", tmp_path, "s.toml", "presets.paper.profile")
    res = CliRunner().invoke(
        main,
        ["experiment", "series1", "--runs", "1", "--profile", str(bad), "--out", str(tmp_path)],
    )
    assert res.exit_code == 1 and "Traceback" not in res.output
    assert "sonar.cone_deg" in res.output


def _rows(path: Path) -> list[dict[str, str]]:
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def test_the_profile_changes_the_runs_and_the_same_seed_repeats_them(tmp_path: Path) -> None:
    s = X.load_series("series1")
    plain = tmp_path / "plain.toml"
    plain.write_text('[profile]\nname = "plain"\n')  # changes nothing
    out = {}
    for name, profile in [("hw", None), ("hw-again", None), ("plain", str(plain))]:
        X.run_campaign(
            [s],
            runs=3,
            seed=11,
            out=tmp_path / name,
            platforms=["robuter"],
            workers=1,
            plots=False,
            profile=profile,
        )
        out[name] = [
            (r["status"], r["sim_time"], r["final_odometry_error"])
            for r in _rows(tmp_path / name / "results.csv")
        ]
    assert out["hw"] == out["hw-again"]
    assert out["hw"] != out["plain"]


def test_a_leg_timeout_after_a_failed_servo_is_a_mistaken_doorway() -> None:
    trace: list[dict[str, object]] = [
        {"event": "Servo1[1].start", "t": 20.0},
        {
            "event": "Servo1[1].landmark_lost",
            "t": 33.0,
            "note": "not passable: a surface",
            "cause": "mistaken-doorway",
        },
        {
            "event": "Plan1.not_accessible",
            "t": 301.0,
            "note": "leg 1 not done in time",
            "cause": "leg-timeout",
        },
    ]
    summary = {
        "status": "failure",
        "failure_event": "Plan1.not_accessible",
        "failure_cause": "leg-timeout",
    }
    assert X.failure_cause(summary, trace) == "mistaken-doorway"
    trace[1]["cause"] = "door-not-seen"
    assert X.failure_cause(summary, trace) == "door-lost"
    # Without a Servo failure the timeout is the cause.
    assert X.failure_cause(summary, trace[2:]) == "leg-timeout"
    # The codes decide, not the notes: a reworded note changes nothing.
    trace[1]["note"] = "not passable"
    assert X.failure_cause(summary, trace) == "door-lost"
    other = dict(summary, failure_cause="goal-unreachable")
    assert X.failure_cause(other, trace[2:]) == "no-path"
    stuck = {"status": "failure", "failure_event": "GoTo1.goal_in_obstacle"}
    assert X.failure_cause(dict(stuck, failure_cause="stuck"), []) == "stuck"
    assert X.failure_cause(dict(stuck, failure_cause="goal-in-obstacle"), []) == "goal-in-obstacle"
