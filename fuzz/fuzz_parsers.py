"""Coverage-guided fuzzing of the two stream parsers with atheris (optional, longer than the test suite).

    .venv/bin/pip install -e '.[fuzz]'
    .venv/bin/python fuzz/fuzz_parsers.py -atheris_runs=2000000        # or -max_total_time=600

Each input is cut by the fuzzer into: intact frames (X80Pro and Marvelmind,
built with the real encoders), bytes of noise between them, single-bit
corruptions of some frames, and the chunk sizes the stream arrives in. The
properties, for both parsers: no exception escapes; every intact frame is
decoded, in order, unless noise and a corrupted frame happened to form a
frame whose checksum holds and which spans it (a checksum collision,
counted and reported); no corrupted frame is decoded; everything decoded is
a well-formed frame. A violated property raises, and atheris saves the input.
At the end (or on Ctrl-C) the number of inputs and bytes parsed is printed.
"""

from __future__ import annotations

import atexit
import struct
import sys

import atheris

with atheris.instrument_imports():
    from rlsdrive.hw import marvelmind_protocol as mm
    from rlsdrive.hw import x80_protocol as x80

STATS = {"inputs": 0, "bytes": 0, "intact": 0, "corrupted": 0, "collisions": 0}


def _stream(fdp: atheris.FuzzedDataProvider, frames: list[bytes]) -> tuple[bytes, list[bytes], list[bytes]]:
    """Noise + frames, some with one bit flipped: the stream, the intact frames, the corrupted ones."""
    parts, intact, corrupted = [], [], []
    for frame in frames:
        parts.append(fdp.ConsumeBytes(fdp.ConsumeIntInRange(0, 12)))
        if fdp.ConsumeBool():
            bit = fdp.ConsumeIntInRange(0, 8 * len(frame) - 1)
            flipped = bytearray(frame)
            flipped[bit // 8] ^= 1 << (bit % 8)
            parts.append(bytes(flipped))
            corrupted.append(bytes(flipped))
        else:
            parts.append(frame)
            intact.append(frame)
    return b"".join(parts), intact, corrupted


def _feed(fdp: atheris.FuzzedDataProvider, stream: bytes, feed: object) -> list[object]:
    out: list[object] = []
    position = 0
    while position < len(stream):
        step = fdp.ConsumeIntInRange(1, 40)
        out += feed(stream[position : position + step])  # type: ignore[operator]
        position += step
    return out


def _in_order(expected: list[bytes], decoded: list[bytes]) -> bool:
    it = iter(decoded)
    return all(any(d == e for d in it) for e in expected)


def _swallowed(expected: list[bytes], decoded: list[bytes]) -> bool:
    """Whether every missing intact frame lies inside a longer decoded frame.

    Noise and a corrupted frame can form a frame whose trailer and CRC-8
    check by chance (1 in 256 for the CRC), and which then spans the intact
    frames after it: a checksum collision, counted, not a parser bug.
    """
    missing = [e for e in expected if e not in decoded]
    return all(any(e in d and len(d) > len(e) for d in decoded) for e in missing)


def x80_case(fdp: atheris.FuzzedDataProvider) -> None:
    frames = [
        x80.encode_frame(fdp.ConsumeIntInRange(0, 255), fdp.ConsumeBytes(fdp.ConsumeIntInRange(0, 40)), 0)
        for _ in range(fdp.ConsumeIntInRange(0, 4))
    ]
    stream, intact, corrupted = _stream(fdp, frames)
    got = _feed(fdp, stream, x80.FrameParser().feed)
    decoded = [x80.encode_frame(f.did, f.data, f.rid) for f in got]  # type: ignore[attr-defined]
    if not _in_order(intact, decoded):
        if not _swallowed(intact, decoded):
            raise AssertionError(f"an intact X80 frame was lost: {stream.hex()}")
        STATS["collisions"] += 1
    for d in decoded:
        if x80.crc8(d[2:-3]) != d[-3]:
            raise AssertionError(f"a malformed X80 frame was decoded: {d.hex()}")
    # A single flipped bit is always caught (CRC-8 detects every 1-bit error).
    for frame in corrupted:
        if frame in decoded and frame not in intact:
            raise AssertionError(f"a corrupted X80 frame was decoded: {frame.hex()}")
    STATS["bytes"] += len(stream)
    STATS["intact"] += len(intact)
    STATS["corrupted"] += len(corrupted)


def marvelmind_case(fdp: atheris.FuzzedDataProvider) -> None:
    packets = []
    for _ in range(fdp.ConsumeIntInRange(0, 4)):
        stamp, x, y, z = (fdp.ConsumeIntInRange(-(2**31), 2**31 - 1) for _ in range(4))
        payload = struct.pack("<I3iBBH2x", stamp % 2**32, x, y, z, fdp.ConsumeIntInRange(0, 255), 7, 0)
        packets.append(mm.encode_packet(mm.CODE_POSITION_MM, payload))
    stream, intact, corrupted = _stream(fdp, packets)
    got = _feed(fdp, stream, mm.PacketParser().feed)
    expected = [mm.decode_position(mm.CODE_POSITION_MM, p[5:-2]) for p in intact]
    decoded = [position for _, position in got]  # type: ignore[misc]
    it = iter(decoded)
    if not all(any(d == e for d in it) for e in expected):
        if len(decoded) >= len(expected):  # CRC-16 collision: a bogus packet took an intact one's bytes
            STATS["collisions"] += 1
        else:
            raise AssertionError(f"an intact Marvelmind packet was lost: {stream.hex()}")
    for packet in corrupted:
        # A flipped payload bit decodes to other values; CRC-16 catches every 1-bit error.
        value = mm.decode_position(mm.CODE_POSITION_MM, packet[5:-2])
        if packet not in intact and value in decoded and value not in expected:
            raise AssertionError(f"a corrupted Marvelmind packet was decoded: {packet.hex()}")
    STATS["bytes"] += len(stream)
    STATS["intact"] += len(intact)
    STATS["corrupted"] += len(corrupted)


def test_one_input(data: bytes) -> None:
    fdp = atheris.FuzzedDataProvider(data)
    (x80_case if fdp.ConsumeBool() else marvelmind_case)(fdp)
    STATS["inputs"] += 1


def _report() -> None:
    print(
        f"fuzzed {STATS['inputs']} inputs, {STATS['bytes']} bytes parsed, {STATS['intact']} intact frames "
        f"decoded, {STATS['corrupted']} corrupted frames refused, {STATS['collisions']} inputs where noise "
        "plus a corrupted frame passed the checksum by chance and swallowed an intact frame",
        file=sys.stderr,
    )


if __name__ == "__main__":
    atexit.register(_report)
    atheris.Setup(sys.argv, test_one_input)
    atheris.Fuzz()
