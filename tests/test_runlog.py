"""MCAP run logs: readable by the mcap reader, Foxglove schemas, no partial files."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from mcap.reader import make_reader

from tdlkit.runlog import RunLog, read_topics


def test_log_round_trips_through_the_mcap_reader(tmp_path: Path) -> None:
    path = tmp_path / "run.mcap"
    with RunLog(path) as log:
        log.map([(0.0, 0.0, 4.0, 0.0)], goals=[(2.0, 1.0)])
        for i in range(5):
            t = 0.1 * i
            log.pose(t, 0.5 * i, 0.0, 0.0)
            log.pose(t, 0.5 * i, 0.01 * i, 0.0, odometry=True)
            log.sonar(t, [(0.5 * i, 0.0, 0.5 * i + 1.0, 0.0)])
            log.supervisor(t, i, f"GoTo1:moving {i}", ["GoTo1"], ["GoTo1.start"] if i == 0 else [])
    counts = read_topics(path)
    assert counts == {
        "/map": 1,
        "/pose/true": 5,
        "/tf": 5,
        "/pose/odometry": 5,
        "/sonar": 5,
        "/supervisor": 5,
    }
    with open(path, "rb") as f:
        messages = list(make_reader(f).iter_messages(topics=["/pose/true", "/supervisor"]))
    schemas = {channel.topic: schema.name for schema, channel, _ in messages}
    assert schemas == {"/pose/true": "foxglove.PoseInFrame", "/supervisor": "tdlkit.Supervisor"}
    last_pose = json.loads(
        next(m.data for _, c, m in reversed(messages) if c.topic == "/pose/true")
    )
    assert last_pose["pose"]["position"]["x"] == pytest.approx(2.0)
    assert messages[-1][2].log_time == 400_000_000


def test_a_failed_run_leaves_no_file(tmp_path: Path) -> None:
    path = tmp_path / "run.mcap"
    with pytest.raises(RuntimeError), RunLog(path) as log:
        log.pose(0.0, 0.0, 0.0, 0.0)
        raise RuntimeError("behaviour crashed")
    assert list(tmp_path.iterdir()) == []
