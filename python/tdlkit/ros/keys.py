"""Zenoh key expressions, type hashes, attachments and liveliness tokens of ROS 2 topics.

Two conventions (``keys =`` in a robot description):

* ``bridge`` — zenoh-bridge-ros2dds routes ROS topic ``/bot1/cmd_vel`` as key
  ``bot1/cmd_vel``: the fully qualified name without its leading slash, no type; the
  payload is the CDR sample with its encapsulation header.
* ``rmw_zenoh`` — ``<domain>/<name>/<dds type>/<RIHS01 hash>`` (ros2/rmw_zenoh,
  rmw_zenoh_cpp/src/detail/liveliness_utils.cpp, ``TopicInfo::TopicInfo``, commit
  bfc065f8c80cc3bc4d1963dc44ac5a472460903a), every sample with an attachment and every
  entity announced by a liveliness token under ``@ros2_lv``.

This module owns these strings and bytes; it opens nothing. The type hashes are the
RIHS01 hashes of the ROS 2 Jazzy definitions (the values rosidl generates at build time;
tests recompute them with rosbags' ``hash_rihs01``).
"""

from __future__ import annotations

import re
import struct
from dataclasses import dataclass

TYPE_HASHES: dict[str, str] = {
    "geometry_msgs/msg/Twist": "9c45bf16fe0983d80e3cfe750d6835843d265a9a6c46bd2e609fcddde6fb8d2a",
    "nav_msgs/msg/Odometry": "3cc97dc7fb7502f8714462c526d369e35b603cfc34d946e3f2eda2766dfec6e0",
    "sensor_msgs/msg/LaserScan": "64c191398013af96509d518dac71d5164f9382553fce5c1f8cca5be7924bd828",
    "sensor_msgs/msg/Range": "b42b62562e93cbfe9d42b82fe5994dfa3d63d7d5c90a317981703f7388adff3a",
    "std_msgs/msg/Bool": "feb91e995ff9ebd09c0cb3d2aed18b11077585839fb5db80193b62d74528f6c9",
    "std_msgs/msg/String": "df668c740482bbd48fb39d76a70dfd4bd59db1288021743503259e948f6b1a18",
}
"""RIHS01 (SHA-256 of the canonical type description) of each message type, hex."""

ADMIN_SPACE = "@ros2_lv"
_NAME = re.compile(r"^[A-Za-z_~][A-Za-z0-9_]*(/[A-Za-z_][A-Za-z0-9_]*)*$")


class KeyError_(ValueError):
    """A ROS name or namespace that cannot become a key expression."""


def _check(name: str, what: str) -> str:
    stripped = name.strip("/")
    if stripped and not _NAME.match(stripped):
        raise KeyError_(
            f"{what} {name!r} is not a ROS name (letters, digits and _ between single slashes)"
        )
    return stripped


def fully_qualified(namespace: str, name: str) -> str:
    """The ROS fully qualified name of topic ``name`` in ``namespace`` (``/bot1/cmd_vel``);
    a name starting with ``/`` is absolute and ignores the namespace."""
    n = _check(name, "topic")
    if not n:
        raise KeyError_("a topic name is empty")
    if name.startswith("/"):
        return "/" + n
    ns = _check(namespace, "namespace")
    return "/" + "/".join(p for p in (ns, n) if p)


def bridge_key(namespace: str, name: str) -> str:
    """The key zenoh-bridge-ros2dds routes the topic under: its fully qualified name
    without the leading slash."""
    return fully_qualified(namespace, name)[1:]


def dds_type_name(ros_type: str) -> str:
    """``geometry_msgs/msg/Twist`` → ``geometry_msgs::msg::dds_::Twist_``, the DDS name
    rmw_zenoh puts in keys and tokens."""
    package, kind, name = ros_type.split("/")
    return f"{package}::{kind}::dds_::{name}_"


def type_hash(ros_type: str) -> str:
    """``RIHS01_<64 hex>`` of ``ros_type`` (one of :data:`TYPE_HASHES`)."""
    try:
        return "RIHS01_" + TYPE_HASHES[ros_type]
    except KeyError:
        raise KeyError_(f"no type hash for {ros_type!r}") from None


def rmw_zenoh_key(domain: int, namespace: str, name: str, ros_type: str) -> str:
    """The key rmw_zenoh publishes the topic under: ``<domain>/<fqn without the leading
    slash>/<dds type>/<RIHS01 hash>``."""
    if not 0 <= domain <= 232:
        raise KeyError_(f"ROS_DOMAIN_ID {domain} is not in 0..232")
    fqn = fully_qualified(namespace, name)[1:]
    return f"{domain}/{fqn}/{dds_type_name(ros_type)}/{type_hash(ros_type)}"


def mangle(name: str) -> str:
    """A name as one chunk of a liveliness token: every ``/`` becomes ``%`` (rmw_zenoh's
    ``mangle_name``, liveliness_utils.cpp at bfc065f)."""
    return name.replace("/", "%")


# rmw_zenoh's default QoS (reliable, volatile, keep last 10, no deadline/lifespan,
# automatic liveliness) is written as empty fields; the layout is
# ``reliability:durability:history,depth:deadline s,ns:lifespan s,ns:liveliness,s,ns``
# (qos_to_keyexpr, liveliness_utils.cpp at bfc065f).
DEFAULT_QOS = "::,:,:,:,,"


@dataclass(frozen=True)
class Entity:
    """Who announces a liveliness token: the session's Zenoh id (hex), the node's id and
    the entity's id within the session, the node's enclave, namespace and name."""

    zid: str
    node_id: int
    entity_id: int
    node_namespace: str = "/"
    node_name: str = "tdlkit"
    enclave: str = "/"


def liveliness_token(
    domain: int,
    entity: Entity,
    kind: str,
    topic: str = "",
    ros_type: str = "",
    qos: str = DEFAULT_QOS,
) -> str:
    """The liveliness key expression of a node (``kind = "NN"``), publisher (``"MP"``) or
    subscription (``"MS"``), as ``Entity::Entity`` builds it (liveliness_utils.cpp at
    bfc065f): ``@ros2_lv/<domain>/<zid>/<nid>/<id>/<kind>/<enclave>/<namespace>/<node>``
    then, for a topic entity, ``/<topic>/<dds type>/<hash>/<qos>``, each name mangled."""
    if kind not in ("NN", "MP", "MS"):
        raise KeyError_(f"entity kind {kind!r} is not NN, MP or MS")
    parts = [
        ADMIN_SPACE,
        str(domain),
        entity.zid,
        str(entity.node_id),
        str(entity.entity_id),
        kind,
        mangle(entity.enclave),
        mangle(entity.node_namespace),
        mangle(entity.node_name),
    ]
    if kind != "NN":
        parts += [mangle(topic), dds_type_name(ros_type), type_hash(ros_type), qos]
    return "/".join(parts)


GID_SIZE = 16


@dataclass(frozen=True)
class Attachment:
    """What rmw_zenoh attaches to every sample: a sequence number (from 1), the source
    time stamp (ns since the epoch) and the publisher's 16-byte gid."""

    sequence_number: int
    source_timestamp: int
    source_gid: bytes

    def encode(self) -> bytes:
        """The zenoh-ext serialisation rmw_zenoh (on Zenoh 1.x) writes in
        ``AttachmentData::serialize_to_zbytes`` (rmw_zenoh_cpp/src/detail/
        attachment_helpers.cpp, codebot/rmw_zenoh commit 950a43ada88c): each field
        preceded by its name as a string (LEB128 length, bytes), int64 little endian, and
        the gid as a 16-element uint8 sequence (LEB128 count, bytes)."""
        if len(self.source_gid) != GID_SIZE:
            raise KeyError_(f"a gid is {GID_SIZE} bytes, not {len(self.source_gid)}")
        return (
            _zstr("sequence_number")
            + struct.pack("<q", self.sequence_number)
            + _zstr("source_timestamp")
            + struct.pack("<q", self.source_timestamp)
            + _zstr("source_gid")
            + bytes([GID_SIZE])
            + self.source_gid
        )

    @classmethod
    def decode(cls, data: bytes) -> Attachment:
        """The attachment in ``data``; anything else is a :class:`KeyError_`."""
        pos = 0
        values: list[int] = []
        for name in ("sequence_number", "source_timestamp"):
            pos = _expect(data, pos, name)
            if len(data) < pos + 8:
                raise KeyError_(f"attachment ends inside {name}")
            values.append(struct.unpack_from("<q", data, pos)[0])
            pos += 8
        pos = _expect(data, pos, "source_gid")
        if data[pos : pos + 1] != bytes([GID_SIZE]) or len(data) != pos + 1 + GID_SIZE:
            raise KeyError_("attachment's source_gid is not 16 bytes")
        return cls(values[0], values[1], bytes(data[pos + 1 :]))


def _zstr(s: str) -> bytes:
    raw = s.encode()
    return bytes([len(raw)]) + raw  # every name here is shorter than 128: one LEB128 byte


def _expect(data: bytes, pos: int, name: str) -> int:
    want = _zstr(name)
    if data[pos : pos + len(want)] != want:
        raise KeyError_(f"attachment has no {name} at byte {pos}")
    return pos + len(want)
