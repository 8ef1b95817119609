"""Dr Robot X80Pro / PMS5005 packet codec (pure: bytes <-> values).

Frame (both directions; multi-byte integers little-endian)::

    5E 02 | RID | reserved | DID | LEN | DATA (LEN bytes) | CRC | 5E 0D

RID is 0x01 host -> robot and 0x00 robot -> host. CRC is CRC-8/MAXIM
(reflected polynomial 0x8C, init 0) over RID .. last DATA byte. The layouts
and worked packets are those of the project's hardware notes, section 1.
"""

from __future__ import annotations

import struct
from dataclasses import dataclass

__all__ = [
    "ACK",
    "NO_CONTROL",
    "PWM_NEUTRAL",
    "Frame",
    "FrameParser",
    "MotorSensors",
    "ack",
    "control_mode",
    "crc8",
    "decode_motor_sensors",
    "enable_channel",
    "encode_frame",
    "encoder_delta",
    "position_all",
    "position_pid",
    "pwm_all",
    "sensor_stream",
    "sensor_usage",
    "velocity_all",
    "velocity_one",
    "velocity_pid",
]

STX = b"\x5e\x02"
ETX = b"\x5e\x0d"
RID_ROBOT = 0x01  # host -> PMS5005
RID_HOST = 0x00  # robot -> PC

DID_POSITION_ALL = 4
DID_PWM_ALL = 6
DID_PARAMETER = 7
DID_VELOCITY_ONE = 26
DID_VELOCITY_ALL = 27
DID_ENABLE = 30
DID_MOTOR_SENSORS = 0x7B
DID_CUSTOM_SENSORS = 0x7C
DID_STANDARD_SENSORS = 0x7D
DID_ALL_SENSORS = 0x7F
DID_SYSTEM = 0xFF

NO_CONTROL = -32768  # leave a channel untouched
PWM_NEUTRAL = 16384  # 50 % duty: coast
TIME_FLAG = 28  # flag byte of single-channel timed commands
ENCODER_RANGE = 32768  # encoder positions wrap at 0..32767
CHANNELS = 6
LEFT, RIGHT = 0, 1  # drive-wheel channels on the X80


def crc8(data: bytes) -> int:
    """CRC-8/MAXIM (Dallas 1-Wire) of `data`: reflected 0x8C, init 0, no final XOR."""
    register = 0
    for byte in data:
        for _ in range(8):
            mix = (register ^ byte) & 0x01
            register >>= 1
            if mix:
                register ^= 0x8C
            byte >>= 1
    return register


def encode_frame(did: int, data: bytes = b"", rid: int = RID_ROBOT) -> bytes:
    """Build a complete packet: header, DATA, CRC and trailer."""
    if not 0 <= did <= 0xFF or not 0 <= rid <= 0xFF:
        raise ValueError(f"DID and RID are bytes, got DID {did!r}, RID {rid!r}")
    if len(data) > 0xFF:
        raise ValueError(f"DATA holds at most 255 bytes, got {len(data)}")
    body = bytes((rid, 0x00, did, len(data))) + data
    return STX + body + bytes((crc8(body),)) + ETX


def _int16(value: int, name: str) -> bytes:
    if not -32768 <= value <= 32767:
        raise ValueError(f"{name} must fit in int16, got {value!r}")
    return struct.pack("<h", value)


def _time_ms(time_ms: int) -> bytes:
    if not 1 <= time_ms <= 32767:
        raise ValueError(f"time must be 1..32767 ms, got {time_ms!r}")
    return struct.pack("<H", time_ms)


def _all_channels(did: int, left: int, right: int, time_ms: int | None) -> bytes:
    values = [NO_CONTROL] * CHANNELS
    values[LEFT], values[RIGHT] = left, right
    data = b"".join(_int16(v, f"channel {i}") for i, v in enumerate(values))
    if time_ms is not None:
        data += _time_ms(time_ms)
    return encode_frame(did, data)


def velocity_all(left: int, right: int, time_ms: int | None = None) -> bytes:
    """Velocity of both drive wheels, in encoder counts/s (DID 27), optionally timed."""
    return _all_channels(DID_VELOCITY_ALL, left, right, time_ms)


def position_all(left: int, right: int, time_ms: int | None = None) -> bytes:
    """Absolute encoder targets (0..32767) of both drive wheels (DID 4), optionally timed."""
    for name, value in (("left", left), ("right", right)):
        if not 0 <= value < ENCODER_RANGE:
            raise ValueError(f"{name} position must be 0..32767, got {value!r}")
    return _all_channels(DID_POSITION_ALL, left, right, time_ms)


def pwm_all(left: int = PWM_NEUTRAL, right: int = PWM_NEUTRAL, time_ms: int | None = None) -> bytes:
    """PWM of both drive wheels, 0..32767 (16384 = neutral, coast) (DID 6)."""
    for name, value in (("left", left), ("right", right)):
        if not 0 <= value <= 32767:
            raise ValueError(f"{name} PWM must be 0..32767, got {value!r}")
    return _all_channels(DID_PWM_ALL, left, right, time_ms)


def velocity_one(channel: int, value: int, time_ms: int | None = None) -> bytes:
    """Velocity of one channel (DID 26), optionally timed (with the time flag 28)."""
    if not 0 <= channel < CHANNELS:
        raise ValueError(f"channel must be 0..5, got {channel!r}")
    data = bytes((channel,)) + _int16(value, "value")
    if time_ms is not None:
        data += bytes((TIME_FLAG,)) + _time_ms(time_ms)
    return encode_frame(DID_VELOCITY_ONE, data)


def enable_channel(channel: int, enable: bool) -> bytes:
    """Resume (enable) or suspend (disable) a channel: 0..5 DC motors, 6..11 servos (DID 30)."""
    if not 0 <= channel < 12:
        raise ValueError(f"channel must be 0..11, got {channel!r}")
    return encode_frame(DID_ENABLE, bytes((1 if enable else 0, channel)))


def control_mode(channel: int, mode: int) -> bytes:
    """Control mode of a DC channel: 0 open-loop PWM, 1 position, 2 velocity (DID 7, sub 14)."""
    if mode not in (0, 1, 2):
        raise ValueError(f"mode must be 0, 1 or 2, got {mode!r}")
    return encode_frame(DID_PARAMETER, bytes((14, channel, mode)))


def sensor_usage(channel: int, sensor: int) -> bytes:
    """Sensor of a DC channel: 0/1 potentiometer(s), 2 quadrature encoder (DID 7, sub 13)."""
    if sensor not in (0, 1, 2):
        raise ValueError(f"sensor must be 0, 1 or 2, got {sensor!r}")
    return encode_frame(DID_PARAMETER, bytes((13, channel, sensor)))


def _pid(sub: int, channel: int, kp: int, kd: int, ki_times_100: int) -> bytes:
    data = bytes((sub, channel, 1)) + _int16(kp, "Kp") + b"\x02" + _int16(kd, "Kd") + b"\x03"
    return encode_frame(DID_PARAMETER, data + _int16(ki_times_100, "Ki x 100"))


def velocity_pid(channel: int, kp: int, kd: int, ki_times_100: int) -> bytes:
    """Velocity PID of a DC channel (DID 7, sub 8); Ki is sent times 100."""
    return _pid(8, channel, kp, kd, ki_times_100)


def position_pid(channel: int, kp: int, kd: int, ki_times_100: int) -> bytes:
    """Position PID of a DC channel (DID 7, sub 7); Ki is sent times 100."""
    return _pid(7, channel, kp, kd, ki_times_100)


def sensor_stream(did: int = DID_MOTOR_SENSORS, count: int | None = None) -> bytes:
    """Request a sensor stream: no count = last settings, 0 stop, 1 continuous, N>1 N packets."""
    if did not in (DID_MOTOR_SENSORS, DID_CUSTOM_SENSORS, DID_STANDARD_SENSORS, DID_ALL_SENSORS):
        raise ValueError(f"not a sensor stream DID: {did!r}")
    if count is None:
        return encode_frame(did)
    if not 0 <= count <= 0xFF:
        raise ValueError(f"count must be 0..255, got {count!r}")
    return encode_frame(did, bytes((count,)))


def ack(rid: int = RID_ROBOT) -> bytes:
    """Build the system ACK packet (DID 0xFF, DATA 01), the host's presence signal."""
    return encode_frame(DID_SYSTEM, b"\x01", rid)


ACK = ack()


@dataclass(frozen=True, slots=True)
class Frame:
    """One validated packet."""

    rid: int
    did: int
    data: bytes


class FrameParser:
    """Reassembles packets from a byte stream (datagrams may split or merge packets).

    Frames on ``5E 02`` and the LEN field, then checks the trailer and the
    CRC; on any mismatch it drops one byte and resynchronises, so an
    in-payload ``5E 0D`` never ends a frame early.
    """

    def __init__(self, max_buffer: int = 4096) -> None:
        self._buffer = bytearray()
        self._max = max_buffer
        self.rejected = 0

    def feed(self, chunk: bytes) -> list[Frame]:
        """Add received bytes; return every complete, valid frame they finish."""
        self._buffer += chunk
        frames: list[Frame] = []
        buffer = self._buffer
        while True:
            start = buffer.find(STX)
            if start < 0:
                # Keep a trailing 0x5E: it may be the first half of the next STX.
                del buffer[: max(0, len(buffer) - 1)]
                break
            del buffer[:start]
            if len(buffer) < 6:
                break
            size = buffer[5] + 9
            if len(buffer) < size:
                # A false header may claim a long frame: if a complete valid frame
                # already starts later in the buffer, this header was garbage.
                later = self._next_valid(buffer, 1)
                if later is None and len(buffer) <= self._max:
                    break
                del buffer[: later if later is not None else 1]
                self.rejected += 1
                continue
            if _valid(buffer, 0):
                frames.append(Frame(buffer[2], buffer[4], bytes(buffer[6 : size - 3])))
                del buffer[:size]
            else:
                self.rejected += 1
                del buffer[:1]
        return frames

    @staticmethod
    def _next_valid(buffer: bytearray, start: int) -> int | None:
        position = buffer.find(STX, start)
        while position >= 0:
            if _valid(buffer, position):
                return position
            position = buffer.find(STX, position + 1)
        return None


def _valid(buffer: bytearray, start: int) -> bool:
    """Whether a complete frame with a good trailer and CRC starts at `start`."""
    if len(buffer) < start + 6:
        return False
    size = buffer[start + 5] + 9
    end = start + size
    if len(buffer) < end or buffer[end - 2 : end] != ETX:
        return False
    return crc8(bytes(buffer[start + 2 : end - 3])) == buffer[end - 3]


@dataclass(frozen=True, slots=True)
class MotorSensors:
    """The motor-sensor packet (DID 0x7B) of the drive wheels.

    Attributes
    ----------
    positions : (int, int)
        Encoder positions (left, right), 0..32767, wrapping.
    speeds : (int, int)
        Signed encoder speeds (left, right), counts/s.
    currents : (float, float)
        Motor currents (left, right), in A (AD / 728).
    """

    positions: tuple[int, int]
    speeds: tuple[int, int]
    currents: tuple[float, float]


def decode_motor_sensors(data: bytes) -> MotorSensors:
    """Decode the DATA of a motor-sensor packet (at least 33 bytes)."""
    if len(data) < 33:
        raise ValueError(f"motor-sensor DATA needs at least 33 bytes, got {len(data)}")
    currents = struct.unpack_from("<6H", data, 12)
    pos0, speed0, pos1, speed1 = struct.unpack_from("<4H", data, 24)
    direction = data[32]
    sign0 = 1 if direction & 0x01 else -1
    sign1 = 1 if direction & 0x02 else -1
    return MotorSensors(
        positions=(pos0, pos1),
        speeds=(sign0 * speed0, sign1 * speed1),
        currents=(currents[0] / 728.0, currents[1] / 728.0),
    )


def encoder_delta(old: int, new: int) -> int:
    """Signed encoder step between two readings, across the 32768 wrap (half-range rule)."""
    delta = (new - old) % ENCODER_RANGE
    return delta - ENCODER_RANGE if delta >= ENCODER_RANGE // 2 else delta
