"""Golden packets of the hardware notes (section 1.11), CRC vectors, and the stream parser."""

from __future__ import annotations

import pytest
from hypothesis import given
from hypothesis import strategies as st

from rlsdrive.hw import x80_protocol as x80


def h(text: str) -> bytes:
    return bytes.fromhex(text.replace(" ", ""))


@pytest.mark.parametrize(
    ("covered", "crc"),
    [
        ([1, 0, 255, 1, 1], 0x85),
        ([0, 0, 255, 1, 1], 72),
        ([1, 0, 28, 3, 2, 0, 8], 101),
        ([1, 0, 30, 2, 0, 7], 214),
        ([1, 0, 5, 3, 4, 160, 15], 86),
        ([1, 0, 7, 3, 13, 0, 2], 72),
        ([1, 0, 7, 3, 14, 0, 1], 78),
        ([1, 0, 3, 3, 0, 112, 23], 83),
    ],
)
def test_crc_vectors(covered: list[int], crc: int) -> None:
    assert x80.crc8(bytes(covered)) == crc


def test_crc_check_value() -> None:
    assert x80.crc8(b"123456789") == 0xA1


GOLDEN = [
    (x80.ACK, "5E 02 01 00 FF 01 01 85 5E 0D"),
    (x80.ack(rid=0), "5E 02 00 00 FF 01 01 48 5E 0D"),
    (x80.velocity_all(200, -200), "5E 02 01 00 1B 0C C8 00 38 FF 00 80 00 80 00 80 00 80 8C 5E 0D"),
    (
        x80.velocity_all(500, -500, 1000),
        "5E 02 01 00 1B 0E F4 01 0C FE 00 80 00 80 00 80 00 80 E8 03 F4 5E 0D",
    ),
    (x80.velocity_all(0, 0), "5E 02 01 00 1B 0C 00 00 00 00 00 80 00 80 00 80 00 80 2A 5E 0D"),
    (x80.pwm_all(), "5E 02 01 00 06 0C 00 40 00 40 00 80 00 80 00 80 00 80 58 5E 0D"),
    (
        x80.position_all(1000, 31768, 2000),
        "5E 02 01 00 04 0E E8 03 18 7C 00 80 00 80 00 80 00 80 D0 07 9A 5E 0D",
    ),
    (x80.enable_channel(0, False), "5E 02 01 00 1E 02 00 00 55 5E 0D"),
    (x80.enable_channel(1, False), "5E 02 01 00 1E 02 00 01 0B 5E 0D"),
    (x80.enable_channel(0, True), "5E 02 01 00 1E 02 01 00 91 5E 0D"),
    (x80.enable_channel(1, True), "5E 02 01 00 1E 02 01 01 CF 5E 0D"),
    (x80.control_mode(0, 2), "5E 02 01 00 07 03 0E 00 02 AC 5E 0D"),
    (x80.control_mode(1, 2), "5E 02 01 00 07 03 0E 01 02 68 5E 0D"),
    (x80.sensor_usage(0, 2), "5E 02 01 00 07 03 0D 00 02 48 5E 0D"),
    (x80.sensor_usage(1, 2), "5E 02 01 00 07 03 0D 01 02 8C 5E 0D"),
    (x80.velocity_pid(0, 10, 3, 100), "5E 02 01 00 07 0B 08 00 01 0A 00 02 03 00 03 64 00 5E 5E 0D"),
    (x80.sensor_stream(), "5E 02 01 00 7B 00 1A 5E 0D"),
    (x80.sensor_stream(count=1), "5E 02 01 00 7B 01 01 79 5E 0D"),
    (x80.sensor_stream(count=0), "5E 02 01 00 7B 01 00 27 5E 0D"),
    (x80.sensor_stream(x80.DID_ALL_SENSORS), "5E 02 01 00 7F 00 21 5E 0D"),
    (x80.velocity_one(0, 300, 500), "5E 02 01 00 1A 06 00 2C 01 1C F4 01 E3 5E 0D"),
]


@pytest.mark.parametrize(("packet", "golden"), GOLDEN, ids=[g for _, g in GOLDEN])
def test_worked_packets(packet: bytes, golden: str) -> None:
    assert packet == h(golden)


MOTOR = h("5E 02 00 00 7B 21" + " 00" * 24 + " 39 30 2C 01 20 4E 2C 01 01 77 5E 0D")


def test_synthetic_motor_sensor_packet() -> None:
    frames = x80.FrameParser().feed(MOTOR)
    assert len(frames) == 1 and frames[0].did == x80.DID_MOTOR_SENSORS and frames[0].rid == 0
    sensors = x80.decode_motor_sensors(frames[0].data)
    assert sensors.positions == (12345, 20000)
    assert sensors.speeds == (300, -300)
    with pytest.raises(ValueError, match="33 bytes"):
        x80.decode_motor_sensors(b"\x00" * 10)


def test_encoder_steps_across_the_wrap() -> None:
    assert x80.encoder_delta(32760, 5) == 13
    assert x80.encoder_delta(5, 32760) == -13
    assert x80.encoder_delta(100, 400) == 300


def test_parser_does_not_end_a_frame_on_an_inner_5e_0d() -> None:
    pid = x80.velocity_pid(0, 10, 3, 100)  # its CRC is 0x5E: it ends 5E 5E 0D
    inner = x80.velocity_all(0x0D5E, 0)  # DATA holds the pair 5E 0D
    assert b"\x5e\x0d" in inner[6:-3]
    frames = x80.FrameParser().feed(pid + inner)
    assert [f.data for f in frames] == [pid[6:-3], inner[6:-3]]


def test_parser_resynchronises_after_garbage_and_split_datagrams() -> None:
    parser = x80.FrameParser()
    stream = b"\x5e\x02\x01garbage" + MOTOR + b"\x00\x5e" + x80.ACK
    frames = []
    for i in range(0, len(stream), 7):
        frames += parser.feed(stream[i : i + 7])
    assert [f.did for f in frames] == [x80.DID_MOTOR_SENSORS, x80.DID_SYSTEM]


def test_corrupted_frames_are_rejected() -> None:
    bad = bytearray(MOTOR)
    bad[20] ^= 0xFF
    parser = x80.FrameParser()
    assert parser.feed(bytes(bad)) == []
    assert parser.rejected >= 1
    assert parser.feed(MOTOR)[0].did == x80.DID_MOTOR_SENSORS


def test_commands_refuse_values_the_board_cannot_take() -> None:
    with pytest.raises(ValueError, match="int16"):
        x80.velocity_all(40000, 0)
    with pytest.raises(ValueError, match=r"1\.\.32767 ms"):
        x80.velocity_all(0, 0, 0)
    with pytest.raises(ValueError, match="position"):
        x80.position_all(-1, 0)


frames = st.lists(
    st.tuples(st.integers(0, 255), st.binary(max_size=40)).map(lambda t: x80.encode_frame(t[0], t[1], 0)),
    max_size=5,
)


@given(
    frames,
    st.lists(st.binary(max_size=12), max_size=6),
    st.lists(st.integers(1, 17), min_size=1, max_size=20),
)
def test_fuzz_every_intact_frame_is_decoded_and_no_garbage_framed(
    packets: list[bytes], noise: list[bytes], cuts: list[int]
) -> None:
    stream = b"".join(n + p for n, p in zip(noise + [b""] * len(packets), packets, strict=False))
    stream += b"".join(noise[len(packets) :])
    parser = x80.FrameParser()
    got: list[x80.Frame] = []
    position, i = 0, 0
    while position < len(stream):
        step = cuts[i % len(cuts)]
        got += parser.feed(stream[position : position + step])
        position += step
        i += 1
    expected = [p for p in packets]
    decoded = [x80.encode_frame(f.did, f.data, f.rid) for f in got]
    # Every intact frame comes out, in order; anything extra must itself be a valid frame from the noise.
    it = iter(decoded)
    assert all(any(d == e for d in it) for e in expected)
    for d in decoded:
        assert x80.crc8(d[2:-3]) == d[-3]


def test_a_false_header_claiming_a_long_frame_does_not_stall_the_stream() -> None:
    frames = x80.FrameParser().feed(b"\x5e\x02\x00\x00\x7b\xf0" + x80.ACK)
    assert [f.did for f in frames] == [x80.DID_SYSTEM]


@given(st.integers(0, 255), st.binary(max_size=40), st.data())
def test_fuzz_a_flipped_bit_is_never_decoded(did: int, payload: bytes, data: st.DataObject) -> None:
    frame = x80.encode_frame(did, payload, 0)
    bit = data.draw(st.integers(0, 8 * len(frame) - 1))
    flipped = bytearray(frame)
    flipped[bit // 8] ^= 1 << (bit % 8)
    parser = x80.FrameParser()
    got = parser.feed(bytes(flipped)) + parser.feed(x80.ACK)
    assert [(f.did, f.data) for f in got] == [(x80.DID_SYSTEM, x80.FrameParser().feed(x80.ACK)[0].data)]
