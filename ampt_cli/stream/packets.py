"""The layout of a UDP sample (``[stream]`` of the configuration) and its decoding.

A datagram holds one sample: ``len(fields)`` numbers of ``value_type``
(float64 or float32) in ``byte_order`` (little or big), in the order of
``fields``: the names of the ``[log]`` columns (default: ``log.time``, then
``log.joints``, then ``log.torques``, as Simulink's "UDP Send" of a muxed
vector or a QUARC stream sends them).  Values are in the ``[log]`` units
(``angle_unit`` or, for prismatic joints, ``length_unit``; ``torque_unit``,
N for linear actuators) and converted as a log's are.  A datagram
of another size, or holding a value that is not finite, is reported and
skipped.
"""

from __future__ import annotations

import struct
from dataclasses import dataclass

import numpy as np

from ampt_cli.errors import InputError
from ampt_cli.io.csv_stream import Sample, _Unwrap, convert_values

__all__ = ["PacketLayout", "QuietSkip"]


class QuietSkip(InputError):
    """A datagram skipped without a line of its own (the same fault as one already reported): counted."""


@dataclass
class PacketLayout:
    """How a datagram maps onto (time, joints, torques)."""

    fields: tuple[str, ...]
    value_type: str
    byte_order: str
    log: object
    encoder: object
    source: str = "udp"

    def __post_init__(self):
        fmt = {"float64": "d", "float32": "f"}[self.value_type]
        order = {"little": "<", "big": ">"}[self.byte_order]
        self._struct = struct.Struct(order + fmt * len(self.fields))
        names = (self.log.time, *self.log.joints, *self.log.torques)
        self._pick = [self.fields.index(n) for n in names]
        self._nj = len(self.log.joints)
        self._labels = tuple(names[1:])
        self._unwrap = _Unwrap()
        self.packets = 0
        self.wrong_size = 0  # datagrams of another size: the first reported, all counted

    @classmethod
    def from_config(cls, cfg, source: str = "udp") -> "PacketLayout":
        s = cfg.stream
        log = cfg.log
        fields = tuple(s.fields) if s.fields else (log.time, *log.joints, *log.torques)
        missing = [n for n in (log.time, *log.joints, *log.torques) if n not in fields]
        if missing:
            raise InputError(f"{cfg.source}: stream.fields: {', '.join(missing)} missing "
                             f"(expected every [log] column: time, joints, torques)")
        return cls(fields, s.value_type, s.byte_order, log, cfg.encoder, source)

    @property
    def size(self) -> int:
        return self._struct.size

    def decode(self, data: bytes) -> Sample:
        """The sample of one datagram; :class:`InputError` (one line) for a malformed one."""
        self.packets += 1
        if len(data) != self._struct.size:
            self.wrong_size += 1
            if self.wrong_size > 1:
                raise QuietSkip(f"{self.source}: packet {self.packets}: {len(data)} bytes")
            raise InputError(f"{self.source}: packet {self.packets}: {len(data)} bytes (expected {self._struct.size}: "
                             f"{len(self.fields)} {self.value_type} values, {', '.join(self.fields)}){self._type_hint(len(data))}; "
                             "packet skipped (later packets of a wrong size are counted, not reported)")
        values = self._struct.unpack(data)
        picked = [values[i] for i in self._pick]
        if not all(np.isfinite(v) for v in picked):
            raise InputError(f"{self.source}: packet {self.packets}: a value is not a finite number; packet skipped")
        t, joints, torques = picked[0], picked[1:1 + self._nj], picked[1 + self._nj:]
        return convert_values(t, list(joints), list(torques), None, 0, tuple(range(1, len(picked))), self._labels,
                              self.log.time, self.log, self.encoder, self.source, self.packets, self._unwrap)

    def _type_hint(self, size: int) -> str:
        """The other value type, when the datagram has its size (Simulink's "single" is float32)."""
        for other, width in (("float32", 4), ("float64", 8)):
            if other != self.value_type and size == width * len(self.fields):
                return f"; {size} bytes is {len(self.fields)} {other} values: set [stream] value_type = \"{other}\""
        return ""

    def wrong_size_summary(self) -> str:
        """The count at the end of the stream: ``udp ...: 512 packets of a wrong size skipped in all``."""
        return (f"{self.source}: {self.wrong_size} of {self.packets} packets had a wrong size "
                f"(expected {self._struct.size} bytes) and were skipped")

    def encode(self, t: float, values_by_name: dict[str, float]) -> bytes:
        """A datagram (for tests and benchmarks): the ``fields`` values packed."""
        return self._struct.pack(*[values_by_name[n] if n != self.log.time else t for n in self.fields])
