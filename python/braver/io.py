"""Sensor wire formats (braver-io): parse captured bytes, encode messages, MCAP logs
(``read_log`` holds a log's messages, up to a million; ``iter_log`` streams a log of any
length a message at a time)."""

from ._braver import (
    LogMessages,
    io_chr6dm_startup_commands as chr6dm_startup_commands,
    io_encode_chr6dm as encode_chr6dm,
    io_encode_nmea as encode_nmea,
    io_encode_ubx as encode_ubx,
    io_iter_log as iter_log,
    io_ms4525_decode as ms4525_decode,
    io_parse as parse,
    io_read_log as read_log,
    io_true_airspeed_mps as true_airspeed_mps,
    io_ubx_startup_config as ubx_startup_config,
    io_write_log as write_log,
)

__all__ = [
    "LogMessages",
    "chr6dm_startup_commands",
    "encode_chr6dm",
    "encode_nmea",
    "encode_ubx",
    "iter_log",
    "ms4525_decode",
    "parse",
    "read_log",
    "true_airspeed_mps",
    "ubx_startup_config",
    "write_log",
]
