"""The Zenoh transport (tdlkit.ros.transport) on 127.0.0.1 only, multicast scouting off:
one peer listens on a free port, the other connects. A message published by an
independent Zenoh session (raw bytes serialised by rosbags) arrives decoded, and what
tdlkit publishes arrives at an independent session as bytes rosbags decodes; under
rmw_zenoh's convention the attachment and the liveliness tokens are there. Every wait is
bounded."""

from __future__ import annotations

import json
import socket
import threading
import time
from collections.abc import Callable, Iterator

import numpy as np
import pytest
import zenoh
from rosbags.typesys import Stores, get_typestore

from tdlkit.ros import cdr, keys
from tdlkit.ros.description import Ros
from tdlkit.ros.transport import Received, Transport

STORE = get_typestore(Stores.ROS2_JAZZY)
TIMEOUT = 5.0


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def raw_session(connect: str) -> zenoh.Session:
    conf = zenoh.Config()
    conf.insert_json5("mode", '"peer"')
    conf.insert_json5("connect/endpoints", json.dumps([connect]))
    conf.insert_json5("scouting/multicast/enabled", "false")
    return zenoh.open(conf)


def wait_for(cond: Callable[[], bool], what: str) -> None:
    end = time.monotonic() + TIMEOUT
    while time.monotonic() < end:
        if cond():
            return
        time.sleep(0.01)
    raise AssertionError(f"timed out waiting for {what}")


@pytest.fixture(params=["bridge", "rmw_zenoh"])
def pair(request: pytest.FixtureRequest) -> Iterator[tuple[Transport, str]]:
    """A listening tdlkit transport and the locator an independent session connects to."""
    locator = f"tcp/127.0.0.1:{free_port()}"
    t = Transport(Ros((), "bot1", request.param, 3), listen=[locator])
    yield t, locator
    t.close()


def test_independent_publisher_arrives_decoded(pair: tuple[Transport, str]) -> None:
    t, locator = pair
    got: list[tuple[cdr.Odometry, Received]] = []
    lock = threading.Lock()

    def on(msg: cdr.Odometry, rx: Received) -> None:
        with lock:
            got.append((msg, rx))

    sub = t.subscribe("odom", cdr.Odometry, on)
    other = raw_session(locator)
    try:
        Odom = STORE.types["nav_msgs/msg/Odometry"]
        H, T = STORE.types["std_msgs/msg/Header"], STORE.types["builtin_interfaces/msg/Time"]
        P, PC = (
            STORE.types["geometry_msgs/msg/Pose"],
            STORE.types["geometry_msgs/msg/PoseWithCovariance"],
        )
        Pt, Q = STORE.types["geometry_msgs/msg/Point"], STORE.types["geometry_msgs/msg/Quaternion"]
        TW, TC = (
            STORE.types["geometry_msgs/msg/Twist"],
            STORE.types["geometry_msgs/msg/TwistWithCovariance"],
        )
        V = STORE.types["geometry_msgs/msg/Vector3"]
        theirs = Odom(
            header=H(stamp=T(sec=5, nanosec=7), frame_id="odom"),
            child_frame_id="base_link",
            pose=PC(
                pose=P(
                    position=Pt(x=1.5, y=-2.0, z=0.0), orientation=Q(x=0.0, y=0.0, z=0.0, w=1.0)
                ),
                covariance=np.zeros(36),
            ),
            twist=TC(
                twist=TW(linear=V(x=0.2, y=0.0, z=0.0), angular=V(x=0.0, y=0.0, z=0.1)),
                covariance=np.zeros(36),
            ),
        )
        raw = bytes(STORE.serialize_cdr(theirs, "nav_msgs/msg/Odometry"))
        pub = other.declare_publisher(sub.key)
        att = keys.Attachment(1, 42, bytes(16)).encode() if t.ros.keys == "rmw_zenoh" else None
        # Publish until one arrives (the peers' routes take a moment to establish).
        end = time.monotonic() + TIMEOUT
        while not got and time.monotonic() < end:
            pub.put(raw, attachment=att)
            time.sleep(0.02)
        pub.put(b"\x00\x01\x00\x00garbage", attachment=att)
        wait_for(lambda: sub.dropped >= 1, "the garbage sample to be dropped")
    finally:
        other.close()
    assert got, "no message arrived"
    msg, rx = got[0]
    assert msg.header == cdr.Header(cdr.Time(5, 7), "odom") and msg.child_frame_id == "base_link"
    assert (msg.pose.pose.position.x, msg.pose.pose.position.y) == (1.5, -2.0)
    assert msg.twist.twist.angular.z == 0.1
    assert rx.key == sub.key
    if t.ros.keys == "bridge":
        assert rx.key == "bot1/odom" and rx.attachment is None
    else:
        assert rx.key.startswith("3/bot1/odom/nav_msgs::msg::dds_::Odometry_/RIHS01_")
        assert rx.attachment == keys.Attachment(1, 42, bytes(16))
    assert "bytes" in sub.last_error  # the reason names where the payload broke


def test_published_twist_arrives_as_rosbags_bytes(pair: tuple[Transport, str]) -> None:
    t, locator = pair
    other = raw_session(locator)
    samples: list[zenoh.Sample] = []
    pub = t.publisher("cmd_vel", cdr.Twist)
    try:
        other.declare_subscriber(pub.key, samples.append)
        twist = cdr.Twist(cdr.Vector3(0.3, 0.0, 0.0), cdr.Vector3(0.0, 0.0, -0.5))
        end = time.monotonic() + TIMEOUT
        while not samples and time.monotonic() < end:
            pub.put(twist)
            time.sleep(0.02)
        assert samples, "no Twist arrived"
        theirs = STORE.deserialize_cdr(samples[0].payload.to_bytes(), "geometry_msgs/msg/Twist")
        assert (theirs.linear.x, theirs.angular.z) == (0.3, -0.5)
        if t.ros.keys == "rmw_zenoh":
            att = keys.Attachment.decode(samples[0].attachment.to_bytes())
            assert att.sequence_number >= 1 and len(att.source_gid) == 16
            assert abs(att.source_timestamp - time.time_ns()) < 60e9
            replies = other.liveliness().get("@ros2_lv/3/**", timeout=TIMEOUT)
            tokens = [str(r.ok.key_expr) for r in replies if r.ok is not None]
            kinds = sorted(k.split("/")[5] for k in tokens)
            assert kinds == ["MP", "NN"], tokens
            mp = next(k for k in tokens if k.split("/")[5] == "MP")
            assert mp.split("/")[2] == t.zid and mp.split("/")[9] == "%bot1%cmd_vel"
        else:
            assert samples[0].attachment is None and str(samples[0].key_expr) == "bot1/cmd_vel"
    finally:
        pub.close()
        other.close()
