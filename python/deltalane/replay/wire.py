"""Decoders for the standard messages of an episode log, without generated code.

``foxglove.PointCloud`` and ``foxglove.Log`` are protobuf; the scalar series are ROS 2
``std_msgs/msg/Float64MultiArray`` and the metadata ``deltalane_msgs/msg/EpisodeMeta`` in CDR (the
schema is in the file; ``src/mcap_log/cdr.rs`` writes it). Only the fields the episode log uses are
read. Any MCAP tool decodes the same messages with its standard protobuf and ROS 2 decoders.
"""

from __future__ import annotations

import json
import math
import struct
from collections.abc import Iterator
from dataclasses import dataclass

import numpy as np

# foxglove.PackedElementField.NumericType → numpy dtype.
_NUMERIC = {1: "u1", 2: "i1", 3: "<u2", 4: "<i2", 5: "<u4", 6: "<i4", 7: "<f4", 8: "<f8"}

#: foxglove.Log.Level → name.
LOG_LEVELS = {0: "UNKNOWN", 1: "DEBUG", 2: "INFO", 3: "WARN", 4: "ERROR", 5: "FATAL"}


class DecodeError(ValueError):
    """A message that is not what its schema says."""


def _varint(buf: bytes, i: int) -> tuple[int, int]:
    value, shift = 0, 0
    while True:
        if i >= len(buf):
            raise DecodeError("truncated varint")
        b = buf[i]
        i += 1
        value |= (b & 0x7F) << shift
        if b < 0x80:
            return value, i
        shift += 7


def protobuf_fields(buf: bytes) -> Iterator[tuple[int, int | bytes]]:
    """``(field number, value)`` of every field: ints for varint and fixed, bytes for the rest."""
    i = 0
    while i < len(buf):
        key, i = _varint(buf, i)
        number, wire = key >> 3, key & 7
        if wire == 0:
            value, i = _varint(buf, i)
        elif wire == 1:
            value, i = struct.unpack_from("<Q", buf, i)[0], i + 8
        elif wire == 2:
            n, i = _varint(buf, i)
            value, i = bytes(buf[i : i + n]), i + n
        elif wire == 5:
            value, i = struct.unpack_from("<I", buf, i)[0], i + 4
        else:
            raise DecodeError(f"unsupported protobuf wire type {wire}")
        if i > len(buf):
            raise DecodeError("truncated protobuf field")
        yield number, value


def _double(bits: int) -> float:
    return struct.unpack("<d", struct.pack("<Q", bits))[0]


def _timestamp(buf: bytes) -> float:
    f = dict(protobuf_fields(buf))
    return f.get(1, 0) + f.get(2, 0) * 1e-9


@dataclass
class PointCloud:
    """A decoded ``foxglove.PointCloud``: its frame and one array per field (pose applied to x, y)."""

    stamp: float
    frame_id: str
    fields: dict[str, np.ndarray]

    @property
    def xy(self) -> np.ndarray:
        """``(n, 2)`` float64 array of the points' ``x, y`` (whatever their stored type)."""
        return np.column_stack([self.fields["x"], self.fields["y"]]).astype(float)


def _pose_2d(buf: bytes) -> tuple[float, float, float]:
    """Translation and yaw of a ``foxglove.Pose``."""
    tx = ty = 0.0
    qx = qy = qz = 0.0
    qw = 1.0
    for number, value in protobuf_fields(buf):
        if number == 1:
            v = {k: _double(b) for k, b in protobuf_fields(value)}
            tx, ty = v.get(1, 0.0), v.get(2, 0.0)
        elif number == 2:
            q = {k: _double(b) for k, b in protobuf_fields(value)}
            qx, qy, qz, qw = q.get(1, 0.0), q.get(2, 0.0), q.get(3, 0.0), q.get(4, 0.0)
    yaw = math.atan2(2 * (qw * qz + qx * qy), 1 - 2 * (qy * qy + qz * qz))
    return tx, ty, yaw


def point_cloud(buf: bytes) -> PointCloud:
    """Decodes a ``foxglove.PointCloud``."""
    stamp, frame_id, stride, data = 0.0, "", 0, b""
    layout: list[tuple[str, int, int]] = []
    pose = (0.0, 0.0, 0.0)
    for number, value in protobuf_fields(buf):
        if number == 1:
            stamp = _timestamp(value)
        elif number == 2:
            frame_id = value.decode()
        elif number == 3:
            pose = _pose_2d(value)
        elif number == 4:
            stride = value
        elif number == 5:
            f = dict(protobuf_fields(value))
            layout.append((f.get(1, b"").decode(), f.get(2, 0), f.get(3, 0)))
        elif number == 6:
            data = value
    if stride <= 0 or len(data) % stride:
        raise DecodeError(f"point data of {len(data)} bytes does not divide into points of {stride}")
    try:
        dtype = np.dtype(
            {
                "names": [n for n, _, _ in layout],
                "formats": [_NUMERIC[t] for _, _, t in layout],
                "offsets": [o for _, o, _ in layout],
                "itemsize": stride,
            }
        )
    except (KeyError, ValueError) as e:
        raise DecodeError(f"bad point fields {layout}: {e}") from e
    rows = np.frombuffer(data, dtype=dtype)
    fields = {n: np.array(rows[n]) for n, _, _ in layout}
    tx, ty, yaw = pose
    if "x" in fields and "y" in fields and (tx, ty, yaw) != (0.0, 0.0, 0.0):
        c, s = math.cos(yaw), math.sin(yaw)
        x, y = fields["x"].astype(float), fields["y"].astype(float)
        fields["x"], fields["y"] = tx + c * x - s * y, ty + s * x + c * y
    return PointCloud(stamp, frame_id, fields)


@dataclass
class LogMessage:
    """A decoded ``foxglove.Log``."""

    stamp: float
    level: str
    text: str
    name: str


def log_message(buf: bytes) -> LogMessage:
    """Decodes a ``foxglove.Log``."""
    f = {}
    for number, value in protobuf_fields(buf):
        f[number] = value
    stamp = _timestamp(f[1]) if 1 in f else 0.0
    level = LOG_LEVELS.get(f.get(2, 0), "UNKNOWN")
    return LogMessage(stamp, level, f.get(3, b"").decode(), f.get(4, b"").decode())


class _Cdr:
    """Reads a CDR message (XCDR1, either byte order) field by field."""

    def __init__(self, buf: bytes) -> None:
        if len(buf) < 4 or buf[0] != 0 or buf[1] not in (0, 1):
            raise DecodeError("not a plain CDR message (bad encapsulation header)")
        self.end = "<" if buf[1] == 1 else ">"
        self.body, self.i = memoryview(buf)[4:], 0

    def take(self, fmt: str) -> int | float:
        size = struct.calcsize(fmt)
        self.i += -self.i % size
        (v,) = struct.unpack_from(self.end + fmt, self.body, self.i)
        self.i += size
        return v

    def string(self) -> str:
        n = self.take("I")
        if n < 1 or self.i + n > len(self.body):
            raise DecodeError("bad CDR string length")
        s = bytes(self.body[self.i : self.i + n - 1]).decode()
        self.i += n
        return s

    def strings(self) -> list[str]:
        return [self.string() for _ in range(self.take("I"))]

    def float64s(self) -> np.ndarray:
        n = self.take("I")
        if n:  # an empty sequence has no padding before its (absent) first element
            self.i += -self.i % 8
        values = np.frombuffer(self.body, dtype=self.end + "f8", count=n, offset=self.i).copy()
        self.i += 8 * n
        return values


def float64_multi_array(buf: bytes) -> np.ndarray:
    """The ``data`` of a CDR-encoded ROS 2 ``std_msgs/msg/Float64MultiArray``."""
    r = _Cdr(buf)
    try:
        for _ in range(r.take("I")):  # layout.dim
            r.string()  # label
            r.take("I")  # size
            r.take("I")  # stride
        r.take("I")  # layout.data_offset
        return r.float64s()
    except (struct.error, ValueError) as e:
        raise DecodeError(f"truncated Float64MultiArray: {e}") from e


def episode_meta(buf: bytes) -> dict:
    """A CDR-encoded ``deltalane_msgs/msg/EpisodeMeta`` as a dict: its fields, with
    ``certificate_summary`` parsed from its JSON text, ``eta`` (and ``obstacle_delta``, present only
    when the log has it) as ``{name: value}``."""
    r = _Cdr(buf)
    try:
        meta: dict = {"scenario_name": r.string(), "scenario_hash": r.string()}
        meta["seed"], meta["sample"] = r.take("Q"), r.take("Q")
        meta["planner"], meta["delta"], meta["plan_status"] = r.string(), r.take("d"), r.string()
        meta["certificate_summary"] = json.loads(r.string())
        names, values = r.strings(), r.float64s()
        meta["eta"] = dict(zip(names, map(float, values), strict=True))
        names, values = r.strings(), r.float64s()
        if names:
            meta["obstacle_delta"] = dict(zip(names, map(float, values), strict=True))
        meta["time_origin_ns"] = r.take("Q")
    except (struct.error, ValueError) as e:
        raise DecodeError(f"bad EpisodeMeta: {e}") from e
    return meta
