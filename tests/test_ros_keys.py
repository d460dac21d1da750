"""Key expressions, type hashes, attachments and liveliness tokens (tdlkit.ros.keys),
pinned against what the sources say: the RIHS01 hashes recomputed by rosbags' hash_rihs01,
the rmw_zenoh layouts as read in ros2/rmw_zenoh at bfc065f8c80c (liveliness_utils.cpp:
TopicInfo, Entity, qos_to_keyexpr, mangle_name) and codebot/rmw_zenoh at 950a43ada88c
(attachment_helpers.cpp: serialize_to_zbytes), and the bridge's routing of
zenoh-bridge-ros2dds (leading slash stripped, namespace prefixed)."""

from __future__ import annotations

import pytest
from rosbags.typesys import Stores, get_typestore

from tdlkit.ros import cdr, keys

STORE = get_typestore(Stores.ROS2_JAZZY)


@pytest.mark.parametrize("ros_type", sorted(cdr.MESSAGE_TYPES))
def test_type_hashes_equal_rosbags(ros_type: str) -> None:
    assert keys.type_hash(ros_type) == STORE.hash_rihs01(ros_type)


def test_every_message_type_has_a_hash() -> None:
    assert set(keys.TYPE_HASHES) == set(cdr.MESSAGE_TYPES)


@pytest.mark.parametrize(
    ("namespace", "name", "key"),
    [
        ("", "cmd_vel", "cmd_vel"),
        ("bot1", "cmd_vel", "bot1/cmd_vel"),
        ("/bot1/", "odom", "bot1/odom"),
        ("bot1", "/tf", "tf"),
        ("a/b", "sonar/front", "a/b/sonar/front"),
    ],
)
def test_bridge_keys(namespace: str, name: str, key: str) -> None:
    assert keys.bridge_key(namespace, name) == key


@pytest.mark.parametrize("bad", ["", "/", "a//b", "1abc", "cmd vel", "a/*"])
def test_bad_names_are_refused(bad: str) -> None:
    with pytest.raises(keys.KeyError_):
        keys.bridge_key("", bad)


def test_rmw_zenoh_key() -> None:
    key = keys.rmw_zenoh_key(0, "", "cmd_vel", "geometry_msgs/msg/Twist")
    assert key == (
        "0/cmd_vel/geometry_msgs::msg::dds_::Twist_/RIHS01_"
        "9c45bf16fe0983d80e3cfe750d6835843d265a9a6c46bd2e609fcddde6fb8d2a"
    )
    assert keys.rmw_zenoh_key(7, "bot1", "odom", "nav_msgs/msg/Odometry").startswith(
        "7/bot1/odom/nav_msgs::msg::dds_::Odometry_/RIHS01_"
    )
    with pytest.raises(keys.KeyError_, match=r"0\.\.232"):
        keys.rmw_zenoh_key(233, "", "odom", "nav_msgs/msg/Odometry")


def test_liveliness_tokens() -> None:
    e = keys.Entity("aa01", 0, 10, "/", "tdlkit")
    assert keys.liveliness_token(0, e, "NN") == "@ros2_lv/0/aa01/0/10/NN/%/%/tdlkit"
    token = keys.liveliness_token(0, e, "MP", "/bot1/cmd_vel", "geometry_msgs/msg/Twist")
    parts = token.split("/")
    # AdminSpace, DomainId, Zid, Nid, Id, EntityStr, Enclave, Namespace, NodeName,
    # TopicName, TopicType, TopicTypeHash, TopicQoS: 13 chunks.
    assert len(parts) == 13
    assert parts[9:12] == [
        "%bot1%cmd_vel",
        "geometry_msgs::msg::dds_::Twist_",
        keys.type_hash("geometry_msgs/msg/Twist"),
    ]
    assert parts[12] == "::,:,:,:,,"
    with pytest.raises(keys.KeyError_):
        keys.liveliness_token(0, e, "XX")


def test_attachment_layout_and_round_trip() -> None:
    a = keys.Attachment(1, 1_700_000_000_000_000_000, bytes(range(16)))
    raw = a.encode()
    assert raw[:16] == b"\x0fsequence_number"
    assert raw[16:24] == (1).to_bytes(8, "little")
    assert raw[24:41] == b"\x10source_timestamp"
    assert raw[-17:] == b"\x10" + bytes(range(16))
    assert keys.Attachment.decode(raw) == a
    for bad in (raw[:-1], raw[1:], b"", raw + b"\x00"):
        with pytest.raises(keys.KeyError_):
            keys.Attachment.decode(bad)
