"""The CDR codec (tdlkit.ros.cdr) against an independent serialiser, rosbags (pure Python,
its own CDR implementation of the ROS 2 Jazzy message definitions): for every message
type, the bytes tdlkit writes equal the bytes rosbags writes for the same values, and
tdlkit decodes rosbags' bytes back to those values. Hypothesis draws the values. Hostile
bytes (mutated real payloads, random bytes) decode to a message or raise CdrError, never
anything else.
"""

from __future__ import annotations

import dataclasses
import os
import struct
from typing import Any

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from rosbags.typesys import Stores, get_typestore

from tdlkit.ros import cdr

STORE = get_typestore(Stores.ROS2_JAZZY)
EXAMPLES = int(os.environ.get("TDLKIT_FUZZ_EXAMPLES", "60"))
SETTINGS = settings(
    max_examples=EXAMPLES, deadline=None, suppress_health_check=[HealthCheck.too_slow]
)

f64 = st.floats(allow_nan=False, width=64)
f32 = st.floats(allow_nan=False, width=32)
text = st.text(max_size=12)
time = st.builds(cdr.Time, st.integers(-(2**31), 2**31 - 1), st.integers(0, 2**32 - 1))
header = st.builds(cdr.Header, time, text)
vec = st.builds(cdr.Vector3, f64, f64, f64)
twist = st.builds(cdr.Twist, vec, vec)
cov = st.lists(f64, min_size=36, max_size=36).map(tuple)
pose = st.builds(
    cdr.Pose, st.builds(cdr.Point, f64, f64, f64), st.builds(cdr.Quaternion, f64, f64, f64, f64)
)
odometry = st.builds(
    cdr.Odometry,
    header,
    text,
    st.builds(cdr.PoseWithCovariance, pose, cov),
    st.builds(cdr.TwistWithCovariance, twist, cov),
)
floats32 = st.lists(f32, max_size=20).map(tuple)
scan = st.builds(cdr.LaserScan, header, f32, f32, f32, f32, f32, f32, f32, floats32, floats32)
rng = st.builds(cdr.Range, header, st.integers(0, 255), f32, f32, f32, f32, f32)
MESSAGES: dict[type, st.SearchStrategy[Any]] = {
    cdr.Twist: twist,
    cdr.Odometry: odometry,
    cdr.LaserScan: scan,
    cdr.Range: rng,
    cdr.Bool: st.builds(cdr.Bool, st.booleans()),
    cdr.String: st.builds(cdr.String, st.text(max_size=40)),
}


def to_rosbags(msg: Any) -> Any:
    """The same message as a rosbags object (float sequences as numpy arrays, as rosbags
    wants them)."""
    cls = STORE.types[msg.ROS_TYPE]
    values = {}
    for f in dataclasses.fields(msg):
        v = getattr(msg, f.name)
        if dataclasses.is_dataclass(v):
            v = to_rosbags(v)
        elif isinstance(v, tuple):
            v = np.array(v, dtype=np.float64 if len(v) == 36 else np.float32)
        values[f.name] = v
    return cls(**values)


def same(ours: Any, theirs: Any) -> bool:
    """Whether a tdlkit message and a rosbags message hold the same values (float32
    fields compared after rounding ours to float32, as the wire does)."""
    for f in dataclasses.fields(ours):
        a, b = getattr(ours, f.name), getattr(theirs, f.name)
        if dataclasses.is_dataclass(a):
            if not same(a, b):
                return False
        elif isinstance(a, tuple):
            if list(a) != [float(x) for x in b]:
                return False
        elif isinstance(a, float):
            if a != float(b) and struct.unpack("<f", struct.pack("<f", a))[0] != float(b):
                return False
        elif a != b:
            return False
    return True


def test_every_top_level_type_is_covered() -> None:
    assert set(MESSAGES) == set(cdr.MESSAGE_TYPES.values())


@pytest.mark.parametrize("cls", list(MESSAGES), ids=lambda c: c.__name__)
def test_golden_bytes_equal_rosbags(cls: type) -> None:
    @SETTINGS
    @given(MESSAGES[cls])
    def check(msg: Any) -> None:
        theirs = bytes(STORE.serialize_cdr(to_rosbags(msg), msg.ROS_TYPE))
        assert cdr.encode(msg) == theirs
        back = cdr.decode(cls, theirs)
        assert same(back, STORE.deserialize_cdr(theirs, msg.ROS_TYPE))
        assert cdr.decode(cls, cdr.encode(back)) == back

    check()


def test_known_sizes_and_header() -> None:
    # A Twist is 4 header bytes + 6 float64; a Bool 4 + 1; an empty String 4 + 4 + 1 (NUL).
    assert len(cdr.encode(cdr.Twist())) == 52
    assert cdr.encode(cdr.Bool(True)) == b"\x00\x01\x00\x00\x01"
    assert cdr.encode(cdr.String("")) == b"\x00\x01\x00\x00\x01\x00\x00\x00\x00"
    # The Header's frame_id makes the Odometry pose start on an 8-byte boundary after it.
    odom = cdr.encode(cdr.Odometry(cdr.Header(frame_id="odom"), "base_link"))
    assert odom == bytes(
        STORE.serialize_cdr(
            to_rosbags(cdr.Odometry(cdr.Header(frame_id="odom"), "base_link")),
            "nav_msgs/msg/Odometry",
        )
    )


def test_quaternion_yaw_round_trip() -> None:
    for yaw in (-3.0, -1.0, 0.0, 0.5, 3.1):
        assert abs(cdr.Quaternion.from_yaw(yaw).yaw() - yaw) < 1e-12


@pytest.mark.parametrize(
    ("cls", "data", "reason"),
    [
        (cdr.Twist, b"", "shorter"),
        (cdr.Twist, b"\x00\x00\x00\x00" + bytes(48), "little endian"),
        (cdr.Twist, b"\x00\x01\x00\x00" + bytes(10), "needs 8 bytes"),
        (cdr.Bool, b"\x00\x01\x00\x00\x02", "neither 0 nor 1"),
        (cdr.String, b"\x00\x01\x00\x00\x00\x00\x00\x00", "length 0"),
        (cdr.String, b"\x00\x01\x00\x00\xff\xff\xff\xff", "needs 4294967295"),
        (cdr.String, b"\x00\x01\x00\x00\x02\x00\x00\x00\xff\x00", "not UTF-8"),
        (cdr.String, b"\x00\x01\x00\x00\x01\x00\x00\x00x", "NUL"),
        (cdr.Bool, b"\x00\x01\x00\x00\x01" + bytes(7), "left after"),
        (int, b"\x00\x01\x00\x00", "no CDR schema"),
    ],
)
def test_hostile_bytes_are_typed_errors(cls: type, data: bytes, reason: str) -> None:
    with pytest.raises(cdr.CdrError, match=reason):
        cdr.decode(cls, data)


def test_encoding_a_value_out_of_range_is_a_typed_error() -> None:
    with pytest.raises(cdr.CdrError, match="out of range"):
        cdr.encode(cdr.Header(cdr.Time(0, -1)))
    with pytest.raises(cdr.CdrError, match="36"):
        cdr.encode(cdr.PoseWithCovariance(covariance=(0.0,)))


SAMPLES = [
    cdr.encode(cdr.Odometry(cdr.Header(cdr.Time(3, 4), "odom"), "base_link")),
    cdr.encode(cdr.LaserScan(cdr.Header(frame_id="laser"), ranges=(1.0, 2.0), intensities=(3.0,))),
    cdr.encode(cdr.Range(cdr.Header(frame_id="sonar_0"), 0, 0.4, 0.15, 5.0, 1.2)),
    cdr.encode(cdr.String('{"state": 3}')),
]


@st.composite
def hostile(draw: st.DrawFn) -> bytes:
    data = bytearray(draw(st.sampled_from(SAMPLES)))
    for _ in range(draw(st.integers(1, 4))):
        kind = draw(st.sampled_from(["cut", "flip", "insert", "truncate", "length"]))
        i = draw(st.integers(0, max(len(data) - 1, 0)))
        if kind == "cut":
            del data[i : i + draw(st.integers(1, 8))]
        elif kind == "flip" and data:
            data[i] ^= draw(st.integers(1, 255))
        elif kind == "insert":
            data[i:i] = draw(st.binary(min_size=1, max_size=8))
        elif kind == "truncate":
            del data[i:]
        elif kind == "length" and len(data) >= i + 4:
            data[i : i + 4] = struct.pack("<I", draw(st.sampled_from([0, 1, 2**31, 2**32 - 1])))
    return bytes(data)


@SETTINGS
@given(hostile() | st.binary(max_size=64), st.sampled_from(list(MESSAGES)))
def test_fuzzed_bytes_decode_or_raise_cdr_error(data: bytes, cls: type) -> None:
    try:
        msg = cdr.decode(cls, data)
    except cdr.CdrError:
        return
    assert isinstance(msg, cls)
