"""Marvelmind hedgehog stream codec (pure: bytes <-> values).

Frame (little-endian)::

    FF | 47 | code (uint16) | N | payload (N bytes) | CRC-16/MODBUS (uint16, low byte first)

The CRC covers everything before it; over the whole packet it leaves 0.
Position packets 0x0001 (cm), 0x0011 (mm) and 0x0081 (mm, 64-bit real-time
stamp) are decoded; layouts from the project's hardware notes, section 2.
"""

from __future__ import annotations

import math
import struct
from dataclasses import dataclass

__all__ = [
    "CODE_POSITION_CM",
    "CODE_POSITION_MM",
    "CODE_POSITION_MM_REALTIME",
    "HedgehogPosition",
    "PacketParser",
    "crc16_modbus",
    "decode_position",
    "encode_packet",
]

DESTINATION = 0xFF
TYPE_STREAM = 0x47
TYPE_REQUEST = 0x4A
CODE_POSITION_CM = 0x0001
CODE_POSITION_MM = 0x0011
CODE_POSITION_MM_REALTIME = 0x0081
_FIXED_SIZES = {CODE_POSITION_CM: 16, CODE_POSITION_MM: 22}
_MIN_SIZES = {CODE_POSITION_MM_REALTIME: 26}
ALPHA_CYCLE_MS = 15.625  # 1/64 s


def crc16_modbus(data: bytes) -> int:
    """CRC-16/MODBUS: init 0xFFFF, reflected polynomial 0xA001, no final XOR."""
    crc = 0xFFFF
    for byte in data:
        crc ^= byte
        for _ in range(8):
            crc = (crc >> 1) ^ 0xA001 if crc & 1 else crc >> 1
    return crc


def encode_packet(code: int, payload: bytes, packet_type: int = TYPE_STREAM) -> bytes:
    """Build a complete packet with its CRC (for fakes and tests)."""
    if len(payload) > 0xFF:
        raise ValueError(f"payload holds at most 255 bytes, got {len(payload)}")
    head = struct.pack("<BBHB", DESTINATION, packet_type, code, len(payload)) + payload
    return head + struct.pack("<H", crc16_modbus(head))


@dataclass(frozen=True, slots=True)
class HedgehogPosition:
    """One position of the mobile beacon.

    Attributes
    ----------
    x, y, z : float
        Position, in m.
    timestamp_ms : float
        Beacon time stamp in ms (ms since the Unix epoch for 0x0081; a wrapping
        beacon-internal counter otherwise).
    valid : bool
        False when flags bit 0 says "coordinates not available".
    address : int
        Hedgehog address.
    angle : float
        Orientation of a paired beacon, in rad (meaningless for a single hedgehog).
    flags : int
        The raw flags byte.
    """

    x: float
    y: float
    z: float
    timestamp_ms: float
    valid: bool
    address: int
    angle: float
    flags: int


def decode_position(code: int, payload: bytes) -> HedgehogPosition:
    """Decode the payload of a position packet (0x0001, 0x0011 or 0x0081)."""
    if code == CODE_POSITION_CM:
        stamp, x, y, z, flags, address, angle = struct.unpack_from("<I3hBBH", payload, 0)
        scale = 0.01
    elif code == CODE_POSITION_MM:
        stamp, x, y, z, flags, address, angle = struct.unpack_from("<I3iBBH", payload, 0)
        scale = 0.001
    elif code == CODE_POSITION_MM_REALTIME:
        stamp, x, y, z, flags, address, angle = struct.unpack_from("<q3iBBH", payload, 0)
        scale = 0.001
    else:
        raise ValueError(f"not a position packet: code 0x{code:04X}")
    milliseconds = float(stamp)
    if code != CODE_POSITION_MM_REALTIME and not flags & 0x02:
        milliseconds = stamp * ALPHA_CYCLE_MS  # flags bit 1 clear: 1/64 s units
    return HedgehogPosition(
        x=x * scale,
        y=y * scale,
        z=z * scale,
        timestamp_ms=milliseconds,
        valid=not flags & 0x01,
        address=address,
        angle=math.radians((angle & 0x0FFF) / 10.0),
        flags=flags,
    )


class PacketParser:
    """Reassembles packets from the serial byte stream and keeps the position ones.

    Hunts for ``FF 47`` (or ``FF 4A``), checks that a known position code has
    its expected size, waits for N + 7 bytes and checks the CRC; any mismatch
    drops one byte and resynchronises.
    """

    def __init__(self) -> None:
        self._buffer = bytearray()
        self.rejected = 0
        self.skipped = 0  # valid packets of codes not decoded here

    def feed(self, chunk: bytes) -> list[tuple[int, HedgehogPosition]]:
        """Add received bytes; return (code, position) of every complete position packet."""
        self._buffer += chunk
        buffer = self._buffer
        out: list[tuple[int, HedgehogPosition]] = []
        while True:
            start = _find_header(buffer)
            if start < 0:
                del buffer[: max(0, len(buffer) - 1)]
                return out
            del buffer[:start]
            if len(buffer) < 5:
                return out
            code, size = struct.unpack_from("<HB", buffer, 2)
            if (code in _FIXED_SIZES and size != _FIXED_SIZES[code]) or (
                code in _MIN_SIZES and size < _MIN_SIZES[code]
            ):
                self.rejected += 1
                del buffer[:1]
                continue
            total = size + 7
            if len(buffer) < total:
                # A false header may claim a long packet: skip it if a complete
                # valid packet already starts later in the buffer.
                later = _next_valid(buffer, 1)
                if later is None:
                    return out
                self.rejected += 1
                del buffer[:later]
                continue
            if crc16_modbus(bytes(buffer[:total])) != 0:
                self.rejected += 1
                del buffer[:1]
                continue
            payload = bytes(buffer[5 : 5 + size])
            del buffer[:total]
            if code in (CODE_POSITION_CM, CODE_POSITION_MM, CODE_POSITION_MM_REALTIME):
                out.append((code, decode_position(code, payload)))
            else:
                self.skipped += 1


def _find_header(buffer: bytearray) -> int:
    position = buffer.find(b"\xff")
    while position >= 0:
        if position + 1 >= len(buffer) or buffer[position + 1] in (TYPE_STREAM, TYPE_REQUEST):
            return position
        position = buffer.find(b"\xff", position + 1)
    return -1


def _next_valid(buffer: bytearray, start: int) -> int | None:
    position = buffer.find(b"\xff", start)
    while position >= 0:
        if len(buffer) >= position + 5 and buffer[position + 1] in (TYPE_STREAM, TYPE_REQUEST):
            end = position + buffer[position + 4] + 7
            if len(buffer) >= end and crc16_modbus(bytes(buffer[position:end])) == 0:
                return position
        position = buffer.find(b"\xff", position + 1)
    return None
