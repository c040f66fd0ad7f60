"""Writes the fuzz targets' seed corpus (fuzz/corpus/<target>/) from a short simulated flight:
the exact bytes the simulated GPS, AHRS and Pitot sensor send, and its MCAP log. Each framer
target's input is one byte choosing the chunk size, then the stream. Run with the `braver`
module installed: python scripts/make-fuzz-corpus.py
"""

import base64
import json
import pathlib
import tempfile

import braver

ROOT = pathlib.Path(__file__).resolve().parents[1] / "fuzz" / "corpus"


def crc8_dvb_s2(data):
    """CRSF's CRC-8 (polynomial 0xD5, initial 0)."""
    crc = 0
    for b in data:
        crc ^= b
        for _ in range(8):
            crc = ((crc << 1) ^ 0xD5) & 0xFF if crc & 0x80 else (crc << 1) & 0xFF
    return crc


def main():
    with tempfile.TemporaryDirectory() as tmp:
        log = pathlib.Path(tmp) / "seed.mcap"
        braver.simulate(duration_s=1.0, log_path=str(log))
        log_bytes = log.read_bytes()
        messages = braver.io.read_log(str(log))["messages"]
    raw = {"/raw/gps": b"", "/raw/ahrs": b"", "/raw/airspeed": []}
    for m in messages:
        if m["topic"] in raw:
            payload = m["data"]
            if isinstance(payload, (bytes, bytearray)):
                payload = payload.decode()
            data = base64.b64decode(json.loads(payload)["data"])
            if m["topic"] == "/raw/airspeed":
                raw[m["topic"]].append(data)
            else:
                raw[m["topic"]] += data
    # The classic examples of the NMEA 0183 references (valid checksums), LF-only as well.
    nmea = (
        b"$GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,*47\r\n"
        b"$GPRMC,123519,A,4807.038,N,01131.000,E,022.4,084.4,230394,003.1,W*6A\r\n"
        b"$GPVTG,054.7,T,034.4,M,005.5,N,010.2,K*48\n"
    )
    # Published RC receiver frames: the `sbus` crate's test frame (zklapow/sbus) and the CRSF
    # working group's RC_CHANNELS_PACKED example (every channel 992), each twice, with the S.BUS
    # failsafe bit and a CRSF link statistics frame between them.
    sbus = bytes.fromhex("0FE0031F58C00716B080052C60010BF8C0070000000000 0300".replace(" ", ""))
    sbus_failsafe = sbus[:23] + bytes([0x0B, 0x00])
    crsf = bytes.fromhex("C81816E0031FF8C0073EF0810F7CE0031FF8C0073EF0810F7CAD")
    crsf_link = bytes.fromhex("C80C14433C6405010703506209")
    crsf_link = crsf_link + bytes([crc8_dvb_s2(crsf_link[2:])])
    seeds = {
        "sbus": [sbus + sbus_failsafe + sbus],
        "crsf": [crsf + crsf_link + crsf],
        "ubx": [raw["/raw/gps"][:400]],
        "gps": [raw["/raw/gps"][:400]],
        "chr6dm": [raw["/raw/ahrs"][:400]],
        "nmea": [nmea],
        "gps_mixed": [raw["/raw/gps"][:200] + nmea],
        "airspeed": raw["/raw/airspeed"][:4],
    }
    seeds["gps"] += seeds.pop("gps_mixed")
    for target, items in seeds.items():
        d = ROOT / target
        d.mkdir(parents=True, exist_ok=True)
        for k, item in enumerate(items):
            # The framer targets read a chunk-size byte first; the airspeed target a raw read.
            prefix = b"" if target == "airspeed" else bytes([k * 7 % 64])
            (d / f"seed-{k}").write_bytes(prefix + item)
    d = ROOT / "mcap_read"
    d.mkdir(parents=True, exist_ok=True)
    (d / "seed-0").write_bytes(log_bytes)
    print({t: len(list((ROOT / t).iterdir())) for t in list(seeds) + ["mcap_read"]})


if __name__ == "__main__":
    main()
