"""Golden packets of the hardware notes (section 2.6) and the stream parser."""

from __future__ import annotations

import math
import struct

import pytest
from hypothesis import given
from hypothesis import strategies as st

from rlsdrive.hw import marvelmind_protocol as mm


def h(text: str) -> bytes:
    return bytes.fromhex(text.replace(" ", ""))


P11 = h("FF 47 11 00 16 40 E2 01 00 D2 04 00 00 C9 FD FF FF 59 00 00 00 02 07 D2 04 00 00 2F C2")
P01 = h("FF 47 01 00 10 DD 1E 00 00 7B 00 C7 FF 09 00 00 07 00 00 00 00 AC 47")
P81 = h("FF 47 81 00 1A 7B 68 E5 CF 8B 01 00 00 D2 04 00 00 C9 FD FF FF 59 00 00 00 02 07 00 00 00 00 16 AE")


def test_crc_check_value_and_residue() -> None:
    assert mm.crc16_modbus(b"123456789") == 0x4B37
    for packet in (P11, P01, P81):
        assert mm.crc16_modbus(packet) == 0


def test_worked_packets_decode() -> None:
    ((code, a),) = mm.PacketParser().feed(P11)
    assert code == 0x0011
    assert (a.x, a.y, a.z) == pytest.approx((1.234, -0.567, 0.089))
    assert a.timestamp_ms == 123456 and a.valid and a.address == 7
    assert a.angle == pytest.approx(math.radians(123.4))
    ((code, b),) = mm.PacketParser().feed(P01)
    assert code == 0x0001 and (b.x, b.y, b.z) == pytest.approx((1.23, -0.57, 0.09))
    assert b.timestamp_ms == pytest.approx(7901 * 15.625)  # 1/64 s units: flags bit 1 clear
    ((code, c),) = mm.PacketParser().feed(P81)
    assert code == 0x0081 and c.timestamp_ms == 1700000000123 and (c.x, c.y) == pytest.approx((1.234, -0.567))


def test_encoding_reproduces_the_worked_packets() -> None:
    payload = struct.pack("<I3iBBH2x", 123456, 1234, -567, 89, 0x02, 7, 1234)
    assert mm.encode_packet(0x0011, payload) == P11


def test_not_available_flag() -> None:
    payload = bytearray(P11[5:-2])
    payload[16] |= 0x01
    ((_, position),) = mm.PacketParser().feed(mm.encode_packet(0x0011, bytes(payload)))
    assert not position.valid


def test_parser_resynchronises_across_split_garbage_and_other_packets() -> None:
    other = mm.encode_packet(0x0006, bytes(16))  # telemetry: valid, not decoded here
    stream = b"\xff\xff\x47\x11" + P01 + b"\x00\xff" + other + P11 + P81[:10]
    parser = mm.PacketParser()
    got = []
    for i in range(0, len(stream), 5):
        got += parser.feed(stream[i : i + 5])
    got += parser.feed(P81[10:])
    assert [code for code, _ in got] == [0x0001, 0x0011, 0x0081]
    assert parser.skipped == 1


def test_corrupted_packet_is_rejected() -> None:
    bad = bytearray(P11)
    bad[10] ^= 0x01
    parser = mm.PacketParser()
    assert parser.feed(bytes(bad)) == [] and parser.rejected >= 1


@given(st.lists(st.binary(max_size=30), max_size=5), st.lists(st.integers(1, 13), min_size=1, max_size=10))
def test_fuzz_intact_packets_survive_noise(noise: list[bytes], cuts: list[int]) -> None:
    packets = [P11, P01, P81]
    stream = b"".join(n + p for n, p in zip(noise + [b""] * 3, packets, strict=False)) + b"".join(noise[3:])
    parser = mm.PacketParser()
    got = []
    position, i = 0, 0
    while position < len(stream):
        got += parser.feed(stream[position : position + cuts[i % len(cuts)]])
        position += cuts[i % len(cuts)]
        i += 1
    codes = [code for code, _ in got]
    it = iter(codes)
    assert all(any(c == e for c in it) for e in (0x0011, 0x0001, 0x0081))


def test_a_false_header_claiming_a_long_packet_does_not_stall_the_stream() -> None:
    false_header = b"\xff\x47\x34\x12\xf0"  # unknown code, 240 payload bytes announced
    ((code, _),) = mm.PacketParser().feed(false_header + P11)
    assert code == 0x0011


@given(st.sampled_from([P01, P11, P81]), st.data())
def test_fuzz_a_flipped_bit_is_never_decoded(packet: bytes, data: st.DataObject) -> None:
    bit = data.draw(st.integers(0, 8 * len(packet) - 1))
    flipped = bytearray(packet)
    flipped[bit // 8] ^= 1 << (bit % 8)
    parser = mm.PacketParser()
    # The corrupted packet, then an intact one: only the intact one comes out.
    got = parser.feed(bytes(flipped)) + parser.feed(P11)
    assert [code for code, _ in got] == [0x0011]
    assert got[0][1] == mm.PacketParser().feed(P11)[0][1]
