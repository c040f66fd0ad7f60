"""CHR-6dm and Pitot through the bindings: encoded packets parse back to the same counts and
SI values, with the accelerometer scale chosen by the caller."""

import math

import pytest

from braver import _braver

ACCEL_A, ACCEL_B = 0.106812, 0.15387


def test_sensor_data_round_trip_and_scale_choice():
    raw = [(-1) ** i * (100 * i + 7) for i in range(15)]
    mask = 0b1010_1010_1010_1110
    packet = _braver.io_encode_chr6dm({"type": "SensorData", "mask": mask, "raw": raw})
    assert packet[:3] == b"snp" and packet[3] == 0xB7
    assert packet[4] == 2 + 2 * bin(mask & 0xFFFE).count("1")
    a = _braver.io_parse(packet * 3, "chr6dm", chunk=5)
    assert a["counters"]["messages"] == 3
    m = a["messages"][0]
    active = [i for i in range(15) if mask & (1 << (15 - i))]
    assert m["raw"] == [raw[i] if i in active else 0 for i in range(15)]
    assert m["roll_rad"] == pytest.approx(raw[2] * math.radians(0.0109863))
    assert m["pitch_rad"] is None
    assert m["yaw_rad"] == pytest.approx(raw[0] * math.radians(0.0109863))
    assert m["accel_x_mps2"] == pytest.approx(raw[12] * ACCEL_A * 1e-3 * 9.80665)
    b = _braver.io_parse(packet, "chr6dm", accel_scale_mg=ACCEL_B)["messages"][0]
    assert b["accel_x_mps2"] / m["accel_x_mps2"] == pytest.approx(ACCEL_B / ACCEL_A)
    # Re-encoding the decoded dict gives the same bytes.
    assert _braver.io_encode_chr6dm(m) == packet


def test_startup_commands():
    data = _braver.io_chr6dm_startup_commands(0xFFFE, 100.0)
    msgs = _braver.io_parse(data, "chr6dm")["messages"]
    assert msgs[0] == {"type": "SetActiveChannels", "mask": 0xFFFE}
    assert msgs[1]["type"] == "SetBroadcastMode"
    assert 20 + msgs[1]["rate_byte"] * 280 / 255 == pytest.approx(100.0, abs=0.6)


def test_ms4525_and_true_airspeed():
    counts = round(0.5 * 16383 + 0.8 * 16383 * 250 / 6894.757 / 2)  # +250 Pa on a ±1 psi part
    t = round((25 + 50) * 2047 / 200) << 5
    r = _braver.io_ms4525_decode(bytes([counts >> 8, counts & 0xFF, t >> 8, t & 0xFF]))
    assert r["dp_pa"] == pytest.approx(250, abs=0.6)
    assert r["temp_k"] == pytest.approx(298.15, abs=0.1)
    with pytest.raises(ValueError, match="stale"):
        _braver.io_ms4525_decode(bytes([0x80 | (counts >> 8), counts & 0xFF, t >> 8, t & 0xFF]))
    with pytest.raises(ValueError):
        _braver.io_ms4525_decode(b"\x00")
    tas = _braver.io_true_airspeed_mps(r["dp_pa"], 101325.0, 288.15)
    assert tas == pytest.approx(math.sqrt(2 * r["dp_pa"] / 1.225), rel=1e-3)


def test_bad_arguments_name_the_argument():
    import braver

    packet = _braver.io_encode_chr6dm({"type": "CommandComplete", "pt": 0x80})
    for v, shown in ((math.nan, "NaN"), (-1.0, "-1"), (0.0, "0"), (math.inf, "inf")):
        with pytest.raises(ValueError, match=f"^accel_scale_mg must be a positive finite number, got {shown}$"):
            braver.io.parse(packet, "chr6dm", accel_scale_mg=v)
    for v, shown in ((math.nan, "NaN"), (10.0, "10"), (1000.0, "1000")):
        with pytest.raises(ValueError, match=rf"^rate_hz must be a broadcast rate within 20\.\.=300 Hz, got {shown}$"):
            braver.io.chr6dm_startup_commands(0xFFFE, rate_hz=v)
    counts, t = 8192, (round(75 * 2047 / 200) << 5)
    data = bytes([counts >> 8, counts & 0xFF, t >> 8, t & 0xFF])
    # The default ±1 psi part decodes mid-span counts as (about) zero.
    assert braver.io.ms4525_decode(data)["dp_pa"] == pytest.approx(0.0, abs=1.0)
    for lo, hi in ((1.0, 1.0), (2.0, 1.0)):
        with pytest.raises(ValueError, match=r"^p_max_psi must be a finite pressure above p_min_psi, psi, got 1$"):
            braver.io.ms4525_decode(data, p_min_psi=lo, p_max_psi=hi)
    with pytest.raises(ValueError, match="^p_min_psi must be a finite pressure, psi, got NaN$"):
        braver.io.ms4525_decode(data, p_min_psi=math.nan)
    cases = [
        ((math.nan, 101325.0, 288.15), "dp_pa must be a differential pressure within 0..=100000 Pa, got NaN"),
        ((-1.0, 101325.0, 288.15), "dp_pa must be a differential pressure within 0..=100000 Pa, got -1"),
        ((100.0, 0.0, 288.15), "p_static_pa must be a static pressure within 1..=200000 Pa, got 0"),
        ((100.0, -1.0, 288.15), "p_static_pa must be a static pressure within 1..=200000 Pa, got -1"),
        ((100.0, 101325.0, 0.0), "temp_k must be a temperature within 100..=500 K, got 0"),
        ((100.0, 101325.0, math.nan), "temp_k must be a temperature within 100..=500 K, got NaN"),
    ]
    for args, want in cases:
        with pytest.raises(ValueError, match=f"^{want}$"):
            braver.io.true_airspeed_mps(*args)
    assert braver.io.true_airspeed_mps(0.0, 101325.0, 288.15) == 0.0
    with pytest.raises(TypeError, match="^dp_pa must be a number, got str$"):
        braver.io.true_airspeed_mps("fast", 101325.0, 288.15)
    with pytest.raises(TypeError, match="^accel_scale_mg must be a number, got str$"):
        braver.io.parse(packet, "chr6dm", accel_scale_mg="0.1")
    with pytest.raises(ValueError, match="^chunk must be zero or more, got -3$"):
        braver.io.parse(packet, "chr6dm", chunk=-3)
    with pytest.raises(TypeError, match="^rate_hz must be a number, got list$"):
        braver.io.chr6dm_startup_commands(0xFFFE, [100])
