"""CDR (XCDR1, little endian) encoding and decoding of the ROS 2 messages a mobile robot
exchanges: geometry_msgs/msg/Twist, nav_msgs/msg/Odometry, sensor_msgs/msg/LaserScan,
sensor_msgs/msg/Range, std_msgs/msg/Bool and std_msgs/msg/String (with their builtin parts).

This module owns the byte layout, nothing else. Invariants:

* Every payload starts with the 4-byte encapsulation header ``00 01 00 00`` (CDR_LE);
  alignment of a primitive of size n is to a multiple of n counted from the end of that
  header (OMG CDR 1.x, 15.3.1.1; ROS 2 messages are "final" types, so XCDR1 adds nothing).
* Strings are a uint32 length that counts the terminating NUL, the UTF-8 bytes, the NUL;
  sequences a uint32 count then the elements; fixed arrays only the elements.
* ``decode`` of any byte string either returns a message or raises :class:`CdrError`
  (never IndexError, struct.error, UnicodeDecodeError, MemoryError): every length is
  checked against the bytes left before anything is allocated.

The message classes mirror the ROS 2 Jazzy definitions field for field (sensor_msgs/Range
has ``variance`` since Jazzy). The schema is data (``_SCHEMA``), walked by one encoder and
one decoder, so a new type is a dataclass and a schema line.
"""

from __future__ import annotations

import math
import struct
from dataclasses import dataclass, field, fields
from typing import Any, ClassVar, TypeVar

HEADER = b"\x00\x01\x00\x00"
"""The encapsulation header of CDR little endian (representation id 0x0001, options 0)."""


class CdrError(ValueError):
    """Bytes that are not a CDR message of the type asked for (the reason says where)."""


@dataclass(frozen=True)
class Time:
    """builtin_interfaces/msg/Time."""

    sec: int = 0
    nanosec: int = 0
    ROS_TYPE: ClassVar[str] = "builtin_interfaces/msg/Time"

    @classmethod
    def from_seconds(cls, t: float) -> Time:
        sec = math.floor(t)
        return cls(sec, min(round((t - sec) * 1e9), 999_999_999))

    def seconds(self) -> float:
        return self.sec + self.nanosec * 1e-9


@dataclass(frozen=True)
class Header:
    """std_msgs/msg/Header."""

    stamp: Time = field(default_factory=Time)
    frame_id: str = ""
    ROS_TYPE: ClassVar[str] = "std_msgs/msg/Header"


@dataclass(frozen=True)
class Vector3:
    """geometry_msgs/msg/Vector3."""

    x: float = 0.0
    y: float = 0.0
    z: float = 0.0
    ROS_TYPE: ClassVar[str] = "geometry_msgs/msg/Vector3"


@dataclass(frozen=True)
class Point:
    """geometry_msgs/msg/Point."""

    x: float = 0.0
    y: float = 0.0
    z: float = 0.0
    ROS_TYPE: ClassVar[str] = "geometry_msgs/msg/Point"


@dataclass(frozen=True)
class Quaternion:
    """geometry_msgs/msg/Quaternion (the identity by default, as ROS defines it)."""

    x: float = 0.0
    y: float = 0.0
    z: float = 0.0
    w: float = 1.0
    ROS_TYPE: ClassVar[str] = "geometry_msgs/msg/Quaternion"

    @classmethod
    def from_yaw(cls, yaw: float) -> Quaternion:
        return cls(0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2))

    def yaw(self) -> float:
        return math.atan2(2 * (self.w * self.z + self.x * self.y), 1 - 2 * (self.y**2 + self.z**2))


@dataclass(frozen=True)
class Pose:
    """geometry_msgs/msg/Pose."""

    position: Point = field(default_factory=Point)
    orientation: Quaternion = field(default_factory=Quaternion)
    ROS_TYPE: ClassVar[str] = "geometry_msgs/msg/Pose"


@dataclass(frozen=True)
class PoseWithCovariance:
    """geometry_msgs/msg/PoseWithCovariance (covariance: 36 float64, row major)."""

    pose: Pose = field(default_factory=Pose)
    covariance: tuple[float, ...] = (0.0,) * 36
    ROS_TYPE: ClassVar[str] = "geometry_msgs/msg/PoseWithCovariance"


@dataclass(frozen=True)
class Twist:
    """geometry_msgs/msg/Twist: the velocity command (linear.x m/s, angular.z rad/s)."""

    linear: Vector3 = field(default_factory=Vector3)
    angular: Vector3 = field(default_factory=Vector3)
    ROS_TYPE: ClassVar[str] = "geometry_msgs/msg/Twist"


@dataclass(frozen=True)
class TwistWithCovariance:
    """geometry_msgs/msg/TwistWithCovariance."""

    twist: Twist = field(default_factory=Twist)
    covariance: tuple[float, ...] = (0.0,) * 36
    ROS_TYPE: ClassVar[str] = "geometry_msgs/msg/TwistWithCovariance"


@dataclass(frozen=True)
class Odometry:
    """nav_msgs/msg/Odometry: the odometry pose (in ``header.frame_id``) and velocity."""

    header: Header = field(default_factory=Header)
    child_frame_id: str = ""
    pose: PoseWithCovariance = field(default_factory=PoseWithCovariance)
    twist: TwistWithCovariance = field(default_factory=TwistWithCovariance)
    ROS_TYPE: ClassVar[str] = "nav_msgs/msg/Odometry"


@dataclass(frozen=True)
class LaserScan:
    """sensor_msgs/msg/LaserScan (ranges > range_max or +inf: no echo)."""

    header: Header = field(default_factory=Header)
    angle_min: float = 0.0
    angle_max: float = 0.0
    angle_increment: float = 0.0
    time_increment: float = 0.0
    scan_time: float = 0.0
    range_min: float = 0.0
    range_max: float = 0.0
    ranges: tuple[float, ...] = ()
    intensities: tuple[float, ...] = ()
    ROS_TYPE: ClassVar[str] = "sensor_msgs/msg/LaserScan"


@dataclass(frozen=True)
class Range:
    """sensor_msgs/msg/Range: one sonar or infrared reading (radiation_type 0: ultrasound)."""

    header: Header = field(default_factory=Header)
    radiation_type: int = 0
    field_of_view: float = 0.0
    min_range: float = 0.0
    max_range: float = 0.0
    range: float = 0.0
    variance: float = 0.0
    ROS_TYPE: ClassVar[str] = "sensor_msgs/msg/Range"
    ULTRASOUND: ClassVar[int] = 0
    INFRARED: ClassVar[int] = 1


@dataclass(frozen=True)
class Bool:
    """std_msgs/msg/Bool."""

    data: bool = False
    ROS_TYPE: ClassVar[str] = "std_msgs/msg/Bool"


@dataclass(frozen=True)
class String:
    """std_msgs/msg/String."""

    data: str = ""
    ROS_TYPE: ClassVar[str] = "std_msgs/msg/String"


# A field kind: a primitive's struct code ("?", "B", "i", "I", "f", "d"), "string",
# ("seq", code), ("array", code, n), or a message class.
_Kind = Any
_PRIM_SIZE = {"?": 1, "B": 1, "i": 4, "I": 4, "f": 4, "d": 8}
_SCHEMA: dict[type, tuple[_Kind, ...]] = {
    Time: ("i", "I"),
    Header: (Time, "string"),
    Vector3: ("d", "d", "d"),
    Point: ("d", "d", "d"),
    Quaternion: ("d", "d", "d", "d"),
    Pose: (Point, Quaternion),
    PoseWithCovariance: (Pose, ("array", "d", 36)),
    Twist: (Vector3, Vector3),
    TwistWithCovariance: (Twist, ("array", "d", 36)),
    Odometry: (Header, "string", PoseWithCovariance, TwistWithCovariance),
    LaserScan: (Header, "f", "f", "f", "f", "f", "f", "f", ("seq", "f"), ("seq", "f")),
    Range: (Header, "B", "f", "f", "f", "f", "f"),
    Bool: ("?",),
    String: ("string",),
}

MESSAGE_TYPES: dict[str, type] = {
    c.ROS_TYPE: c for c in (Twist, Odometry, LaserScan, Range, Bool, String)
}
"""The top-level message types, by ROS name."""

M = TypeVar("M")

# Each class's fields as (kind, attribute name), computed once: dataclasses.fields() on
# every message was most of a decode's time.
_PLAN: dict[type, tuple[tuple[_Kind, str], ...]] = {
    cls: tuple(zip(kinds, (f.name for f in fields(cls)), strict=True))
    for cls, kinds in _SCHEMA.items()
}


def encode(msg: object) -> bytes:
    """The CDR bytes (with the encapsulation header) of ``msg``. A value out of its field's
    range (a negative uint32, a float for an int field) is a :class:`CdrError`."""
    out = bytearray(HEADER)
    try:
        _write(out, type(msg), msg)
    except (struct.error, TypeError, UnicodeEncodeError, KeyError) as exc:
        raise CdrError(f"cannot encode {type(msg).__name__}: {exc}") from None
    return bytes(out)


def decode(cls: type[M], data: bytes | bytearray | memoryview) -> M:
    """The message of type ``cls`` in ``data`` (CDR little endian with its header).

    Up to 3 trailing bytes are allowed (DDS pads a sample to a multiple of 4); anything
    else that is not exactly one message raises :class:`CdrError`."""
    if cls not in _SCHEMA:
        raise CdrError(f"no CDR schema for {getattr(cls, '__name__', cls)!r}")
    buf = bytes(data)
    if len(buf) < 4:
        raise CdrError(f"{len(buf)} bytes: shorter than the 4-byte encapsulation header")
    if buf[0:2] != HEADER[0:2]:
        raise CdrError(f"encapsulation {buf[0:2].hex()} is not CDR little endian (0001)")
    reader = _Reader(buf)
    msg = reader.read(cls)
    left = len(buf) - reader.pos
    if left > 3:
        raise CdrError(f"{left} bytes left after the {cls.__name__} message")
    return msg  # type: ignore[no-any-return]


def _pad(out: bytearray, size: int) -> None:
    out.extend(b"\x00" * (-(len(out) - 4) % size))


def _write(out: bytearray, cls: type, msg: object) -> None:
    if not isinstance(msg, cls):
        raise TypeError(f"expected {cls.__name__}, got {type(msg).__name__}")
    for kind, name in _PLAN[cls]:
        _write_value(out, kind, getattr(msg, name))


def _write_value(out: bytearray, kind: _Kind, value: Any) -> None:
    if isinstance(kind, type):
        _write(out, kind, value)
    elif kind == "string":
        raw = value.encode("utf-8") + b"\x00" if isinstance(value, str) else None
        if raw is None:
            raise TypeError(f"expected str, got {type(value).__name__}")
        _pad(out, 4)
        out += struct.pack("<I", len(raw)) + raw
    elif isinstance(kind, tuple):
        code = kind[1]
        items = tuple(value)
        if kind[0] == "array" and len(items) != kind[2]:
            raise TypeError(f"expected {kind[2]} elements, got {len(items)}")
        if kind[0] == "seq":
            _pad(out, 4)
            out += struct.pack("<I", len(items))
        if items:
            _pad(out, _PRIM_SIZE[code])
            out += struct.pack(f"<{len(items)}{code}", *items)
    else:
        if kind == "?" and not isinstance(value, bool):
            raise TypeError(f"expected bool, got {type(value).__name__}")
        if kind in "BiI" and (isinstance(value, bool) or not isinstance(value, int)):
            raise TypeError(f"expected int, got {type(value).__name__}")
        _pad(out, _PRIM_SIZE[kind])
        out += struct.pack("<" + kind, value)


class _Reader:
    """A cursor over one payload; every read checks the bytes left first."""

    def __init__(self, buf: bytes) -> None:
        self.buf = buf
        self.pos = 4

    def _align(self, size: int) -> None:
        self.pos += -(self.pos - 4) % size

    def _take(self, n: int, cls: type, name: str, part: str = "") -> int:
        if n > len(self.buf) - self.pos:
            left = max(len(self.buf) - self.pos, 0)
            what = f"{cls.__name__}.{name}{part}"
            raise CdrError(f"{what} at byte {self.pos} needs {n} bytes, {left} left")
        start = self.pos
        self.pos += n
        return start

    def read(self, cls: type) -> Any:
        return cls(*[self._value(kind, cls, name) for kind, name in _PLAN[cls]])

    def _count(self, cls: type, name: str) -> int:
        self._align(4)
        start = self._take(4, cls, name, " length")
        n: int = struct.unpack_from("<I", self.buf, start)[0]
        return n

    def _value(self, kind: _Kind, cls: type, name: str) -> Any:
        if isinstance(kind, type):
            return self.read(kind)
        if kind == "string":
            n = self._count(cls, name)
            if n == 0:
                raise CdrError(f"{cls.__name__}.{name}: string length 0 (it counts the NUL)")
            start = self._take(n, cls, name)
            raw = self.buf[start : start + n]
            if raw[-1] != 0:
                raise CdrError(f"{cls.__name__}.{name}: string at {start} does not end with NUL")
            try:
                return raw[:-1].decode("utf-8")
            except UnicodeDecodeError as exc:
                raise CdrError(f"{cls.__name__}.{name}: not UTF-8 ({exc.reason})") from None
        if isinstance(kind, tuple):
            code = kind[1]
            n = kind[2] if kind[0] == "array" else self._count(cls, name)
            if n == 0:
                return ()
            self._align(_PRIM_SIZE[code])
            start = self._take(n * _PRIM_SIZE[code], cls, name)
            return struct.unpack_from(f"<{n}{code}", self.buf, start)
        self._align(_PRIM_SIZE[kind])
        start = self._take(_PRIM_SIZE[kind], cls, name)
        if kind == "?":
            byte = self.buf[start]
            if byte > 1:
                raise CdrError(f"{cls.__name__}.{name}: bool {byte} at {start} is neither 0 nor 1")
            return byte == 1
        return struct.unpack_from("<" + kind, self.buf, start)[0]
