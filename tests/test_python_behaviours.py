"""Python behaviours see what the built-in ones see: door sightings (Servo), landmark
sightings (Localize, LookFor, Locate, Track), and can reset the odometry (Localize). Real
runs in the shipped worlds; each behaviour turns in place until its sensor reports."""

from __future__ import annotations

import math
from typing import ClassVar

import tdlkit
from tdlkit.behaviour import Behaviour, DoorSighting, LandmarkSighting, Observation, Step
from tdlkit.run import run

RESET = (0.5, -5.0, 1.2)


class TurnAndLocalize(Behaviour):
    process = "Localize"
    events = ("robot_re_initialized", "unable_to_localize")
    seen: ClassVar[list[LandmarkSighting]] = []

    def step(self, obs: Observation, dt: float) -> Step:
        if obs.landmarks:
            TurnAndLocalize.seen = list(obs.landmarks)
            return Step(events=["robot_re_initialized"], command=(0.0, 0.0), odometry_reset=RESET)
        return Step(command=(0.0, 0.6))


def test_a_python_localize_sees_landmarks_and_resets_the_odometry() -> None:
    r = run(
        tdlkit.parse("T := Init ; Localize;"),
        world="grasp-lab",
        platform="labmate",
        seed=1,
        behaviours=[TurnAndLocalize],
        max_time=40,
    )
    assert r.status == "success", r.trace
    assert r.trace[-1]["event"] == "Localize1.robot_re_initialized"
    seen = TurnAndLocalize.seen
    assert seen and all(isinstance(s, LandmarkSighting) for s in seen)
    assert all(s.name.startswith("G") and s.range > 0 for s in seen)
    # The reset took: the odometry jumped to the corrected pose (the robot stands still).
    x, y, th = r.samples[-1]["odom"]
    assert math.hypot(x - RESET[0], y - RESET[1]) < 0.05 and abs(th - RESET[2]) < 0.05


class TurnToDoor(Behaviour):
    process = "Servo"
    events = ("door_completed", "landmark_lost")
    seen: ClassVar[list[DoorSighting]] = []

    def step(self, obs: Observation, dt: float) -> Step:
        if obs.doors:
            TurnToDoor.seen = list(obs.doors)
            best = max(obs.doors, key=lambda d: d.appearance)
            return Step(events=["door_completed"], note=f"appearance {best.appearance:.2f}")
        if obs.time > 60:
            return Step(events=["landmark_lost"], cause="door-not-seen")
        return Step(command=(0.0, 0.5))


def test_a_python_servo_sees_doors_with_their_appearance() -> None:
    r = run(
        tdlkit.parse("T := Init ; GoTo((6.6, 4.8)) ; Servo;"),
        world="aalborg-d1",
        platform="robuter",
        seed=2,
        behaviours=[TurnToDoor],
        max_time=80,
    )
    assert r.status == "success", r.trace
    seen = TurnToDoor.seen
    assert seen and all(isinstance(d, DoorSighting) for d in seen)
    assert all(d.range > 0 and d.width > 0 for d in seen)
    assert r.trace[-1]["note"].startswith("appearance ")
