"""RC receivers through `braver.io.parse`: S.BUS and CRSF frames published by others (the
`sbus` crate's test frame, the CRSF working group's example) decode to their published
channels and flags, whatever the chunking, and a corrupted frame is counted, not decoded."""

import pytest

import braver

# The `sbus` crate's test frame (zklapow/sbus, tests/parse_tester.rs) after one byte of
# garbage: digital channels 17 and 18 set.
SBUS_PUBLISHED = bytes(
    [0x00, 0x0F, 0xE0, 0x03, 0x1F, 0x58, 0xC0, 0x07, 0x16, 0xB0, 0x80, 0x05, 0x2C, 0x60, 0x01,
     0x0B, 0xF8, 0xC0, 0x07, 0x00, 0x00, 0x00, 0x00, 0x00, 0x03, 0x00]
)
SBUS_CHANNELS = [992, 992, 352, 992, 352, 352, 352, 352, 352, 352, 992, 992, 0, 0, 0, 0]

# The CRSF working group's RC_CHANNELS_PACKED example: every channel at 992 (1500 us).
CRSF_CENTRED = bytes(
    [0xC8, 0x18, 0x16, 0xE0, 0x03, 0x1F, 0xF8, 0xC0, 0x07, 0x3E, 0xF0, 0x81, 0x0F, 0x7C, 0xE0,
     0x03, 0x1F, 0xF8, 0xC0, 0x07, 0x3E, 0xF0, 0x81, 0x0F, 0x7C, 0xAD]
)


@pytest.mark.parametrize("chunk", [None, 1, 7])
def test_sbus_published_frame_decodes_to_its_channels_and_flags(chunk):
    r = braver.io.parse(SBUS_PUBLISHED * 3, "sbus", chunk=chunk)
    assert r["counters"]["messages"] == 3
    # The leading garbage byte of each copy is discarded; the frames need no resync beyond it.
    assert r["counters"]["discarded_bytes"] == 3
    m = r["messages"][0]
    assert m == {
        "type": "SbusFrame",
        "channels": SBUS_CHANNELS,
        "ch17": True,
        "ch18": True,
        "frame_lost": False,
        "failsafe": False,
    }


def test_sbus_failsafe_flag_and_a_broken_end_byte():
    frame = bytearray(SBUS_PUBLISHED[1:])
    frame[23] |= 0x08  # the failsafe bit
    broken = bytearray(frame)
    broken[24] = 0x55  # not an end byte: the frame's only check
    r = braver.io.parse(bytes(frame) + bytes(broken) + bytes(frame), "sbus")
    assert [m["failsafe"] for m in r["messages"]] == [True, True]
    assert r["counters"]["bad_length"] == 1


@pytest.mark.parametrize("chunk", [None, 1, 5])
def test_crsf_example_frame_and_a_bad_crc(chunk):
    bad = bytearray(CRSF_CENTRED)
    bad[-1] ^= 0xFF
    r = braver.io.parse(CRSF_CENTRED + bytes(bad) + CRSF_CENTRED, "crsf", chunk=chunk)
    assert r["messages"] == [{"type": "RcChannels", "channels": [992] * 16}] * 2
    assert r["counters"]["checksum_errors"] == 1


def test_an_unknown_protocol_is_named():
    with pytest.raises(ValueError, match=r'protocol must be .*sbus or crsf, got "ppm"'):
        braver.io.parse(b"", "ppm")
